// Net shots at a target (shoot.h) and the capture verdict (capture.h):
//  * the verdict's geometry (2-D hull depth) against hand-computed values;
//  * a centred hit is captured, an edge or corner-thread hit is not, a clear miss is missed —
//    for a kinematic target, a free Mavic-class target and a heavy free one (which physics says
//    must behave like the kinematic one);
//  * a miss leaves the net's trajectory bit-identical to the free flight and costs no contact query;
//  * net + free target conserve linear momentum through the impact (g = 0, no thrust);
//  * the coupling converges: symplectic Euler at h and h/2 approaches RK4, and CVODE agrees;
//  * bad input (Bullet with a target, a missing or open mesh) is a ConfigError naming the key.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <vector>

#include "netcatch/core/config.h"
#include "netcatch/net/shoot.h"
#include "scratch.h"

namespace netcatch {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

TEST(Capture, HullDepthOfSquare) {
  const std::vector<Vector2d> sq = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}, {0.2, 0.3}, {0.5, -0.9}};
  EXPECT_NEAR(SignedDepthInHull2D(sq), 1.0, 1e-15);
  std::vector<Vector2d> shifted;
  for (const auto& p : sq) shifted.push_back(p + Vector2d(0.7, 0));
  EXPECT_NEAR(SignedDepthInHull2D(shifted), 0.3, 1e-15);  // nearest edge x = -0.3
  for (auto& p : shifted) p += Vector2d(1.0, 0);          // origin 0.7 left of the square
  EXPECT_NEAR(SignedDepthInHull2D(shifted), -0.7, 1e-15);
  EXPECT_NEAR(SignedDepthInHull2D({{1, 1}, {2, 2}, {3, 3}}), -std::sqrt(2.0), 1e-15);  // collinear
  EXPECT_NEAR(SignedDepthInHull2D({{0, 2}}), -2.0, 1e-15);
}

TEST(Capture, VerdictRules) {
  // A 1 m square net around the target (at the origin throughout) and a contact history.
  const std::vector<double> square = {-0.5, -0.5, 0, 0.5, -0.5, 0, 0.5, 0.5, 0, -0.5, 0.5, 0};
  CaptureEvidence e;
  e.t = {0, 0.1, 0.2, 0.3, 0.4, 0.5};
  std::vector<double> nodes;
  for (std::size_t k = 0; k < e.t.size(); ++k) nodes.insert(nodes.end(), square.begin(), square.end());
  const std::vector<Vector3d> target(e.t.size(), Vector3d::Zero());
  e.num_contacts = {0, 0, 3, 4, 5, 0};
  e.first_contact_time = 0.15;
  e.approach_axis = Vector3d::UnitZ();  // seen along z the outline is the square: depth 0.5
  e.nodes = nodes.data();
  e.num_nodes = 4;
  e.target = target.data();
  CaptureParams p;
  p.judge_delay = 0.3;  // verdict at the output at or before 0.45 s: t = 0.4
  p.hold_time = 0.2;
  p.enclosure_margin = 0.3;
  CaptureVerdict v = EvaluateCapture(e, p);
  EXPECT_EQ(v.outcome, CaptureVerdict::Outcome::kCaptured);
  EXPECT_NEAR(v.window_end, 0.4, 1e-15);  // contact lost at 0.5 s does not count
  EXPECT_TRUE(v.contact_held);
  EXPECT_NEAR(v.enclosure_depth, 0.5, 1e-15);
  EXPECT_NEAR(v.contact_time, 0.3, 1e-12);
  EXPECT_EQ(v.final_contacts, 5);
  // Contact lost inside the hold window: grazed.
  e.num_contacts = {0, 0, 3, 0, 5, 5};
  EXPECT_EQ(EvaluateCapture(e, p).outcome, CaptureVerdict::Outcome::kGrazed);
  // A later judgement sees the contact lost at 0.5 s.
  e.num_contacts = {0, 0, 3, 4, 5, 0};
  p.judge_delay = 1.0;
  EXPECT_EQ(EvaluateCapture(e, p).outcome, CaptureVerdict::Outcome::kGrazed);
  p.judge_delay = 0.3;
  // Held, but the target sits at the rim of the outline (seen along x the square is a segment).
  e.approach_axis = Vector3d::UnitX();
  v = EvaluateCapture(e, p);
  EXPECT_EQ(v.outcome, CaptureVerdict::Outcome::kGrazed);
  EXPECT_LE(v.enclosure_depth, 0.0);
  // The target moved out of the net by the verdict time: grazed.
  e.approach_axis = Vector3d::UnitZ();
  std::vector<Vector3d> moved = target;
  moved[4] = Vector3d(0.4, 0, 0);
  e.target = moved.data();
  EXPECT_NEAR(EvaluateCapture(e, p).enclosure_depth, 0.1, 1e-15);
  EXPECT_EQ(EvaluateCapture(e, p).outcome, CaptureVerdict::Outcome::kGrazed);
  e.target = target.data();
  // No contact at all: missed.
  e.num_contacts = {0, 0, 0, 0, 0, 0};
  e.first_contact_time = -1;
  EXPECT_EQ(EvaluateCapture(e, p).outcome, CaptureVerdict::Outcome::kMissed);
}

// The drag-free shot (data/scenarios/shoot_drag_free.yaml: the default shot until 2026-12-25) with
// the target placed at (8, y, z). These tests are of the contact and its stepping; their target
// positions were measured on this net's path (its centre passes 8 m at (8, 0.02, -0.79)).
ShootConfig Shot(double y, double z, const std::string& motion, double mass = 0.9, double inertia = 0.008) {
  ShootConfig cfg = LoadConfig<ShootConfig>(DataDir() + "/scenarios/shoot_drag_free.yaml", {});
  cfg.target.position = {8.0, y, z};
  cfg.target.motion = motion;
  cfg.target.mass = mass;
  cfg.target.inertia = {inertia, inertia, inertia};
  cfg.capture.stop_at_verdict = false;  // the whole window unless a test asks for the verdict stop
  return cfg;
}

struct Variant {
  const char* motion;
  double mass, inertia;
};
// Kinematic, a free Mavic-class target, and a free target 100x heavier (must act kinematic).
const Variant kVariants[] = {{"kinematic", 0.9, 0.008}, {"free", 0.9, 0.008}, {"free", 90.0, 0.8}};

const TriangleMesh& Mavic() {
  static const TriangleMesh m = LoadTargetMesh("meshes/target_mavic.obj");
  return m;
}

// A verdict test's shot, ended at its verdict (capture.stop_at_verdict): the contact after the
// judgement, most of a 1 s window's cost (4x under the sanitizers), decides nothing.
// CentredHitIsCaptured checks on one variant that the full window gives the same verdict.
ShootConfig VerdictShot(double y, double z, const Variant& var) {
  ShootConfig cfg = Shot(y, z, var.motion, var.mass, var.inertia);
  cfg.capture.stop_at_verdict = true;
  return cfg;
}

// The net's centre knot passes (8.005, 0.022, -0.793) at t = 0.404 s (measured on the default net
// shot; its knots bunch there, see README). At 8 m the drag-free net is closing and captures only
// near its centre (README, issue 9 D7: radius 0-0.15 m), so the hit is placed on the measured centre:
// 4 cm above it, at the shoot_default.yaml target (8, 0.05, -0.75), the free Mavic is grazed since the
// explicit step follows the damping (issue 9 D6), while the kinematic one is still captured.
TEST(Shoot, CentredHitIsCaptured) {
  constexpr double kY = 0.02, kZ = -0.79;
  for (const Variant& var : kVariants) {
    const ShotResult r = SimulateShot(VerdictShot(kY, kZ, var), Mavic());
    ASSERT_TRUE(r.net.status.ok()) << r.net.status.message;
    if (&var == &kVariants[0]) {  // stopping at the verdict changes nothing the verdict says
      // (the unstopped shot runs 0.1 s past the verdict at ~0.54 s, not the whole 1 s window)
      ShootConfig past = Shot(kY, kZ, var.motion, var.mass, var.inertia);
      past.duration = 0.65;
      const ShotResult full = SimulateShot(past, Mavic());
      EXPECT_LT(r.target.t.back(), 0.6);
      EXPECT_GT(full.target.t.back(), 0.64);
      EXPECT_EQ(full.verdict.outcome, r.verdict.outcome);
      EXPECT_EQ(full.verdict.first_contact_time, r.verdict.first_contact_time);
      EXPECT_EQ(full.verdict.contact_held, r.verdict.contact_held);
      EXPECT_EQ(full.verdict.enclosure_depth, r.verdict.enclosure_depth);
    }
    EXPECT_EQ(r.verdict.outcome, CaptureVerdict::Outcome::kCaptured) << var.motion << " " << var.mass;
    // First contact when the net's front (x ~ 20 m/s * t) reaches the target's back face.
    EXPECT_GT(r.verdict.first_contact_time, (8.0 - 0.16 - 0.3) / 20.0);
    EXPECT_LT(r.verdict.first_contact_time, (8.0 + 0.16) / 20.0);
    EXPECT_TRUE(r.verdict.contact_held);
    EXPECT_GE(r.verdict.enclosure_depth, 0.0);
    EXPECT_GT(r.verdict.approach_axis.x(), 0.9);  // the net arrives along +x
  }
}

