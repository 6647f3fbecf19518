// The analytic sparse Jacobian against central finite differences of the right-hand side, on
// random states that mix taut, slack and compressed threads, for every drag model.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "netcatch/core/rng.h"
#include "test_util.h"

namespace netcatch {
namespace {

// A random state of an Ns x Ns net: grid spacing scaled per node so threads are stretched (taut),
// shorter than l0 (slack) or much shorter (compressed); random velocities. Threads closer than a
// margin to the kinks of eq. (3) (l = l0 or T = 0) are pushed away by re-drawing, so that the
// central difference does not straddle a kink.
std::vector<double> RandomState(const NetModel& m, std::mt19937_64& rng, int* taut, int* slack) {
  std::uniform_real_distribution<double> U(-1, 1);
  const int N = m.num_nodes;
  for (int attempt = 0; attempt < 10000; ++attempt) {
    std::vector<double> s(6 * N);
    for (int a = 0; a < m.ns; ++a)
      for (int b = 0; b < m.ns; ++b) {
        const int n = m.knot(a, b);
        s[3 * n] = b * m.grid_l0 * (1.0 + 0.05 * U(rng)) + 0.02 * m.grid_l0 * U(rng);
        s[3 * n + 1] = a * m.grid_l0 * (1.0 + 0.05 * U(rng)) + 0.02 * m.grid_l0 * U(rng);
        s[3 * n + 2] = 0.3 * m.grid_l0 * U(rng);
      }
    for (int c = 0; c < 4; ++c) {
      const int g = m.grid_corner[c], n = m.corner_node[c];
      const double f = 0.3 + 0.8 * (0.5 + 0.5 * U(rng));  // 0.3 .. 1.1 of the corner thread
      for (int d = 0; d < 3; ++d) s[3 * n + d] = s[3 * g + d] + f * m.l0.back() / std::sqrt(3.0) * (d == 2 ? 1 : -1);
    }
    for (int i = 0; i < 3 * N; ++i) s[3 * N + i] = 5.0 * U(rng);
    *taut = *slack = 0;
    bool near_kink = false;
    for (int t = 0; t < m.num_threads(); ++t) {
      double d[3], w[3];
      for (int k = 0; k < 3; ++k) {
        d[k] = s[3 * m.tj[t] + k] - s[3 * m.ti[t] + k];
        w[k] = s[3 * N + 3 * m.tj[t] + k] - s[3 * N + 3 * m.ti[t] + k];
      }
      const double l = test::Norm3(d);
      const double rate = (w[0] * d[0] + w[1] * d[1] + w[2] * d[2]) / l;
      const double T = m.k[t] * (l - m.l0[t]) + m.c[t] * rate;
      if (std::fabs(l - m.l0[t]) < 1e-3 * m.l0[t]) near_kink = true;
      if (l > m.l0[t] && std::fabs(T) < 1e-3 * m.k[t] * m.l0[t]) near_kink = true;
      if (l > m.l0[t] && T > 0) {
        ++*taut;
      } else {
        ++*slack;
      }
    }
    if (!near_kink) return s;
  }
  ADD_FAILURE() << "could not draw a state away from the kinks";
  return {};
}

Eigen::MatrixXd Dense(NetDynamics& dyn, const std::vector<double>& y) {
  const auto n = dyn.size();
  std::vector<std::int64_t> colptr(n + 1), rowind(dyn.JacobianNnz());
  std::vector<double> vals(dyn.JacobianNnz());
  dyn.JacobianPattern(colptr.data(), rowind.data());
  EXPECT_EQ(dyn.JacobianValues(0, y.data(), vals.data()), 0);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(n, n);
  for (std::int64_t c = 0; c < n; ++c)
    for (auto k = colptr[c]; k < colptr[c + 1]; ++k) J(rowind[k], c) = vals[k];
  return J;
}

// Central differences with one Richardson extrapolation step, (4 D(h/2) - D(h)) / 3: the stiff
// threads make the plain O(h^2) truncation error (~ T h^2 / (m l^3)) visible on the small drag
// entries; the extrapolated difference is O(h^4).
Eigen::MatrixXd FiniteDifference(NetDynamics& dyn, const std::vector<double>& y) {
  const auto n = dyn.size();
  Eigen::MatrixXd J(n, n);
  std::vector<double> yp = y, fp(n), fm(n);
  auto central = [&](std::int64_t c, double h, Eigen::VectorXd& out) {
    yp[c] = y[c] + h;
    dyn.Rhs(0, yp.data(), fp.data());
    yp[c] = y[c] - h;
    dyn.Rhs(0, yp.data(), fm.data());
    yp[c] = y[c];
    for (std::int64_t r = 0; r < n; ++r) out[r] = (fp[r] - fm[r]) / (2 * h);
  };
  Eigen::VectorXd d1(n), d2(n);
  for (std::int64_t c = 0; c < n; ++c) {
    // Positions: an absolute step well inside the kink margin of RandomState (1e-3 l0), so that no
    // thread crosses l = l0 or T = 0; velocities: relative.
    const double h = c < n / 2 ? 2e-5 : 1e-4 * std::max(1.0, std::fabs(y[c]));
    central(c, h, d1);
    central(c, 0.5 * h, d2);
    J.col(c) = (4.0 * d2 - d1) / 3.0;
  }
  return J;
}

class JacobianTest : public ::testing::TestWithParam<std::string> {};

TEST_P(JacobianTest, MatchesCentralDifferences) {
  const std::string drag = GetParam();
  std::vector<std::string> sets = {"net.nodes_per_side=5", "net.drag_model=" + drag};
  if (drag == "paper") sets.push_back("net.drag_coefficient=0.02");
  if (drag == "air") {
    sets.push_back("net.drag_coefficient=1.2");
    sets.push_back("net.wind=[3, -2, 1]");
  }
  const NetShotConfig cfg = test::Config(sets);
  const NetModel m = BuildNetModel(cfg.net, cfg.gravity);
  NetDynamics dyn(m);
  std::mt19937_64 rng = RngStreams(7).Stream("jacobian-" + drag);
  int total_taut = 0, total_slack = 0;
  for (int trial = 0; trial < 4; ++trial) {
    int taut = 0, slack = 0;
    const std::vector<double> y = RandomState(m, rng, &taut, &slack);
    ASSERT_FALSE(y.empty());
    total_taut += taut;
    total_slack += slack;
    const Eigen::MatrixXd Ja = Dense(dyn, y), Jf = FiniteDifference(dyn, y);
    const double scale = Ja.cwiseAbs().maxCoeff();
    ASSERT_GT(scale, 0);
    // Entry-wise: relative to the entry for large entries, to the matrix scale for small ones.
    double worst = 0;
    Eigen::Index wr = 0, wc = 0;
    for (Eigen::Index r = 0; r < Ja.rows(); ++r)
      for (Eigen::Index c = 0; c < Ja.cols(); ++c) {
        const double err = std::fabs(Ja(r, c) - Jf(r, c)) / (std::fabs(Ja(r, c)) + 1e-6 * scale);
        if (err > worst) { worst = err; wr = r; wc = c; }
      }
    EXPECT_LT(worst, 1e-5) << "drag " << drag << " trial " << trial << ": J(" << wr << "," << wc
                           << ") analytic " << Ja(wr, wc) << " vs FD " << Jf(wr, wc);
  }
  // The draws really mixed the regimes.
  EXPECT_GT(total_taut, 20);
  EXPECT_GT(total_slack, 20);
}

INSTANTIATE_TEST_SUITE_P(AllDragModels, JacobianTest, ::testing::Values("none", "paper", "air"));

TEST(JacobianPattern, StoresEveryDiagonalAndSortedRows) {
  const NetShotConfig cfg = test::Config({"net.nodes_per_side=4"});
  const NetModel m = BuildNetModel(cfg.net, cfg.gravity);
  NetDynamics dyn(m);
  const auto n = dyn.size();
  std::vector<std::int64_t> colptr(n + 1), rowind(dyn.JacobianNnz());
  dyn.JacobianPattern(colptr.data(), rowind.data());
  EXPECT_EQ(colptr[n], dyn.JacobianNnz());
  for (std::int64_t c = 0; c < n; ++c) {
    bool diag = false;
    for (auto k = colptr[c]; k < colptr[c + 1]; ++k) {
      diag = diag || rowind[k] == c;
      if (k > colptr[c]) {
        EXPECT_LT(rowind[k - 1], rowind[k]) << "column " << c;
      }
    }
    EXPECT_TRUE(diag) << "column " << c << " lacks its diagonal entry (KLU needs it)";
  }
}

}  // namespace
}  // namespace netcatch

