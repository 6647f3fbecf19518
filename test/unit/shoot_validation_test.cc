// CVODE through the shot's ODE system (net + contact + free target): Adams agrees with RK4 on the
// target's velocity 8 ms after an impact 2 m from the muzzle (measured: 0.08 %; RK4 at a fixed
// 2.5 us step through the whole flight so that both reach the impact with the same net state). Slow (CVODE takes small steps through the stiff penalty
// contact: seconds), hence the `validation` label.
#include <gtest/gtest.h>

#include "netcatch/core/config.h"
#include "netcatch/net/shoot.h"

namespace netcatch {
namespace {

TEST(ShootValidation, AdamsAgreesWithRk4ThroughContact) {
  ShootConfig cfg = LoadConfig<ShootConfig>(DataDir() + "/scenarios/shoot_default.yaml", {});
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

}  // namespace
}  // namespace netcatch