TEST(Shoot, EdgeOrCornerThreadHitIsNotCaptured) {
  // (0.75, -0.2): the net's right edge; (0.85, 0.05): corner thread / corner mass 2 only.
  // (Until contact.frequency became 20000 the edge case was (0.65, -0.2). Measured there at 20000,
  // fcl, at the verdict: the free Mavic is wrapped (enclosure depth 0.064 m, held, no pierce:
  // captured), the kinematic and 90 kg targets are pierced (5.50 mm = R, 9,080 / 12,044 queries;
  // grazed / captured); at 40000 neither pierces (grazed / captured). At 5000 all three pierced. So
  // it is a rim point, not an edge graze. With issue 11's uncapped free steps (0.65, -0.1) is still
  // grazed by all three, but the free and 90 kg targets reach inside the outline (enclosure depth
  // +0.098 / +0.008 m): the rim again. At (0.75, -0.2) all three graze, enclosure depth -0.135 m,
  // deepest 0.09 mm: a light touch of the edge thread; sdf and multirate below shoot it too.)
  for (const auto& [y, z] : {std::pair{0.75, -0.2}, std::pair{0.85, 0.05}}) {
    for (const Variant& var : kVariants) {
      const ShotResult r = SimulateShot(VerdictShot(y, z, var), Mavic());
      ASSERT_TRUE(r.net.status.ok());
      EXPECT_EQ(r.verdict.outcome, CaptureVerdict::Outcome::kGrazed) << y << " " << z << " " << var.motion;
      EXPECT_GE(r.verdict.first_contact_time, 0.0);
      EXPECT_LT(r.verdict.enclosure_depth, 0.0);  // at the rim of the net's outline, or out of it
    }
  }
}

// Issue 11: the sdf narrow phase (contact.narrow_phase: sdf, mesh_sdf.h) against the exact one
// (FCL candidates + exact closest points). The impulse of a clean impact (the free target 0.4 m
// ahead of the muzzle, NearShot below: the net still folded, its velocity 13 ms after first
// contact) within 1 %; on the full shots the same verdict and first contact within one output
// step. (The impulse of a full shot over its contact window is chaotic: a 1e-6 change of the
// launch speed moves the exact path's own impulse 10 ms after first contact by 6-11 % on the
// centred hit, issue-11 notes; it is printed, not asserted.)
ShootConfig NearShot();

TEST(Shoot, SdfNarrowPhaseAgreesWithExact) {
  {
    ShootConfig cfg = NearShot();
    cfg.contact.narrow_phase = "fcl";
    const ShotResult exact = SimulateShot(cfg, Mavic());
    cfg.contact.narrow_phase = "sdf";
    const ShotResult sdf = SimulateShot(cfg, Mavic());
    ASSERT_TRUE(exact.net.status.ok() && sdf.net.status.ok());
    const Vector3d dv_e = exact.target.v.back(), dv_s = sdf.target.v.back();
    ASSERT_GT(dv_e.norm(), 0.3);
    EXPECT_LT((dv_s - dv_e).norm(), 0.01 * dv_e.norm()) << dv_s.transpose() << " vs " << dv_e.transpose();
    EXPECT_NEAR(sdf.verdict.first_contact_time, exact.verdict.first_contact_time, 1.0 / cfg.output.rate_hz);
    EXPECT_LT(sdf.max_penetration, cfg.contact.thickness);
    std::printf("[ sdf vs fcl ] near shot: target velocity %.5f / %.5f m/s (difference %.3f %%), first contact %.5f / "
                "%.5f s, max penetration %.2f / %.2f mm\n",
                dv_s.norm(), dv_e.norm(), 100 * (dv_s - dv_e).norm() / dv_e.norm(), sdf.verdict.first_contact_time,
                exact.verdict.first_contact_time, 1e3 * sdf.max_penetration, 1e3 * exact.max_penetration);
  }
  struct Hit {
    double y, z;
  };
  // The centred hit on the net centre's path (CentredHitIsCaptured's; at (0.05, -0.75), 4 cm off it, the
  // capture is chaotic at 20000 rad/s, issue 11) and the edge graze above.
  for (const Hit& hit : {Hit{0.02, -0.79}, Hit{0.75, -0.2}}) {
    const Variant& var = kVariants[0];
    ShootConfig cfg = Shot(hit.y, hit.z, var.motion, var.mass, var.inertia);
    cfg.duration = 0.6;  // the verdict is at first contact + 0.15 s ~ 0.54 s
    cfg.contact.narrow_phase = "fcl";
    const ShotResult exact = SimulateShot(cfg, Mavic());
    cfg.contact.narrow_phase = "sdf";
    const ShotResult sdf = SimulateShot(cfg, Mavic());
    const std::string what = std::to_string(hit.y) + " " + std::to_string(hit.z) + " " + var.motion;
    ASSERT_TRUE(exact.net.status.ok() && sdf.net.status.ok()) << what;
    EXPECT_EQ(sdf.verdict.outcome, exact.verdict.outcome) << what;
    EXPECT_NEAR(sdf.verdict.first_contact_time, exact.verdict.first_contact_time, 1.0 / cfg.output.rate_hz) << what;
    std::printf("[ sdf vs fcl ] %s: %s / %s, first contact %.4f / %.4f s, impulse %.4f / %.4f N s, max "
                "penetration %.2f / %.2f mm\n",
                what.c_str(), OutcomeName(sdf.verdict.outcome), OutcomeName(exact.verdict.outcome),
                sdf.verdict.first_contact_time, exact.verdict.first_contact_time, sdf.target_impulse.norm(),
                exact.target_impulse.norm(), 1e3 * sdf.max_penetration, 1e3 * exact.max_penetration);
  }
}

TEST(Shoot, ClearMissIsMissedAndCostsNothing) {
  // The free flight at the shot's own explicit step (the net's, min'ed with the contact's stability
  // bound 2 / (sqrt 5 (1 + zeta) w) in shoot.cc: 3.0e-5 s at the default 20000 rad/s).
  ShootConfig base = Shot(1.5, -0.8, "kinematic");
  base.solver.fixed_step = AutoDouble::Of(SimulateShot(base, Mavic()).net.stats.fixed_step);
  const NetShotResult free_flight = SimulateNet(base);
  for (const Variant& var : kVariants) {
    const ShootConfig cfg = Shot(1.5, -0.8, var.motion, var.mass, var.inertia);
    const ShotResult r = SimulateShot(cfg, Mavic());
    EXPECT_EQ(r.verdict.outcome, CaptureVerdict::Outcome::kMissed);
    EXPECT_LT(r.verdict.first_contact_time, 0.0);
    EXPECT_EQ(r.net.stats.fixed_step, base.solver.fixed_step.value);
    // The net never felt the target: bit-identical to the free flight.
    ASSERT_EQ(r.net.trajectory.positions.size(), free_flight.trajectory.positions.size());
    EXPECT_EQ(r.net.trajectory.positions, free_flight.trajectory.positions);
    // The free target hovers in place (thrust holds a = 0 against gravity).
    EXPECT_NEAR((r.target.p.back() - Vector3d(8, 1.5, -0.8)).norm(), 0.0, 1e-12);
  }
  // A target 80 m away is culled at every step: no contact query at all.
  const ShotResult far = SimulateShot(Shot(80.0, 0.0, "free"), Mavic());
  EXPECT_EQ(far.contact_queries, 0);
  EXPECT_EQ(far.net.trajectory.positions, free_flight.trajectory.positions);
}

// Issue 11: capture.stop_at_verdict also ends a shot without contact once the net provably
// cannot reach the target before the window's end (shoot.h, FreeFlightBound). The bound itself:
// from states along the flight of several launches, every later node stays within
// FreeFlightBound::Radius of the centre of mass, and every thread within the stretch the
// continuous-time energy argument allows (half the radius' allowance: the bound doubles it for
// the schemes' energy error; measured here how much of it is used).
TEST(Shoot, FreeFlightBoundHoldsThroughTheFlight) {
  struct Launch {
    const char* model;
    double corner_speed, spread_deg;
  };
  double worst_radius = 0, worst_stretch = 0;
  for (const Launch& l : {Launch{"folded", 22, 25}, Launch{"folded", 30, 45}, Launch{"packed", 22, 25},
                          Launch{"accordion", 22, 25}}) {
    ShootConfig cfg = Shot(80.0, 0.0, "kinematic");  // culled at every step: a free flight
    cfg.launch.model = l.model;
    cfg.launch.corner_speed = l.corner_speed;
    cfg.launch.spread_angle_deg = l.spread_deg;
    cfg.output.rate_hz = 200;
    const NetShotResult flight = SimulateNet(cfg);
    ASSERT_TRUE(flight.status.ok());
    const NetModel& m = flight.model;
    const FreeFlightBound bound(m);
    ASSERT_TRUE(bound.applies());
    for (double t0 : {0.0, 0.1, 0.25, 0.5}) {
      ShootConfig upto = cfg;
      upto.duration = std::max(t0, 1.0 / cfg.output.rate_hz);
      const ShotResult s = SimulateShot(upto, Mavic());
      ASSERT_EQ(s.final_state.size(), 6u * m.num_nodes);
      const double radius = bound.Radius(s.final_state.data());
      const double stretch = 0.5 * (radius / bound.rest_radius() - 1);  // the energy argument's s
      double seen_radius = 0, seen_stretch = 0;
      for (std::size_t k = 0; k < flight.trajectory.t.size(); ++k) {
        if (flight.trajectory.t[k] < upto.duration - 1e-9) continue;
        const double* r = flight.trajectory.at(k);
        Vector3d x_c = Vector3d::Zero();
        for (int i = 0; i < m.num_nodes; ++i) x_c += m.mass[i] * Eigen::Map<const Vector3d>(r + 3 * i);
        x_c /= m.total_mass();
        for (int i = 0; i < m.num_nodes; ++i)
          seen_radius = std::max(seen_radius, (Eigen::Map<const Vector3d>(r + 3 * i) - x_c).norm());
        for (int j = 0; j < m.num_threads(); ++j) {
          const double l = (Eigen::Map<const Vector3d>(r + 3 * m.tj[j]) - Eigen::Map<const Vector3d>(r + 3 * m.ti[j])).norm();
          seen_stretch = std::max(seen_stretch, l / m.l0[j] - 1);
        }
      }
      EXPECT_LE(seen_radius, radius) << l.model << " from t = " << t0;
      EXPECT_LE(seen_stretch, stretch) << l.model << " from t = " << t0;
      worst_radius = std::max(worst_radius, seen_radius / radius);
      worst_stretch = std::max(worst_stretch, seen_stretch / stretch);
    }
  }
  std::printf("[ free-flight bound ] largest node distance from the centre / bound %.3f; largest thread strain / "
              "energy bound %.3f\n",
              worst_radius, worst_stretch);
}