namespace netcatch {
namespace {

// The vectorised grid kernel computes the same forces as the thread-by-thread reference code
// (up to summation order), on random states, for every drag model.
TEST(GridKernel, EqualsReferenceImplementation) {
  for (const std::string drag : {"none", "paper", "air"}) {
    const NetShotConfig cfg = test::Config({"net.nodes_per_side=9", "net.drag_model=" + drag,
                                            "net.drag_coefficient=0.8", "net.wind=[1, 2, -1]"});
    const NetModel m = BuildNetModel(cfg.net, cfg.gravity);
    NetDynamics dyn(m);
    ASSERT_TRUE(dyn.uses_grid_kernel());
    std::mt19937_64 rng = RngStreams(3).Stream("grid-" + drag);
    int taut = 0, slack = 0;
    const std::vector<double> y = RandomState(m, rng, &taut, &slack);
    const int N = m.num_nodes;
    std::vector<double> a(3 * N), b(3 * N);
    dyn.Acceleration(y.data(), y.data() + 3 * N, a.data());
    dyn.AccelerationReference(y.data(), y.data() + 3 * N, b.data());
    double scale = 0, worst = 0;
    for (int i = 0; i < 3 * N; ++i) scale = std::max(scale, std::fabs(b[i]));
    for (int i = 0; i < 3 * N; ++i) worst = std::max(worst, std::fabs(a[i] - b[i]));
    EXPECT_LT(worst, 1e-13 * scale) << drag;
    EXPECT_GT(taut, 10);
  }
}

}  // namespace
}  // namespace netcatch
