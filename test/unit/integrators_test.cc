// Integrator checks on the same shot: CVODE converges as rtol tightens, and every integrator
// option agrees with a tight reference within a stated bound.
#include <gtest/gtest.h>

#include "test_util.h"

namespace netcatch {
namespace {

NetShotResult Shot(const std::vector<std::string>& extra, int ns = 10, double duration = 0.15) {
  // CVODE BDF + KLU unless the case says otherwise.
  std::vector<std::string> sets = {"net.nodes_per_side=" + std::to_string(ns), "duration=" + FormatValue(duration),
                                   "output.rate_hz=200", "solver.method=bdf-klu"};
  sets.insert(sets.end(), extra.begin(), extra.end());
  NetShotResult r = SimulateNet(test::Config(sets));
  EXPECT_TRUE(r.status.ok()) << r.status.name() << ": " << r.status.message;
  return r;
}

// Up to full opening (~0.15 s for this net), where a millimetre claim means something.
TEST(Convergence, CornersConvergeAsRtolTightens) {
  const NetShotResult a = Shot({"solver.rtol=1e-4", "solver.atol=1e-7"});
  const NetShotResult b = Shot({"solver.rtol=1e-6", "solver.atol=1e-9"});
  const NetShotResult c = Shot({"solver.rtol=1e-8", "solver.atol=1e-11"});
  const double ac = MaxCornerDistance(a, c), bc = MaxCornerDistance(b, c);
  EXPECT_LT(bc, ac);
  EXPECT_LT(bc, 0.5 * ac);
  EXPECT_LT(bc, 2e-3) << "rtol 1e-6 vs 1e-8 corner distance, m";
  std::printf("corner distance to rtol 1e-8: rtol 1e-4 %.3g m, rtol 1e-6 %.3g m\n", ac, bc);
}

struct Case {
  std::string name;
  std::vector<std::string> sets;
  double bound;  // m, largest corner distance to the reference over the shot
  friend void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }
};

class Agreement : public ::testing::TestWithParam<Case> {};

// Ns = 7 keeps the dense LU affordable. Reference: BDF + KLU at rtol 1e-9.
TEST_P(Agreement, AgreesWithTightReference) {
  static const NetShotResult ref = Shot({"solver.rtol=1e-9", "solver.atol=1e-12"}, 7, 0.12);
  const Case& c = GetParam();
  const NetShotResult r = Shot(c.sets, 7, 0.12);
  const double d = MaxCornerDistance(r, ref);
  std::printf("%-24s max corner distance %.3g m (bound %.3g m)\n", c.name.c_str(), d, c.bound);
  EXPECT_LT(d, c.bound) << c.name;
  EXPECT_EQ(r.trajectory.t.size(), ref.trajectory.t.size());
}

INSTANTIATE_TEST_SUITE_P(
    AllMethods, Agreement,
    ::testing::Values(
        Case{"bdf_klu", {"solver.method=bdf-klu"}, 1e-3},
        Case{"bdf_klu_colamd", {"solver.method=bdf-klu", "solver.klu_ordering=colamd"}, 1e-3},
        Case{"bdf_dense", {"solver.method=bdf-dense"}, 1e-3},
        Case{"bdf_spgmr", {"solver.method=bdf-spgmr"}, 1e-3},
        Case{"bdf_spgmr_block_jacobi", {"solver.method=bdf-spgmr", "solver.preconditioner=block-jacobi"}, 1e-3},
        Case{"adams", {"solver.method=adams"}, 1e-3},
        // Explicit schemes at their automatic (stability-limit) step.
        Case{"explicit_symplectic_euler", {"solver.method=explicit"}, 5e-3},
        Case{"explicit_rk4", {"solver.method=explicit", "solver.explicit_scheme=rk4"}, 5e-3},
        Case{"explicit_symplectic_euler_quarter_step", {"solver.method=explicit", "solver.fixed_step=1.5e-5"}, 1e-3},
        Case{"bullet", {"solver.method=bullet", "solver.fixed_step=2.5e-4", "solver.bullet_iterations=20"}, 5e-2}),
    [](const auto& info) { return info.param.name; });

}  // namespace
}  // namespace netcatch