// A shot stopped at its verdict gives the verdict of the whole window: near misses (the net's
// box reaches the target's sphere on some of them, nothing touches) end early, grazes still get
// their contact (a bound that ignored the net's extent would call them misses at t = 0).
TEST(Shoot, MissStopsEarlyWithTheSameVerdict) {
  struct Case {
    double x, y, z;
    Vec3d velocity;
    const char* motion;
  };
  const Case cases[] = {{8, 1.2, -0.75, {0, 0, 0}, "kinematic"},    {8, -1.3, -0.75, {0, 0, 0}, "free"},
                        {8, 0.0, 0.5, {0, 0, 0}, "kinematic"},      {8, 0.0, -2.1, {0, 0, 0}, "kinematic"},
                        {8, 1.0, 0.2, {0, 0, 0}, "free"},           {11, -1.6, -1.0, {-4, 1, 0}, "kinematic"},
                        {5, 1.4, 0.3, {2, 0, 0}, "kinematic"},      {13, 0.0, -3.5, {0, 0, 1}, "kinematic"},
                        {8, 0.65, -0.2, {0, 0, 0}, "kinematic"},    {8, 0.85, 0.05, {0, 0, 0}, "free"}};
  int early = 0, contacts = 0;
  for (const Case& c : cases) {
    ShootConfig cfg = Shot(c.y, c.z, c.motion);
    cfg.target.position = {c.x, c.y, c.z};
    cfg.target.velocity = c.velocity;
    cfg.output.nodes = false;
    const ShotResult full = SimulateShot(cfg, Mavic());
    cfg.capture.stop_at_verdict = true;
    const ShotResult stopped = SimulateShot(cfg, Mavic());
    const std::string what = std::to_string(c.x) + " " + std::to_string(c.y) + " " + std::to_string(c.z);
    ASSERT_TRUE(full.net.status.ok() && stopped.net.status.ok()) << what;
    EXPECT_EQ(stopped.verdict.outcome, full.verdict.outcome) << what;
    EXPECT_EQ(stopped.verdict.first_contact_time, full.verdict.first_contact_time) << what;
    EXPECT_GT(full.target.t.back(), 0.999);
    if (full.verdict.outcome == CaptureVerdict::Outcome::kMissed) {
      EXPECT_EQ(stopped.verdict.window_end, full.verdict.window_end) << what;
      EXPECT_NE(stopped.verdict.note.find("cannot reach"), std::string::npos) << stopped.verdict.note;
      if (stopped.target.t.back() < 0.7) ++early;
    } else {
      ++contacts;
      std::printf("[ contact ] %s: %s\n", what.c_str(), stopped.verdict.note.c_str());
    }
  }
  // The mix must hold both kinds: at least the two grazes (8, 0.65, -0.2) and (8, 0.85, 0.05), and
  // misses of which most end before 0.7 s of the 1 s window. Which near miss becomes a graze moves
  // with the integrator's step (chaos near the boundary), so the counts are bounds.
  EXPECT_GE(contacts, 2);
  EXPECT_LE(contacts, 4);
  EXPECT_GE(early, 6);
}

// An icosphere: the octahedron with every triangle split in four `level` times, its vertices pushed
// onto the sphere of radius `radius` (outward, closed; a facet lies within radius (1 - cos a) of the
// sphere, a the largest angle from a vertex to its facet's centre: 0.07 mm for 0.12 m at level 5).
TriangleMesh Sphere(double radius, int level) {
  TriangleMesh m;
  m.vertices = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  m.triangles = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  for (int l = 0; l < level; ++l) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      const auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      m.vertices.push_back((m.vertices[a] + m.vertices[b]).normalized());
      return mid[key] = static_cast<int>(m.vertices.size()) - 1;
    };
    std::vector<std::array<int, 3>> next;
    for (const auto& t : m.triangles) {
      const int a = midpoint(t[0], t[1]), b = midpoint(t[1], t[2]), c = midpoint(t[2], t[0]);
      next.insert(next.end(), {{t[0], a, c}, {t[1], b, a}, {t[2], c, b}, {a, b, c}});
    }
    m.triangles = std::move(next);
  }
  for (auto& v : m.vertices) v *= radius;
  return m;
}

// Issue 11, shoot.h "Free steps": symplectic Euler takes the net's own step away from the target,
// not the contact's stability bound (at 20000 rad/s: 7.0e-5 s instead of 3.0e-5 s), because the
// broad phase of a free step grows the reach by the step's travel, so that no contact can start
// inside a free step unseen. The setting makes the reach tight: at 2 m the folded net's centre is
// a flat disc of ~220 knots 1.1 cm apart leading the net at exactly 20 m/s (so the net's box is
// led by it), and it meets a ball's pole (the bounding sphere is the ball, to 0.07 mm) within
// 0.1 mm of the first point the box test admits. A contact that began inside a free step would be
// first seen as deep as the disc travelled past the reach in that step: up to 20 m/s x 7e-5 s =
// 1.4 mm (the ball is moved by 0.35 mm between the cases so the step's phase covers that range:
// without the growth 0.15-1.3 mm is seen). With it the contact is first seen within one near
// substep (h w = 0.1): at most the fastest node's travel in it relative to the target, taken here
// as twice the fastest launched node's speed plus the target's (the threads' pull and gravity do
// not double it in 0.1 s of free flight). Kinematic and free targets, at rest and approaching.
TEST(Shoot, FreeStepsLetNoContactStartUnseen) {
  const TriangleMesh ball = Sphere(0.12, 5);
  ASSERT_TRUE(IsClosed(ball));
  ASSERT_GT(SignedVolume(ball), 0);
  const double w = 20000;
  struct Case {
    double dx, vx;
    const char* motion;
  };
  const Case cases[] = {{0.0, 0, "kinematic"},      {0.00035, 0, "kinematic"}, {0.0007, 0, "free"},
                        {0.00105, 0, "kinematic"},  {0.0, -6, "kinematic"},    {0.0007, -6, "free"}};
  for (const Case& c : cases) {
    ShootConfig cfg = Shot(0.0, -0.05, c.motion);
    cfg.target.position = {2.0 + c.dx, 0.0, -0.05};
    cfg.target.velocity = {c.vx, 0, 0};
    cfg.contact.frequency = w;
    // The reach is the bounding sphere plus the largest primitive radius (the corner masses'
    // 11.5 mm + skin): a knot or thread would enter it ~1 cm before it can touch, slack that hides
    // the travel of a step. With the corner spheres no larger than the threads' the reach is tight
    // for every primitive (corner_radius enters only the air drag model, not used here).
    cfg.net.corner_radius = 0;
    cfg.capture.stop_at_verdict = true;
    cfg.capture.judge_delay = 0.002;  // the entry is all this test looks at
    cfg.output.nodes = false;
    const ShotResult r = SimulateShot(cfg, ball);
    const std::string what = std::to_string(c.dx) + " " + std::to_string(c.vx) + " " + c.motion;
    ASSERT_TRUE(r.net.status.ok()) << r.net.status.message;
    ASSERT_GT(r.verdict.first_contact_time, 0) << what << ": the net must hit the ball";
    const NetModel& m = r.net.model;
    const std::vector<double> s0 = LaunchState(m, cfg.net, cfg.launch);
    double v_max = 0;
    for (int i = 0; i < m.num_nodes; ++i)
      v_max = std::max(v_max, Eigen::Map<const Vector3d>(&s0[3 * (m.num_nodes + i)]).norm());
    const double per_substep = (2 * v_max + std::abs(c.vx)) * cfg.contact.step_fraction / w;
    EXPECT_GT(r.net.stats.fixed_step, 2.0 / (std::sqrt(5.0) * (1 + cfg.contact.damping_ratio) * w))
        << "the free steps take the net's own step";
    EXPECT_GT(r.first_contact_penetration, 0) << what;
    EXPECT_LE(r.first_contact_penetration, per_substep)
        << what << ": first seen " << r.first_contact_penetration * 1e3 << " mm deep, bound " << per_substep * 1e3 << " mm";
    std::printf("[ entry ] %s: first contact at %.5f s, seen %.3f mm deep (bound %.3f mm)\n", what.c_str(),
                r.verdict.first_contact_time, r.first_contact_penetration * 1e3, per_substep * 1e3);
  }
}

