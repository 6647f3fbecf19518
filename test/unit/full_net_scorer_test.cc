// scorer: full_net (pursuit/full_net_scorer.h):
//  * the shot it runs is the one geometry says (muzzle p_WB + R_WB dp_gun, gun axis 45 deg below
//    body x, shooter velocity, target's true p/v/a, heading along its velocity): its verdict equals
//    a SimulateShot of a config assembled independently in the test;
//  * a hovering target where the net's bunched centre passes is captured (the +x reference shot of
//    shoot_test has its centre at (8, 0.05, -0.75) from the muzzle at t ~ 0.39 s: in the gun frame
//    8 x_S + 0.05 y_S, plus the world gravity drop of 0.75 m);
//  * Galilean check: shooter and target moving with the same velocity give the same verdict and
//    first contact (the net inherits the shooter's velocity; the target path is p0 + v t);
//  * a target 3 m off the axis is missed;
//  * MakeShotScorer builds it (window = the net scenario's 1 s) and a bad mesh is a ConfigError
//    naming scorer.mesh.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <vector>

#include "netcatch/core/config.h"
#include "netcatch/pursuit/full_net_scorer.h"
#include "scratch.h"

namespace netcatch::pursuit {
namespace {

ShotVerdict::Kind Map(CaptureVerdict::Outcome o) {
  return o == CaptureVerdict::Outcome::kCaptured ? ShotVerdict::Kind::kCaptured
         : o == CaptureVerdict::Outcome::kGrazed ? ShotVerdict::Kind::kGrazed
                                                 : ShotVerdict::Kind::kMissed;
}

// The drag-free net (net_drag_free.yaml, the default until 2026-12-25): these are tests of the
// scorer's geometry and plumbing, and the Galilean check needs a net without air drag.
NetShotConfig BaseNet() { return LoadConfig<NetShotConfig>(DataDir() + "/scenarios/net_drag_free.yaml", {}); }

FullNetScorer MakeScorer() {
  return FullNetScorer(BaseNet(), ScorerParams{}, SharedTargetMesh("meshes/target_mavic.obj", "scorer.mesh"));
}

// A level shooter at (1, 2, 12) heading 0.7 rad, moving at v; target at offset (a, b) in the gun
// frame plus the 0.75 m gravity drop, moving at v_target.
ShotRecord Shot(double along, double side, const Vec3& v_shooter = Vec3::Zero(), const Vec3& v_target = Vec3::Zero()) {
  VehicleSnapshot s;
  s.p_W = Vec3(1, 2, 12);
  s.R_WB = Eigen::AngleAxisd(0.7, Vec3::UnitZ()).toRotationMatrix();
  s.v_W = v_shooter;
  ShotRecord rec;
  rec.shooter = 1;
  rec.t_fire = 10.0;
  rec.shooter_state = s;
  rec.frame = ShooterAt(s, GunParams{});
  TargetState ts;
  ts.p = rec.frame.muzzle_W + along * rec.frame.R_WS.col(0) + side * rec.frame.R_WS.col(1) - Vec3(0, 0, 0.75);
  ts.v = v_target;
  // The true trajectory at the physics rate over the window (the runner records it so).
  for (int k = 0; k <= 500; ++k) {
    rec.t.push_back(rec.t_fire + k * 0.002);
    TargetState x = ts;
    x.p = ts.p + ts.v * (k * 0.002);
    rec.target.push_back(x);
  }
  return rec;
}

TEST(FullNetScorer, ShotConfigIsTheGeometry) {
  const Vec3 v_sh(1.0, -0.5, 0.2);
  ShotRecord rec = Shot(6.0, 0.0, v_sh, Vec3(0, 3, 0));
  rec.target.front().a = Vec3(-0.3, 0, 0.1);
  const ShootConfig c = FullNetShotConfig(BaseNet(), ScorerParams{}, rec);
  // Independent: muzzle p + R dp_gun (dp_gun = (0.25, 0, -0.15)), axis R (cos 45, 0, -sin 45).
  const Mat3 R = rec.shooter_state.R_WB;
  const Vec3 muzzle = Vec3(1, 2, 12) + R * Vec3(0.25, 0, -0.15);
  const Vec3 axis = R * Vec3(std::cos(M_PI / 4), 0, -std::sin(M_PI / 4));
  for (int d = 0; d < 3; ++d) {
    EXPECT_NEAR(c.launch.muzzle_position[d], muzzle[d], 1e-12);
    EXPECT_NEAR(c.launch.direction[d], axis[d], 1e-12);
    EXPECT_EQ(c.launch.shooter_velocity[d], v_sh[d]);
    EXPECT_EQ(c.target.position[d], rec.target.front().p[d]);
    EXPECT_EQ(c.target.acceleration[d], rec.target.front().a[d]);
  }
  EXPECT_EQ(c.target.velocity[1], 3.0);
  EXPECT_NEAR(c.target.yaw, M_PI / 2, 1e-12);  // heading along the velocity
  // Turning at (v x a)_z / |v|^2 = (0 * 0 - 3 * -0.3) / 9 = 0.1 rad/s.
  EXPECT_NEAR(c.target.angular_velocity[2], 0.1, 1e-12);
  EXPECT_EQ(c.target.motion, "kinematic");
  EXPECT_EQ(c.target.mesh, "meshes/target_mavic.obj");
  EXPECT_TRUE(c.capture.stop_at_verdict);
  EXPECT_EQ(c.duration, 1.0);  // the net scenario's
  EXPECT_EQ(c.net.nodes_per_side, 19);
  EXPECT_NO_THROW(c.Validate());
}

TEST(FullNetScorer, CentredHitIsCaptured) {
  FullNetScorer scorer = MakeScorer();
  const ShotRecord rec = Shot(8.0, 0.05);
  const ShotVerdict v = scorer.Score(rec);
  EXPECT_EQ(v.scorer, "full_net");
  ASSERT_EQ(v.kind, ShotVerdict::Kind::kCaptured) << v.detail;
  // The net's front reaches the target after ~(8 - 0.5) / 20 s, before the centre passes at 0.39 s.
  EXPECT_GT(v.t_contact, rec.t_fire + 0.3);
  EXPECT_LT(v.t_contact, rec.t_fire + 0.41);
  EXPECT_EQ(v.t_contact, rec.t_fire + scorer.last().verdict.first_contact_time);
  EXPECT_TRUE(scorer.last().net.status.ok());
  // The shot stopped at the verdict, not at the end of the window.
  EXPECT_LT(scorer.last().target.t.back(), 0.6);
}

// The scorer's shot against one assembled by hand, and the Galilean check. Cheaper than the
// default shot (a 10 x 10 knot net; the verdict 20 ms after first contact): what is under test is
// the assembly of the shot, not the net or the criterion.
NetShotConfig SmallNet() {
  NetShotConfig c = BaseNet();
  c.net.nodes_per_side = 10;
  return c;
}

TEST(FullNetScorer, SameShotAsByHandAndGalilean) {
  ScorerParams p;
  p.capture.judge_delay = 0.02;
  p.capture.hold_time = 0.01;
  FullNetScorer scorer(SmallNet(), p, SharedTargetMesh("meshes/target_mavic.obj", "scorer.mesh"));
  const ShotRecord rec = Shot(8.0, 0.05);
  const ShotVerdict v = scorer.Score(rec);
  ASSERT_GE(v.t_contact, rec.t_fire) << v.detail;

  ShootConfig hand = LoadConfig<ShootConfig>(DataDir() + "/scenarios/shoot_drag_free.yaml", {});
  static_cast<NetShotConfig&>(hand) = SmallNet();
  for (int d = 0; d < 3; ++d) {
    hand.launch.muzzle_position[d] = rec.frame.muzzle_W[d];
    hand.launch.direction[d] = rec.frame.R_WS(d, 0);
    hand.target.position[d] = rec.target.front().p[d];
  }
  hand.target.yaw = 0;
  hand.output.rate_hz = 200;
  hand.capture.stop_at_verdict = true;
  hand.capture.judge_delay = 0.02;
  hand.capture.hold_time = 0.01;
  const ShotResult direct = SimulateShot(hand, LoadTargetMesh("meshes/target_mavic.obj"));
  EXPECT_EQ(Map(direct.verdict.outcome), v.kind);
  EXPECT_EQ(rec.t_fire + direct.verdict.first_contact_time, v.t_contact);
  EXPECT_EQ(direct.verdict.enclosure_depth, scorer.last().verdict.enclosure_depth);
  // The contact depth it reports (run summary shots[].max_penetration / pierced_queries) is that shot's.
  EXPECT_GT(v.max_penetration, 0) << "a shot in contact";
  EXPECT_EQ(direct.max_penetration, v.max_penetration);
  EXPECT_EQ(direct.pierced_queries, v.pierced_queries);

  // Shooter and target both moving at (2, 0, 0.5) m/s: the relative motion is that of the shot
  // above (the target's heading along its velocity is 0, as for the hovering one).
  const Vec3 u(2.0, 0.0, 0.5);
  const ShotVerdict w = scorer.Score(Shot(8.0, 0.05, u, u));
  // Not bit-equal: the absolute positions differ, so round-off differs, and the opened net is
  // chaotic (README: a 1e-9 launch perturbation moves the corners 5 mm by 0.25 s). A net that did
  // not inherit the shooter's velocity would be 0.8 m behind (u * 0.39 s: 40 ms late). This first
  // contact is a graze of the first thread to arrive, so it moves at round-off level: the same
  // static shot with the corner speed changed by -1e-9, 1e-9, 2e-9 (relative) first touches over
  // 0.3925-0.3934 s (1.0 ms) before issue 11's free steps and 0.3912-0.3936 s (2.4 ms) after
  // (measured; 0.48 ms and 1.7 ms between the moving and the static shot). So the moving shot's
  // first contact must lie within that floor, the static shots' span, widened by 1 ms = 2 cm of
  // travel.
  // The verdict likewise: at contact.frequency 20000 this short judgement (20 ms) flips between
  // captured and grazed under those 1e-9 twins (measured: the static shot grazed and the moving one
  // captured), so the moving shot's verdict must be one the static shot or a twin gives.
  double lo = v.t_contact, hi = v.t_contact;
  std::vector<ShotVerdict::Kind> kinds = {v.kind};
  for (double e : {-1e-9, 1e-9, 2e-9}) {
    NetShotConfig twin = SmallNet();
    twin.launch.corner_speed *= 1 + e;
    FullNetScorer s(twin, p, SharedTargetMesh("meshes/target_mavic.obj", "scorer.mesh"));
    const ShotVerdict tv = s.Score(rec);
    lo = std::min(lo, tv.t_contact);
    hi = std::max(hi, tv.t_contact);
    kinds.push_back(tv.kind);
  }
  EXPECT_NE(std::find(kinds.begin(), kinds.end(), w.kind), kinds.end())
      << "moving shot's verdict " << static_cast<int>(w.kind) << " (0 captured, 1 grazed, 2 missed) is none of the "
      << "static shot's and its twins' " << w.detail;
  EXPECT_GE(w.t_contact, lo - 1e-3) << "static shots' first contact " << lo << " to " << hi;
  EXPECT_LE(w.t_contact, hi + 1e-3) << "static shots' first contact " << lo << " to " << hi;
  EXPECT_LT(hi - lo, 5e-3) << "the floor itself stays within one output step";
}

TEST(FullNetScorer, FarOffAxisIsMissed) {
  FullNetScorer scorer = MakeScorer();
  const ShotVerdict v = scorer.Score(Shot(8.0, 3.0));
  EXPECT_EQ(v.kind, ShotVerdict::Kind::kMissed) << v.detail;
  EXPECT_EQ(v.t_contact, -1);
  EXPECT_EQ(scorer.last().contact_queries, 0);  // culled by the broad phase throughout
  // The scorer's shots stop at their verdict: this miss once the net provably cannot reach the
  // target (shoot.h), the verdict covering the whole 1 s window.
  EXPECT_LT(scorer.last().target.t.back(), 1.0);
  EXPECT_EQ(scorer.last().verdict.window_end, 1.0);
  EXPECT_NE(v.detail.find("no contact in 1.00 s"), std::string::npos) << v.detail;
}

TEST(FullNetScorer, BuiltIntoMakeShotScorer) {
  FireParams f;
  Envelope env = BuildEnvelope(f, GunParams{});
  ScorerParams p;
  p.kind = "full_net";
  const auto s = MakeShotScorer(p, env);
  EXPECT_EQ(s->name(), "full_net");
  EXPECT_EQ(s->window(), 1.0);
  p.window = 0.7;
  EXPECT_EQ(MakeShotScorer(p, env)->window(), 0.7);
  p.mesh = "meshes/no_such_mesh.obj";
  try {
    MakeShotScorer(p, env);
    ADD_FAILURE() << "no ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "scorer.mesh");
  }
  // A net scenario that cannot take a target (Bullet) is named as fire.net_scenario.
  p.mesh = "meshes/target_mavic.obj";
  const std::string path = (test::ScratchPath("full_net_bullet.yaml")).string();
  {
    std::ofstream(path) << "includes: [" << DataDir() << "/scenarios/net_default.yaml]\nsolver:\n  method: bullet\n";
  }
  Envelope bad = env;
  bad.table = nullptr;  // the single-shot envelope (fire.table: none) reads fire.net_scenario
  bad.net_scenario = path;
  try {
    MakeShotScorer(p, bad);
    ADD_FAILURE() << "no ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "fire.net_scenario");
    EXPECT_NE(std::string(e.what()).find("bullet"), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace netcatch::pursuit
