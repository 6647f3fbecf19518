// CVODE through the shot's ODE system (net + contact + free target): Adams agrees with RK4 on the
// target's velocity 8 ms after an impact 2 m from the muzzle (measured: 0.08 %; RK4 at a fixed
// 2.5 us step through the whole flight so that both reach the impact with the same net state). Slow (CVODE takes small steps through the stiff penalty
// contact: seconds), hence the `validation` label.
// The contact's stiffness against the pierce (issue 9, README "What it does to captures"): centred
// captures of both nets at contact.frequency 5000 (the default until 2026-12-24) have threads
// reaching the target's surface; at the default (20000) none does.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "netcatch/core/config.h"
#include "netcatch/net/aim.h"
#include "netcatch/net/shoot.h"

namespace netcatch {
namespace {

TEST(ShootValidation, AdamsAgreesWithRk4ThroughContact) {
  ShootConfig cfg = LoadConfig<ShootConfig>(DataDir() + "/scenarios/shoot_default.yaml", {});
  // At contact.frequency 5000 (the default until 2026-12-24): Adams is an explicit multistep method,
  // its steps limited by the contact's frequency, and at the default 20000 this shot did not finish
  // within ctest's 900 s (load ~8). The property (CVODE through the contact agrees with RK4) is the
  // coupling's, not the stiffness's. The law of that time, too: the stiffened skin (the default
  // since 2026-12-25) is off, its 8 g spring beyond 1.5 mm being what Adams' steps would follow.
  cfg.contact.frequency = 5000;
  cfg.contact.stiffness_mass = 0.0;
  cfg.target.position = {2.0, 0.0, -0.02};
  cfg.target.motion = "free";
  cfg.duration = 0.1;
  const TriangleMesh mesh = LoadTargetMesh(cfg.target.mesh);
  auto run = [&](const std::string& method, double h) {
    ShootConfig c = cfg;
    c.solver.method = method;
    c.solver.explicit_scheme = "rk4";
    if (h > 0) c.solver.fixed_step = AutoDouble::Of(h);
    c.solver.rtol = 1e-6;
    c.solver.atol = 1e-8;
    const ShotResult r = SimulateShot(c, mesh);
    EXPECT_TRUE(r.net.status.ok()) << method << ": " << r.net.status.message;
    return r;
  };
  const ShotResult rk4 = run("explicit", 2.5e-6);
  const ShotResult adams = run("adams", 0);
  const Eigen::Vector3d v_rk4 = rk4.target.v.back(), v_adams = adams.target.v.back();
  ASSERT_GT(v_rk4.norm(), 0.3);
  EXPECT_LT((v_adams - v_rk4).norm(), 5e-3 * v_rk4.norm()) << v_adams.transpose() << " vs " << v_rk4.transpose();
  EXPECT_LT((adams.target.p.back() - rk4.target.p.back()).norm(), 2e-5);
  EXPECT_GT(adams.net.stats.cvode.steps, 0);
}

// A kinematic hovering Mavic on the net centre's path at `range` (m along the gun axis; the path of
// the scenario's own free flight, as `netcatch shoot --aim`), contact.frequency w (w <= 0: the
// scenario's own, i.e. the default; w > 0: that frequency with the law of its time, the
// stiffened skin off), ended at the verdict.
ShotResult CentredShot(const std::string& scenario, double range, double w, const TriangleMesh& mesh,
                       double corner_speed_change = 0) {
  ShootConfig cfg = LoadConfig<ShootConfig>(DataDir() + "/scenarios/" + scenario, {});
  cfg.launch.corner_speed *= 1 + corner_speed_change;
  NetShotConfig flight = cfg;
  flight.duration = 0.6;  // past 8 m for both nets (0.40 / 0.47 s)
  const CentreAtRange c = CentrePathAt(NetCentrePath(SimulateNet(flight), cfg.launch), cfg.launch, range);
  EXPECT_TRUE(c.reached) << scenario << " " << range;
  cfg.target.position = {c.p_W.x(), c.p_W.y(), c.p_W.z()};
  cfg.target.motion = "kinematic";
  if (w > 0) {
    cfg.contact.frequency = w;
    cfg.contact.stiffness_mass = 0.0;  // the mass-proportional law alone (the default until 2026-12-25)
  }
  cfg.capture.stop_at_verdict = true;
  return SimulateShot(cfg, mesh);
}

// The penalty is mass-proportional (k = m_eff w^2, m_eff about a 0.2 g knot's), so at 5000 rad/s a
// thread pulled by the corner weights over the target reaches its surface (d = R = 5.5 mm), where
// the force stops growing and the net can pass through (contact.h "Limits"; the 250 g air net's
// pocket does so at 5 m: grazed). At the default 20000 the same centred shots stay inside the skin
// and capture. Measured (release, load ~10): 5000 pierces in every case; at 20000 the deepest is
// 1-4 mm.
// The scenarios' contact is the default (one value: ContactParams), checked first.
// The verdict of one shot is chaotic at the rim of the wrapped pocket: since issue 11's free steps
// take the net's own step (108d560), the nominal drag-free 8 m shot springs off the kinematic target
// inside its hold window (grazed, deepest 2.37 mm; the 5 m one too, 1.80 mm) while their 1e-9
// corner-speed twins capture; so the nominal shot and two twins are shot, none may pierce and the
// majority must capture and hold.
TEST(ShootValidation, StiffContactDoesNotPierceCentredCaptures) {
  const TriangleMesh mesh = LoadTargetMesh("meshes/target_mavic.obj");
  for (const char* s : {"shoot_default.yaml", "shoot_air_250g.yaml"})
    EXPECT_EQ(LoadConfig<ShootConfig>(DataDir() + "/scenarios/" + s, {}).contact.frequency, ContactParams{}.frequency)
        << s;
  ASSERT_GE(ContactParams{}.frequency, 20000.0) << "the default contact pierces below 20000 (README)";
  struct Case {
    const char* scenario;
    double range;
  };
  for (const Case& k : {Case{"shoot_default.yaml", 5.0}, Case{"shoot_default.yaml", 8.0},
                        Case{"shoot_air_250g.yaml", 5.0}}) {
    const std::string what = std::string(k.scenario) + " at " + std::to_string(k.range) + " m";
    const ShotResult soft = CentredShot(k.scenario, k.range, 5000, mesh);
    ASSERT_TRUE(soft.net.status.ok()) << what << ": " << soft.net.status.message;
    EXPECT_GT(soft.pierced_queries, 0) << what << ": expected the contact at 5000 rad/s to pierce";
    // The default contact: the nominal shot and two 1e-9 corner-speed twins (above).
    int captured = 0;
    ShotResult stiff;
    for (const double e : {0.0, 1e-9, -1e-9}) {
      stiff = CentredShot(k.scenario, k.range, 0, mesh, e);
      ASSERT_TRUE(stiff.net.status.ok()) << what << ": " << stiff.net.status.message;
      EXPECT_EQ(stiff.pierced_queries, 0) << what << " " << e << ": deepest " << stiff.max_penetration << " m";
      if (stiff.verdict.outcome == CaptureVerdict::Outcome::kCaptured && stiff.verdict.contact_held) ++captured;
    }
    EXPECT_GE(captured, 2) << what << ": captured and held by " << captured << " of 3";
    std::printf("[ pierce ] %s: 5000 rad/s %ld pierced queries (deepest %.2f mm, %s); default %g rad/s deepest %.2f mm\n",
                what.c_str(), soft.pierced_queries, 1e3 * soft.max_penetration, OutcomeName(soft.verdict.outcome),
                ContactParams{}.frequency, 1e3 * stiff.max_penetration);
  }
}

}  // namespace
}  // namespace netcatch