// Linear momentum of net + free target with g = 0 and no thrust: the contact forces are equal and
// opposite and applied in the same step, so the total is conserved to round-off through impact.
// The shot ends 58 ms after first contact (0.392 s), past the impact impulse (~13 ms, NearShot
// below), with the target at 1.7 m/s: the whole 0.6 s cost 3.4x more (the held contact is the
// dear part: 62 s under the sanitizers) and tested the same law.
constexpr double kMomentumShotEnd = 0.45;
struct MomentumRun {
  ShotResult r;
  Vector3d p0, p1;  // N s, net + target at launch (target at rest) and at the shot's end
};
MomentumRun MomentumShot(const std::string& stepping, const std::string& narrow_phase,
                         const std::string& damping = "force", double stiffness_mass = ContactParams{}.stiffness_mass,
                         double stiff_depth = ContactParams{}.stiff_depth, double stiff_step_fraction = 0.0) {
  ShootConfig cfg = Shot(0.05, -0.2, "free");  // without gravity the net's centre stays at z ~ 0
  cfg.solver.damping = damping;
  cfg.contact.stiffness_mass = stiffness_mass;
  cfg.contact.stiff_depth = stiff_depth;
  cfg.contact.stiff_step_fraction = stiff_step_fraction;
  cfg.gravity = {0, 0, 0};
  cfg.duration = kMomentumShotEnd;
  cfg.contact.stepping = stepping;
  cfg.contact.narrow_phase = narrow_phase;
  MomentumRun run{SimulateShot(cfg, Mavic()), Vector3d::Zero(), Vector3d::Zero()};
  const NetModel& m = run.r.net.model;
  auto net_momentum = [&](const double* v) {
    Vector3d p = Vector3d::Zero();
    for (int i = 0; i < m.num_nodes; ++i) p += m.mass[i] * Vector3d(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
    return p;
  };
  const std::vector<double> s0 = FoldedLaunchState(m, cfg.net, cfg.launch);
  run.p0 = net_momentum(s0.data() + 3 * m.num_nodes);
  run.p1 = net_momentum(run.r.final_state.data() + 3 * m.num_nodes) + cfg.target.mass * run.r.target.v.back();
  return run;
}

TEST(Shoot, FreeTargetConservesMomentum) {
  const MomentumRun run = MomentumShot("substep", "fcl");
  const ShotResult& r = run.r;
  ASSERT_GE(r.verdict.first_contact_time, 0.0) << "the shot must hit";
  EXPECT_LT(r.verdict.first_contact_time, kMomentumShotEnd - 0.03) << "the impact must lie inside the shot";
  EXPECT_GT(r.target.v.back().norm(), 0.5);  // the impact moved the target
  EXPECT_LE((run.p1 - run.p0).norm(), 1e-9 * run.p0.norm()) << "momentum change " << (run.p1 - run.p0).transpose();
}

// The coupled system converges. A free target 0.4 m ahead of the muzzle (contact at 12 ms, so
// the net's state at impact is the same for every scheme: the impact outcome is sensitive to it),
// its velocity 13 ms after first contact (the impact impulse) by symplectic Euler with
// h w_contact = 0.4 and 0.1 near the target against RK4 at h w = 0.025 (fourth order: its own
// error is ~1/16 of RK4 at 0.05's). Measured against RK4 at 0.0125: +20 % at 0.4, -3 % at 0.1; RK4
// at 0.05 within 0.4 %. (CVODE through the same ODE system: shoot_validation_test.)
ShootConfig NearShot() {
  ShootConfig cfg = Shot(0.0, 0.0, "free");
  cfg.target.position = {0.4, 0.0, 0.0};
  cfg.duration = 0.025;
  return cfg;
}

Vector3d TargetVelocity(ShootConfig c, const std::string& scheme, double step_fraction) {
  c.solver.explicit_scheme = scheme;
  c.contact.step_fraction = step_fraction;
  const ShotResult r = SimulateShot(c, Mavic());
  EXPECT_TRUE(r.net.status.ok()) << scheme << ": " << r.net.status.message;
  EXPECT_NEAR(r.verdict.first_contact_time, 0.01173, 5e-5);
  return r.target.v.back();
}

TEST(Shoot, CouplingConverges) {
  // The stiffened skin off: its stability bound (contact.h: h w sqrt(5) (sqrt(q) + zeta) < 2, q =
  // m_k / m_min = 40 on the default net) caps h w at 0.131, so the coarse run at 0.4 would be one at
  // 0.131 (measured with the skin on: 0.4 -> -2.1 %, 0.1 -> -2.2 % against RK4 at 0.0125). The law is
  // the same: this impact stays below stiff_depth (0.54 mm).
  ShootConfig cfg = NearShot();
  cfg.contact.stiffness_mass = 0.0;
  const Vector3d ref = TargetVelocity(cfg, "rk4", 0.025);
  EXPECT_GT(ref.norm(), 0.3);  // the impact moved the target
  EXPECT_LT((TargetVelocity(cfg, "rk4", 0.05) - ref).norm(), 0.01 * ref.norm());
  const double e_coarse = (TargetVelocity(cfg, "symplectic-euler", 0.4) - ref).norm();
  const double e_fine = (TargetVelocity(cfg, "symplectic-euler", 0.1) - ref).norm();
  EXPECT_LT(e_fine, 0.5 * e_coarse) << "h w = 0.4: " << e_coarse << ", 0.1: " << e_fine;
  EXPECT_LT(e_fine, 0.05 * ref.norm());
}

// Issue 11: contact.stepping multirate and analytic (shoot.h) against the RK4 reference through an
// impact (the near shot above): the target's velocity 13 ms after first contact within the 5 % the
// whole-net substeps are held to (measured: substep -3.2 %, multirate -3.3 %), the same first
// contact; and the momentum of net + free target conserved to round-off as with the whole-net substeps.
TEST(Shoot, MultirateMatchesRk4ThroughAnImpact) {
  ShootConfig cfg = NearShot();
  // RK4 at h w = 0.05: within 0.4 % of RK4 at 0.0125 (CouplingConverges), a quarter of its cost.
  const Vector3d ref = TargetVelocity(cfg, "rk4", 0.05);
  const Vector3d sub = TargetVelocity(cfg, "symplectic-euler", 0.1);
  for (const char* np : {"fcl", "sdf"}) {
    cfg.contact.narrow_phase = np;
    cfg.solver.explicit_scheme = "symplectic-euler";
    // Issue 11, item 4: the analytic stepping (held contacts in closed form over the step) through
    // the same impact, held to the same bound (measured: fcl +0.75 %, sdf -1.68 %), in fewer queries.
    long multirate_queries = 0;
    for (const char* stepping : {"multirate", "analytic"}) {
      cfg.contact.stepping = stepping;
      const ShotResult r = SimulateShot(cfg, Mavic());
      ASSERT_TRUE(r.net.status.ok()) << r.net.status.message;
      EXPECT_NEAR(r.verdict.first_contact_time, 0.01173, 5e-5);
      const Vector3d mr = r.target.v.back();
      std::printf("[ %s ] %s: target velocity %.5f m/s (rk4 %.5f, substep %.5f): %+.2f %% (substep %+.2f %%); "
                  "%ld substeps, %.1f active nodes per step, %ld analytic steps (%ld redone), %ld rolled back, "
                  "%ld queries, max penetration %.2f mm\n",
                  stepping, np, mr.norm(), ref.norm(), sub.norm(), 100 * (mr.norm() - ref.norm()) / ref.norm(),
                  100 * (sub.norm() - ref.norm()) / ref.norm(), r.near_substeps,
                  static_cast<double>(r.multirate_active) / std::max(1.0, static_cast<double>(r.multirate_steps)),
                  r.analytic_steps, r.analytic_redone, r.analytic_rollbacks, r.contact_queries, 1e3 * r.max_penetration);
      EXPECT_LT((mr - ref).norm(), 0.05 * ref.norm()) << stepping << " " << np;
      EXPECT_LT(r.max_penetration, cfg.contact.thickness) << stepping << " " << np;
      EXPECT_GT(r.multirate_active, 0) << stepping << " " << np;
      if (multirate_queries == 0) {
        multirate_queries = r.contact_queries;
      } else {
        EXPECT_GT(r.analytic_steps, 0) << np;
        EXPECT_LT(r.contact_queries, multirate_queries) << np;
      }
    }
  }
  // Momentum (the FreeTargetConservesMomentum shot).
  const MomentumRun run = MomentumShot("multirate", "sdf");
  ASSERT_GE(run.r.verdict.first_contact_time, 0.0);
  EXPECT_GT(run.r.target.v.back().norm(), 0.5);
  EXPECT_LE((run.p1 - run.p0).norm(), 1e-9 * run.p0.norm()) << (run.p1 - run.p0).transpose();
}

// Issue 11: the multirate and analytic steppings give the verdicts of the whole-net substeps on the
// centred and edge shots, first contact at the same output step. (Measured on the centred capture:
// analytic in 8,854 contact queries against multirate's 33,045, max penetration 2.31 mm against the
// whole net's 1.76 mm.)
TEST(Shoot, MultirateVerdictsMatchSubsteps) {
  // Centred (on the net centre's path, as CentredHitIsCaptured) and the edge graze (EdgeOrCorner...).
  for (const auto& [y, z] : {std::pair{0.02, -0.79}, std::pair{0.75, -0.2}}) {
    ShootConfig cfg = Shot(y, z, "kinematic");
    cfg.capture.stop_at_verdict = true;
    cfg.contact.narrow_phase = "sdf";
    const ShotResult whole = SimulateShot(cfg, Mavic());
    ASSERT_TRUE(whole.net.status.ok());
    for (const char* stepping : {"multirate", "analytic"}) {
      cfg.contact.stepping = stepping;
      const ShotResult multi = SimulateShot(cfg, Mavic());
      ASSERT_TRUE(multi.net.status.ok());
      EXPECT_EQ(multi.verdict.outcome, whole.verdict.outcome) << stepping << " " << y << " " << z;
      EXPECT_NEAR(multi.verdict.first_contact_time, whole.verdict.first_contact_time, 1.0 / cfg.output.rate_hz);
      std::printf("[ %s ] (%.2f, %.2f): %s / %s, first contact %.4f / %.4f s, impulse %.3f / %.3f N s, "
                  "max penetration %.2f / %.2f mm, %.1f active nodes per step, %ld analytic steps (%ld redone), "
                  "%ld rolled back, contact queries %ld / %ld\n",
                  stepping, y, z, OutcomeName(multi.verdict.outcome), OutcomeName(whole.verdict.outcome),
                  multi.verdict.first_contact_time, whole.verdict.first_contact_time, multi.target_impulse.norm(),
                  whole.target_impulse.norm(), 1e3 * multi.max_penetration, 1e3 * whole.max_penetration,
                  static_cast<double>(multi.multirate_active) / std::max(1.0, static_cast<double>(multi.multirate_steps)),
                  multi.analytic_steps, multi.analytic_redone, multi.analytic_rollbacks, multi.contact_queries,
                  whole.contact_queries);
    }
  }
}

// Issue 11, item 4: contact.stepping analytic (shoot.h): a step that starts with contacts and in
// which none starts takes them in closed form (contact_oscillator.h) from one query. Momentum of
// net + free target conserved to round-off (the target takes the opposite of every contact
// impulse, normal and friction), and the closed form actually ran (steps taken analytically).
TEST(Shoot, AnalyticSteppingConservesMomentum) {
  const MomentumRun run = MomentumShot("analytic", "sdf");
  const ShotResult& r = run.r;
  ASSERT_TRUE(r.net.status.ok()) << r.net.status.message;
  ASSERT_GE(r.verdict.first_contact_time, 0.0);
  std::printf("[ analytic ] momentum shot: %ld analytic steps (%ld redone), %ld rolled back, %ld substeps, %ld queries, "
              "target %.4f m/s, |dp| / |p0| %.2e\n",
              r.analytic_steps, r.analytic_redone, r.analytic_rollbacks, r.near_substeps, r.contact_queries,
              r.target.v.back().norm(), (run.p1 - run.p0).norm() / run.p0.norm());
  EXPECT_GT(r.analytic_steps, 100);
  EXPECT_GT(r.target.v.back().norm(), 0.5);
  EXPECT_LE((run.p1 - run.p0).norm(), 1e-9 * run.p0.norm()) << (run.p1 - run.p0).transpose();
}

// Issue 9: with the dashpot as symplectic Euler's split stage (solver.damping split,
// split_damping.h) the shot keeps its laws: a miss is bit-identical to `netcatch net`'s free flight
// with the split (the same stage, the same step), and net + free target conserve momentum through
// the impact in both contact steppings (the stage's impulses are equal and opposite).
TEST(Shoot, SplitDampingMissIsTheFreeFlightAndConservesMomentum) {
  ShootConfig base = Shot(1.5, -0.8, "kinematic");
  base.solver.damping = "split";
  base.duration = 0.5;
  const ShotResult miss = SimulateShot(base, Mavic());
  EXPECT_EQ(miss.verdict.outcome, CaptureVerdict::Outcome::kMissed);
  NetShotConfig flight = base;
  flight.solver.fixed_step = AutoDouble::Of(miss.net.stats.fixed_step);
  const NetShotResult free_flight = SimulateNet(flight);
  EXPECT_EQ(miss.net.trajectory.positions, free_flight.trajectory.positions);
  base.solver.damping = "force";
  EXPECT_GT(miss.net.stats.fixed_step, SimulateShot(base, Mavic()).net.stats.fixed_step)
      << "the split's step is the undamped one (the default net's xi 0.1 shortens the force law's by 6 %)";
  for (const char* stepping : {"substep", "analytic"}) {
    const MomentumRun run = MomentumShot(stepping, "sdf", "split");
    ASSERT_TRUE(run.r.net.status.ok()) << run.r.net.status.message;
    ASSERT_GE(run.r.verdict.first_contact_time, 0.0) << stepping;
    EXPECT_GT(run.r.target.v.back().norm(), 0.5) << stepping;
    EXPECT_LE((run.p1 - run.p0).norm(), 1e-9 * run.p0.norm()) << stepping << " " << (run.p1 - run.p0).transpose();
  }
}

// Issue 11 D3: the analytic stepping keeps every primitive inside its 5 mm skin on head-on shots at
// 26 m/s (net 20 m/s, target closing at 6 m/s, kinematic), each meeting the net's centre path
// at 8 m (0.40 s, README "Aiming") at three offsets, to the verdict, for both narrow phases: the
// largest depth over every query and closed-form step (ShotResult::max_penetration, the closed
// form's peaks included) below contact.thickness, and no query with an axis on the surface.
// Measured with the default contact (the stiffened skin, 2026-12-25): the centred shot captured at
// 1.92 mm (fcl) / 2.43 mm (sdf), the two offsets graze at 0.4-0.7 mm after a few closed-form steps
// (with the skin off: 2.63 / 2.07 mm, the same offsets). (Over the 2,000-draw validation with the
// skin off fcl/substep itself pierced on 10 draws and analytic on 13-21; with it, none: README
// "Penetration".) Planted with the skin off (2026-12-24): the closed form's contact frequency
// quartered: 7.16 / 6.21 mm, pierced, fails (halved: 3.45 / 3.60 mm, passes).
TEST(Shoot, AnalyticPenetrationStaysInTheSkinOnFastShots) {
  for (const char* np : {"fcl", "sdf"})
    for (const auto& [y, z] : {std::pair{0.02, -0.79}, std::pair{0.3, -0.79}, std::pair{0.02, -0.5}}) {
      ShootConfig cfg = Shot(y, z, "kinematic");
      cfg.target.velocity = {-6.0, 0.0, 0.0};
      cfg.target.position = {8.0 + 6.0 * 0.40, y, z};
      cfg.capture.stop_at_verdict = true;
      cfg.contact.narrow_phase = np;
      cfg.contact.stepping = "analytic";
      const ShotResult r = SimulateShot(cfg, Mavic());
      ASSERT_TRUE(r.net.status.ok()) << r.net.status.message;
      std::printf("[ fast ] %s (%.2f, %.2f): %s, first contact %.4f s, max penetration %.2f mm, %ld pierced queries, "
                  "%ld analytic steps, %ld rolled back\n",
                  np, y, z, OutcomeName(r.verdict.outcome), r.verdict.first_contact_time, 1e3 * r.max_penetration,
                  r.pierced_queries, r.analytic_steps, r.analytic_rollbacks);
      EXPECT_GT(r.verdict.first_contact_time, 0.0) << np << " " << y << " " << z << ": the shot must hit";
      EXPECT_GT(r.analytic_steps, 0) << np << " " << y << " " << z;
      EXPECT_LT(r.max_penetration, cfg.contact.thickness) << np << " " << y << " " << z;
      EXPECT_EQ(r.pierced_queries, 0) << np << " " << y << " " << z;
    }
}

// Issue 11 D3, the stiffened skin (contact.stiffness_mass, contact.h): validation draws of seed 3
// (2,000 box draws) on which the truth without the skin, fcl/substep, reaches the thread's axis
// (315, 885, 1280: 5.5 mm, pierced) or the skin (1433: 5.46 mm), each the default shot with the
// draw's launch (45 degrees down, the shooter's velocity) and kinematic target (position, velocity,
// yaw), as `netcatch envelope replay` resolves them, to the verdict: with the default contact
// (since 2026-12-25 the stiffened skin, stiffness_mass 8 g beyond 1.5 mm) every one stays inside
// the 5 mm skin with no pierced query, for fcl/substep (the truth) and sdf/analytic (the fast
// path). Measured: 2.69, 4.53, 2.32, 3.11 mm (fcl/substep), 2.64, 1.80, 2.12, 1.69 mm
// (sdf/analytic over the states it keeps; 2.87, 3.77, 3.15, 2.05 mm with its discarded trials
// counted, as before 2026-12-25). Planted: the skin off: 315, 885, 1280 pierce and 1433 reaches
// 5.46 mm in fcl/substep, 315 and 1280 pierce in sdf/analytic: fails. Draw 473 (kFastPathDeepDraw,
// below) too: 1.69 mm fcl/substep, 1.93 mm sdf/analytic; with the analytic stepping's discarded
// trials counted in max_penetration (the code before 2026-12-25): 5.22 mm, fails. (The analytic
// stepping's stiffened-skin check removed, the four still passed on 2026-12-25 01:00: 2.15-3.50 mm;
// over the 2,000 draws it left one pierced draw, 187: 6.07 mm, README "Penetration".)
struct ValidationDraw {
  int draw;
  Vec3d shooter_velocity, target_position, target_velocity;
  double target_yaw;
};
const ValidationDraw kPiercingDraws[] = {
    {315, {5.845857731543042, -1.4002667988018966, 0.9818176327839891},
     {9.461572601911813, -1.099682196852051, -7.274400099724694},
     {-1.3392743288661033, -0.2756502326772567, 3.2471236084256714}, 5.7430275938676685},
    {885, {5.107840836971788, -1.3974551231328471, -0.2498840523552821},
     {1.9829814682541498, -1.3308908208967871, -2.1479406656942843},
     {1.7273054961227787, 1.3617771458559857, -5.541606462969466}, 1.5219964431261102},
    {1280, {4.068163856576682, 0.377723274772781, -0.48241350615338185},
     {4.813254201923844, 1.674302631407938, -4.945082459169016},
     {3.9877695973675555, -2.6779494963423796, 3.2435412518680713}, 1.9424350511036312},
    {1433, {2.43586755584351, 0.22372635454206957, -0.012978052901379655},
     {4.079585823596293, -1.088563710393299, -5.642667161746807},
     {-0.7470038562606834, 0.354133466250292, 2.4479626942315047}, 2.5049754071710204},
};

// Draw 473 of the same validation: sdf/analytic with the stiffened skin reported 5.22 mm (the only
// draw of the 2,000 at >= 5 mm), a depth of trial states the analytic stepping then discarded; over
// the states it keeps, 1.93 mm (fcl/substep 1.69 mm).
const ValidationDraw kFastPathDeepDraw = {
    473, {-0.05046884114989769, 1.517855978522801, 1.2658431586523218},
    {4.498885769633562, -0.39080613666059505, -1.8678505251249422},
    {-3.43637002727112, -1.2932078927007449, -2.4211883676052306}, 1.09457606299675};

// The draws were found in a validation of the drag-free truth (the default net until 2026-12-25).
ShootConfig DrawShot(const ValidationDraw& d) {
  ShootConfig cfg = LoadConfig<ShootConfig>(DataDir() + "/scenarios/shoot_drag_free.yaml", {});
  cfg.launch.direction = {0.7071067811865476, 0.0, -0.7071067811865475};
  cfg.launch.shooter_velocity = d.shooter_velocity;
  cfg.target.motion = "kinematic";
  cfg.target.position = d.target_position;
  cfg.target.velocity = d.target_velocity;
  cfg.target.yaw = d.target_yaw;
  cfg.capture.stop_at_verdict = true;
  return cfg;
}

TEST(Shoot, StiffenedSkinKeepsTheTruthsPiercingDrawsInTheSkin) {
  std::vector<ValidationDraw> draws(std::begin(kPiercingDraws), std::end(kPiercingDraws));
  draws.push_back(kFastPathDeepDraw);
  for (const ValidationDraw& d : draws)
    for (const auto& [np, stepping] : {std::pair{"fcl", "substep"}, std::pair{"sdf", "analytic"}}) {
      ShootConfig cfg = DrawShot(d);
      cfg.contact.narrow_phase = np;
      cfg.contact.stepping = stepping;  // the default contact: the stiffened skin, 8 g beyond 1.5 mm
      const ShotResult r = SimulateShot(cfg, Mavic());
      ASSERT_TRUE(r.net.status.ok()) << r.net.status.message;
      std::printf("[ skin ] draw %d %s/%s: %s, first contact %.4f s, max penetration %.2f mm, %ld pierced queries, "
                  "%ld analytic steps, %ld rolled back\n",
                  d.draw, np, stepping, OutcomeName(r.verdict.outcome), r.verdict.first_contact_time,
                  1e3 * r.max_penetration, r.pierced_queries, r.analytic_steps, r.analytic_rollbacks);
      EXPECT_GT(r.verdict.first_contact_time, 0.0) << d.draw << " " << np << ": the shot must hit";
      EXPECT_LT(r.max_penetration, cfg.contact.thickness) << d.draw << " " << np << "/" << stepping;
      EXPECT_EQ(r.pierced_queries, 0) << d.draw << " " << np << "/" << stepping;
    }
}

// The stiffened skin keeps the laws of the other contacts: net + free target conserve momentum
// through the impact in both steppings (the added spring force is applied equal and opposite like
// the rest), and it acts: started at 0.2 mm (the momentum shot's contacts stay shallower than the
// default 1.5 mm) the target's velocity differs from today's law's, and the analytic stepping
// substeps most steps it took in closed form without the key (its contacts lie deeper than 0.2 mm
// most of the time); started below the shot's deepest contact (5 mm) it changes nothing, bit for
// bit. Planted: the analytic stepping's stiffened-skin check removed: 683 closed-form steps
// instead of 226 (721 without the key), fails.
TEST(Shoot, StiffenedSkinConservesMomentum) {
  for (const char* stepping : {"substep", "analytic"}) {
    const MomentumRun off = MomentumShot(stepping, "sdf", "force", 0.0);
    const MomentumRun run = MomentumShot(stepping, "sdf", "force", 0.008, 2e-4);
    ASSERT_TRUE(run.r.net.status.ok()) << run.r.net.status.message;
    ASSERT_GE(run.r.verdict.first_contact_time, 0.0) << stepping;
    std::printf("[ skin ] momentum shot %s: target %.4f m/s (key off %.4f), max penetration %.2f mm (%.2f), "
                "%ld analytic steps (%ld), %ld rolled back (%ld), |dp| / |p0| %.2e\n",
                stepping, run.r.target.v.back().norm(), off.r.target.v.back().norm(), 1e3 * run.r.max_penetration,
                1e3 * off.r.max_penetration, run.r.analytic_steps, off.r.analytic_steps, run.r.analytic_rollbacks,
                off.r.analytic_rollbacks, (run.p1 - run.p0).norm() / run.p0.norm());
    EXPECT_GT(run.r.target.v.back().norm(), 0.5) << stepping;
    EXPECT_LE((run.p1 - run.p0).norm(), 1e-9 * run.p0.norm()) << stepping << " " << (run.p1 - run.p0).transpose();
    EXPECT_GT(off.r.max_penetration, 2e-4) << stepping << ": the stiffened part must be reached";
    EXPECT_NE(run.r.target.v.back(), off.r.target.v.back()) << stepping << ": the stiffened skin must act";
    if (std::string(stepping) == "analytic") {  // measured 226 of 721 (planted, no check: 683)
      EXPECT_LT(run.r.analytic_steps, off.r.analytic_steps / 2) << "contacts beyond stiff_depth are substepped";
    }
    // Below stiff_depth the law is today's: with it above every depth of the shot, bit for bit.
    ASSERT_LT(off.r.max_penetration, 0.005) << stepping;
    const MomentumRun shallow = MomentumShot(stepping, "sdf", "force", 0.008, 0.005);
    EXPECT_EQ(shallow.r.final_state, off.r.final_state) << stepping;
  }
}

// The skin off (`contact.stiffness_mass` 0) is the contact law that was the default until
// 2026-12-25 (main 8f6c12c), bit for bit: draw 1433 of seed 3 (kPiercingDraws), whose contacts go
// beyond stiff_depth (5.46 mm in fcl/substep, 2.41 mm in sdf/analytic), gives with the key at 0
// exactly what main 4528a2a's `netcatch shoot` (contact code of 8f6c12c) wrote for it with the key
// at 0 (stats.json contact, nodes.npz's last positions: /work/out/skin/old1433_* of 2026-12-25).
// And the default is the stiffened skin: the same shot with the defaults differs (measured: 3.11 mm
// fcl/substep, 1.69 mm sdf/analytic over the states it keeps).
TEST(Shoot, SkinOffIsTheFormerLawBitForBit) {
  struct Former {
    const char* np;
    const char* stepping;
    double max_penetration;
    long queries, near_substeps;
    Vec3d node0, node364;  // m, world, at the last output (0.425 s)
  };
  const Former former[] = {
      {"fcl", "substep", 0.005457586395165457, 23873, 23955,
       {4.8896900384059645, -0.13047772409509295, -4.913654374539006},
       {6.159465457524785, -0.3157780958594405, -6.795709734208374}},
      {"sdf", "analytic", 0.0024086893833091803, 10939, 9525,
       {4.949785827493921, -0.22338929736972854, -4.840656865601581},
       {6.180435403258481, -0.31562658380753755, -6.770942256171427}},
  };
  const ValidationDraw& d = kPiercingDraws[3];
  ASSERT_EQ(d.draw, 1433);
  EXPECT_EQ(ContactParams{}.stiffness_mass, 0.008) << "the stiffened skin is the default contact";
  EXPECT_EQ(ContactParams{}.stiff_depth, 0.0015);
  for (const Former& f : former) {
    ShootConfig cfg = DrawShot(d);
    cfg.contact.narrow_phase = f.np;
    cfg.contact.stepping = f.stepping;
    const ShotResult on = SimulateShot(cfg, Mavic());  // the default: the skin on
    cfg.contact.stiffness_mass = 0.0;
    const ShotResult off = SimulateShot(cfg, Mavic());
    ASSERT_TRUE(off.net.status.ok()) << off.net.status.message;
    ASSERT_TRUE(on.net.status.ok()) << on.net.status.message;
    const auto node = [&](int i) {
      return Vec3d{off.final_state[3 * i], off.final_state[3 * i + 1], off.final_state[3 * i + 2]};
    };
    std::printf("[ skin ] draw 1433 %s/%s key 0: max penetration %.17g m, %ld queries, %ld substeps, "
                "node 0 (%.17g, %.17g, %.17g), node 364 (%.17g, %.17g, %.17g); default: %.17g m\n",
                f.np, f.stepping, off.max_penetration, off.contact_queries, off.near_substeps, node(0)[0],
                node(0)[1], node(0)[2], node(364)[0], node(364)[1], node(364)[2], on.max_penetration);
    EXPECT_EQ(off.max_penetration, f.max_penetration) << f.np << "/" << f.stepping;
    EXPECT_EQ(off.contact_queries, f.queries) << f.np << "/" << f.stepping;
    EXPECT_EQ(off.near_substeps, f.near_substeps) << f.np << "/" << f.stepping;
    EXPECT_EQ(node(0), f.node0) << f.np << "/" << f.stepping;
    EXPECT_EQ(node(364), f.node364) << f.np << "/" << f.stepping;
    EXPECT_NE(on.max_penetration, off.max_penetration) << f.np << "/" << f.stepping << ": the default must be the skin";
  }
}

TEST(Shoot, BadInputNamesTheKey) {
  auto expect_key = [](const std::function<void()>& f, const std::string& key) {
    try {
      f();
      ADD_FAILURE() << "no ConfigError for " << key;
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.key(), key) << e.what();
    }
  };
  const std::string path = DataDir() + "/scenarios/shoot_default.yaml";
  expect_key([&] { LoadConfig<ShootConfig>(path, {"solver.method=bullet"}); }, "solver.method");
  expect_key([&] { LoadConfig<ShootConfig>(path, {"target.inertia=[0.01,0,0.01]"}); }, "target.inertia");
  expect_key([&] { LoadConfig<ShootConfig>(path, {"target.motion=flying"}); }, "target.motion");
  expect_key([&] { LoadTargetMesh("meshes/no_such_mesh.obj"); }, "target.mesh");
  expect_key([&] { LoadConfig<ShootConfig>(path, {"contact.stiffness_mass=-1e-3"}); }, "contact.stiffness_mass");
  expect_key([&] { LoadConfig<ShootConfig>(path, {"contact.stiffness_mass=0.5"}); }, "contact.stiffness_mass");
  // The stiffened skin's own substeps (contact.stiff_step_fraction): a fraction in [0, 2], only
  // with a skin to substep and with the whole-net substep stepping of symplectic Euler.
  expect_key([&] { LoadConfig<ShootConfig>(path, {"contact.stiff_step_fraction=-0.5"}); }, "contact.stiff_step_fraction");
  expect_key([&] { LoadConfig<ShootConfig>(path, {"contact.stiff_step_fraction=3"}); }, "contact.stiff_step_fraction");
  expect_key([&] { LoadConfig<ShootConfig>(path, {"contact.stiff_step_fraction=1", "contact.stiffness_mass=0"}); },
             "contact.stiff_step_fraction");
  expect_key([&] { LoadConfig<ShootConfig>(path, {"contact.stiff_step_fraction=1", "contact.stepping=analytic"}); },
             "contact.stiff_step_fraction");
  expect_key([&] { LoadConfig<ShootConfig>(path, {"contact.stiff_step_fraction=1", "solver.explicit_scheme=rk4"}); },
             "contact.stiff_step_fraction");
  expect_key([&] {  // a tiny fraction would split a substep into 1.6e9 (fuzz_cli's 1e-9): refused before a step
    SimulateShot(LoadConfig<ShootConfig>(path, {"contact.stiff_step_fraction=1e-9"}), Mavic());
  }, "contact.stiff_step_fraction");
  expect_key([&] {  // the stiffened skin must start inside the contact radius R (5.5 mm)
    SimulateShot(LoadConfig<ShootConfig>(path, {"contact.stiffness_mass=0.008", "contact.stiff_depth=0.0055"}), Mavic());
  }, "contact.stiff_depth");
  // An open mesh (one triangle) cannot bound a volume for contact.
  const std::string open = (test::ScratchPath("open_mesh.obj")).string();
  std::ofstream(open) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  expect_key([&] { LoadTargetMesh(open); }, "target.mesh");
  const std::string junk = (test::ScratchPath("junk_mesh.obj")).string();
  std::ofstream(junk) << "this is not a mesh\n";
  expect_key([&] { LoadTargetMesh(junk); }, "target.mesh");
}

// Issue 11 D3 on the default net (250 g weights, air drag; data/nets/default.yaml): the draws on
// which the truth (fcl/substep) with the default contact (8 g beyond 1.5 mm) pierces: seed 1's
// 2,000-draw calibration 518, 1976, 269, 631, 946 and seed 3's out-of-sample 991, 1541, each the
// default shot with the draw's launch (45 degrees down, the shooter's velocity), wind and kinematic
// target, as `netcatch envelope replay` resolves them, to the verdict (its config.resolved.yaml
// differs from shoot_default.yaml in exactly these keys). Measured with the default contact
// (2026-12-25, replays and this test planted): 7.20, 6.06, 5.50, 5.50, 5.50, 5.50, 5.50 mm, 132,
// 448, 4, 20, 3, 11, 4 pierced queries: fails. With the skin law of contact.h (the stiffened
// skin's substeps: stiffness_mass 0.04, stiff_step_fraction 1.0): 3.50, 2.62, 2.06, 1.54, 2.65,
// 1.69, 2.73 mm, none pierced, the same 7 verdicts as the default contact (grazed, captured,
// grazed, captured, captured, grazed, grazed). ~12 s of CPU in release.
struct AirDraw {
  int seed, draw;
  double wind_x;
  Vec3d shooter_velocity, target_position, target_velocity;
  double target_yaw;
};
const AirDraw kAirPiercedDraws[] = {
    {1, 518, 1.8273991404449523, {0.12935274040479383, 0.6644336051189295, -0.9058695816339748},
     {1.234132550730855, -0.32276139714419316, -1.5923553362310237},
     {-4.367274461627804, -0.8969215500543626, 1.9042789421352238}, 2.933638011339837},
    {1, 1976, 1.7524753449717334, {2.890488220526149, -1.607845468213788, -1.3803091481400713},
     {4.144933324504624, 1.3190631428633788, -4.510181401951353},
     {1.4100687481803567, -2.949391655979348, 1.0319166120871002}, 2.8691038871470256},
    {1, 269, -1.0059697243773549, {3.1201187289132415, 0.5589341535245613, -0.6967801133308458},
     {5.965561446742951, 0.9307947663306795, -6.6350922143288615},
     {-0.45714458581246364, 0.273493560746462, 2.3973543359371545}, 4.040282152787365},
    {1, 631, 1.7826808354823598, {1.1230698949038582, -1.0315798075360045, 0.5754878857151065},
     {4.692183366651874, 0.4044159812646564, -2.346739980082405},
     {-5.859098176871656, 0.39560757415111053, 0.4537300006355296}, 2.1654179174988437},
    {1, 946, -1.1103054822238525, {4.037288573799885, -0.5939754471639285, -0.9780907235387575},
     {2.9625880053200286, 1.8012971200258114, -5.5334742455140855},
     {4.4604004263999, -3.2744493555008933, 1.8721467366354752}, 0.018501055431294055},
    {3, 991, -2.2644601173317915, {3.646152149870942, -0.013826495146522788, -1.1722240471726542},
     {3.921370901108144, 0.05688255324525571, -3.480248370290205},
     {-4.34470576522974, -2.891153292369037, -1.9496846810370103}, 5.357720854109999},
    {3, 1541, 0.502390570856829, {4.828498207385143, 0.2731692813616573, -0.7198615425827462},
     {7.396316182015041, 0.2654902033736457, -7.313502098734238},
     {-0.177943532591409, -2.0333196987797604, -0.1068827769584029}, 6.246117042917892},
};

ShootConfig AirDrawShot(const AirDraw& d) {
  ShootConfig cfg = LoadConfig<ShootConfig>(DataDir() + "/scenarios/shoot_default.yaml", {});
  cfg.net.wind = {d.wind_x, 0.0, 0.0};
  cfg.launch.direction = {0.7071067811865476, 0.0, -0.7071067811865475};
  cfg.launch.shooter_velocity = d.shooter_velocity;
  cfg.target.position = d.target_position;
  cfg.target.velocity = d.target_velocity;
  cfg.target.yaw = d.target_yaw;
  return cfg;
}

// The skin law for 250 g weights (contact.h): the 40 g skin with its own substeps.
void SetAirSkin(ShootConfig* cfg) {
  cfg->contact.stiffness_mass = 0.04;
  cfg->contact.stiff_step_fraction = 1.0;
}

TEST(Shoot, SkinSubstepsKeepTheAirNetsPiercedDrawsInTheSkin) {
  ASSERT_EQ(LoadConfig<ShootConfig>(DataDir() + "/scenarios/shoot_default.yaml", {}).net.corner_mass, 0.25);
  for (const AirDraw& d : kAirPiercedDraws) {
    ShootConfig cfg = AirDrawShot(d);
    SetAirSkin(&cfg);
    ASSERT_EQ(cfg.contact.narrow_phase, "fcl");  // the truth
    ASSERT_EQ(cfg.contact.stepping, "substep");
    const ShotResult r = SimulateShot(cfg, Mavic());
    ASSERT_TRUE(r.net.status.ok()) << r.net.status.message;
    std::printf("[ skin ] seed %d draw %d: %s, first contact %.4f s, max penetration %.2f mm, %ld pierced queries, "
                "%ld near substeps\n",
                d.seed, d.draw, OutcomeName(r.verdict.outcome), r.verdict.first_contact_time, 1e3 * r.max_penetration,
                r.pierced_queries, r.near_substeps);
    EXPECT_GT(r.verdict.first_contact_time, 0.0) << d.draw << ": the shot must hit";
    EXPECT_LT(r.max_penetration, cfg.contact.thickness) << "seed " << d.seed << " draw " << d.draw;
    EXPECT_EQ(r.pierced_queries, 0) << "seed " << d.seed << " draw " << d.draw;
  }
}

// The skin's substeps keep the pair's momentum (every substep applies the contact force equal and
// opposite, whatever its length) and the shot is the same bytes when run again; they act: started
// at 0.2 mm (this shot's contacts stay shallower than 1.5 mm) the substeps near the target are
// more than those of the mass-proportional law alone (no contact stiffened, none split) and the
// shot differs from the 40 g skin without its substeps (that one shortens every substep near the
// target to its stability bound instead). Measured: 17,545 near substeps (mass-proportional 12,768,
// 40 g without the key 23,142), |dp| / |p0| 9e-16. The impulse of the first 13 ms after contact
// (this shot, 40 g beyond 0.2 mm) against the same law at step_fraction 0.0125 (97,356 substeps):
// +2.7 % with the key at 1.0, +1.2 % at 0.5, +0.3 % at 0.25; -3.2 % for the 40 g skin without it
// (its final target speed is not a convergent figure: 1.60-1.81 m/s over these schemes). ~1.6 s.
TEST(Shoot, SkinSubstepsConserveMomentumAndRepeat) {
  const MomentumRun plain = MomentumShot("substep", "fcl", "split", 0.0);
  const MomentumRun global = MomentumShot("substep", "fcl", "split", 0.04, 2e-4);
  const MomentumRun run = MomentumShot("substep", "fcl", "split", 0.04, 2e-4, 1.0);
  const MomentumRun again = MomentumShot("substep", "fcl", "split", 0.04, 2e-4, 1.0);
  ASSERT_TRUE(run.r.net.status.ok()) << run.r.net.status.message;
  ASSERT_GE(run.r.verdict.first_contact_time, 0.0);
  std::printf("[ skin ] momentum shot: target %.4f m/s (mass-proportional %.4f, 40 g global %.4f), max penetration "
              "%.2f mm (%.2f, %.2f), near substeps %ld (%ld, %ld), |dp| / |p0| %.2e\n",
              run.r.target.v.back().norm(), plain.r.target.v.back().norm(), global.r.target.v.back().norm(),
              1e3 * run.r.max_penetration, 1e3 * plain.r.max_penetration, 1e3 * global.r.max_penetration,
              run.r.near_substeps, plain.r.near_substeps, global.r.near_substeps,
              (run.p1 - run.p0).norm() / run.p0.norm());
  EXPECT_GT(run.r.target.v.back().norm(), 0.5);
  EXPECT_LE((run.p1 - run.p0).norm(), 1e-9 * run.p0.norm()) << (run.p1 - run.p0).transpose();
  EXPECT_GT(plain.r.max_penetration, 2e-4) << "the stiffened part must be reached";
  EXPECT_GT(run.r.near_substeps, plain.r.near_substeps) << "stiffened contacts are substepped";
  EXPECT_LT(run.r.near_substeps, global.r.near_substeps) << "only while a contact is stiffened";
  EXPECT_NE(run.r.final_state, global.r.final_state);
  EXPECT_EQ(run.r.final_state, again.r.final_state) << "same config, same bytes";
  EXPECT_EQ(run.r.target.v.back(), again.r.target.v.back());
  EXPECT_EQ(run.r.max_penetration, again.r.max_penetration);
}

}  // namespace
}  // namespace netcatch

namespace netcatch {
namespace {

// TargetPathAt: cubic Hermite in (p, v) reproduces a cubic exactly between samples, the
// acceleration is linear, and past either end the end sample's parabola continues.
TEST(Shoot, TabulatedPathIsHermiteAndContinuesAsAParabola) {
  auto cubic = [](double t) { return Eigen::Vector3d(1 + 2 * t - t * t + 0.5 * t * t * t, -3 * t, 0.25 * t * t); };
  auto dcubic = [](double t) { return Eigen::Vector3d(2 - 2 * t + 1.5 * t * t, -3.0, 0.5 * t); };
  auto ddcubic = [](double t) { return Eigen::Vector3d(-2 + 3 * t, 0.0, 0.5); };
  std::vector<TargetPathSample> path;
  for (int k = 0; k <= 5; ++k) {
    const double t = 0.2 * k;
    path.push_back({t, cubic(t), dcubic(t), ddcubic(t)});
  }
  Eigen::Vector3d p, v, a;
  for (double t : {0.0, 0.05, 0.31, 0.5, 0.77, 0.999, 1.0}) {
    TargetPathAt(path, t, p, v, a);
    EXPECT_LT((p - cubic(t)).norm(), 1e-12) << t;
    EXPECT_LT((v - dcubic(t)).norm(), 1e-12) << t;
    EXPECT_LT((a - ddcubic(t)).norm(), 1e-12) << t;  // linear in t: exact for this cubic
  }
  TargetPathAt(path, 1.3, p, v, a);
  const auto& e = path.back();
  EXPECT_LT((p - (e.p + 0.3 * e.v + 0.045 * e.a)).norm(), 1e-12);
  EXPECT_LT((v - (e.v + 0.3 * e.a)).norm(), 1e-12);
}

// A shot whose target follows a tabulated path sampled from its own constant-acceleration
// parabola (Hermite is exact on it) gives the parabola's verdict and first contact; a path that
// swerves away before the net arrives turns the capture into a miss.
TEST(Shoot, TabulatedPathReplacesTheParabola) {
  ShootConfig cfg = Shot(0.05, -0.75, "kinematic");
  cfg.target.velocity = {1.0, 0.5, 0.0};
  cfg.target.acceleration = {0.0, 0.0, 0.0};
  cfg.target.position = {8.0 - 0.39, 0.05 - 0.2, -0.75};  // reaches the net's centre at ~0.39 s
  cfg.capture.stop_at_verdict = true;
  cfg.duration = 0.6;
  const ShotResult ref = SimulateShot(cfg, Mavic());
  ASSERT_EQ(ref.verdict.outcome, CaptureVerdict::Outcome::kCaptured);
  ShootConfig tab = cfg;
  const Eigen::Vector3d p0(cfg.target.position[0], cfg.target.position[1], cfg.target.position[2]), v0(1.0, 0.5, 0.0);
  for (int k = 0; k <= 25; ++k) tab.target.path.push_back({0.02 * k, p0 + v0 * 0.02 * k, v0, Eigen::Vector3d::Zero()});
  const ShotResult r = SimulateShot(tab, Mavic());
  EXPECT_EQ(r.verdict.outcome, ref.verdict.outcome);
  EXPECT_NEAR(r.verdict.first_contact_time, ref.verdict.first_contact_time, 1e-9);
  // Swerve: from 0.1 s on the target leaves sideways at 15 m/s (no net reaches it).
  ShootConfig away = cfg;
  for (int k = 0; k <= 25; ++k) {
    const double t = 0.02 * k;
    const Eigen::Vector3d v = t < 0.1 ? v0 : Eigen::Vector3d(1.0, 15.0, 0.0);
    const Eigen::Vector3d p = t < 0.1 ? Eigen::Vector3d(p0 + v0 * t) : Eigen::Vector3d(p0 + v0 * 0.1 + v * (t - 0.1));
    away.target.path.push_back({t, p, v, Eigen::Vector3d::Zero()});
  }
  EXPECT_NE(SimulateShot(away, Mavic()).verdict.outcome, CaptureVerdict::Outcome::kCaptured);
  // A free target cannot follow a path.
  away.target.motion = "free";
  EXPECT_THROW(away.Validate(), ConfigError);
}

}  // namespace
}  // namespace netcatch
