// netcatch/pursuit/mpc.h — the analytic unconstrained linear MPC of the paper's eq. (6).
//
// Pursuer model: double integrator x = [p; v] (world), step dt:
//   x(k+1) = A x(k) + B u(k),  A = [I dt I; 0 I],  B = [dt^2/2 I; dt I],  u = acceleration.
// Expected trajectory: the estimated target state plus the pursuer's formation offset,
//   x_exp(0) = x_hat + [dp; 0],  x_exp(k+1) = A x_exp(k)  (constant-velocity prediction).
// Cost (eq. (6)): J(U) = sum_{k=1..K} ||p_exp(k) - p(k)||^2_Q + ||u(k-1)||^2_R over U = u(0..K-1)
// (the paper indexes u(k) inside the sum; u(K) would not affect any p(k <= K), so the sum pairs
// p(k) with the input u(k-1) that precedes it). Q = diag(q), R = diag(r).
// With p(k) = P_psi(k) x(0) + sum_j Phi(k, j) u(j) stacked per axis (the axes decouple because Q and
// R are diagonal): U* = (Phi^T Q Phi + R)^-1 Phi^T Q (P_exp - P_psi x(0)); the gain is computed once
// and only u(0) is applied (receding horizon).
#pragma once

#include <vector>

#include <Eigen/Core>

#include "netcatch/core/config.h"
#include "netcatch/pursuit/interfaces.h"

namespace netcatch::pursuit {

struct MpcParams {
  int horizon = 20;               // K, steps
  double dt = 0.1;                // s, MPC step (prediction grid)
  Vec3d q{1.0, 1.0, 1.0};         // position weights, diag(Q) (1/m^2)
  Vec3d r{0.1, 0.1, 0.1};         // input weights, diag(R) (s^4/m^2); 0.1 tracks a 3 m/s circle to ~0.9 m (paper_sim)
  double max_position_error = 6.0; // m, reference governor of the runner: the expected position is
                                   // pulled to within this distance of the pursuer, keeping the
                                   // unconstrained MPC inside its linear range (tilt-limited
                                   // accelerations otherwise overshoot far slots by metres)

  template <class V>
  void Visit(V& v) {
    // Upper bound (issue 13): the MPC's set-up grows as K^2 (1000 steps: ~1 s; fuzz_cli.py's
    // 50000 ran for hours).
    v("horizon", horizon, Field{"-", "MPC horizon K (steps)"}.AtLeast(1).AtMost(
        1000, "1000 steps of mpc.dt (100 s at 0.1 s) predict far beyond any pursuit (paper: 20)"));
    v("dt", dt, Field{"s", "MPC prediction step"}.Positive());
    v("q", q, Field{"1/m^2", "position weights diag(Q)"});
    v("r", r, Field{"s^4/m^2", "acceleration weights diag(R)"});
    v("max_position_error", max_position_error, Field{"m", "reference governor: largest position error fed to the MPC"}.Positive());
  }
  void Check(const std::string& prefix) const;
};

class AnalyticMpc {
 public:
  explicit AnalyticMpc(const MpcParams& p);
  /// Optimal input sequence U* (K x 3, row k = u(k), m/s^2) for pursuer state x0 = [p; v] and the
  /// expected state x_exp0 = [p_exp(0); v_exp] (both world).
  Eigen::MatrixXd Solve(const Vec6& x0, const Vec6& x_exp0) const;
  /// u(0) only (what is applied), without allocation.
  Vec3 FirstInput(const Vec6& x0, const Vec6& x_exp0) const;
  int horizon() const { return K_; }
  const MpcParams& params() const { return p_; }

 private:
  MpcParams p_;
  int K_;
  std::vector<Eigen::MatrixXd> gain_;   // per axis: (Phi^T Q Phi + R)^-1 Phi^T Q, K x K
  std::vector<Eigen::RowVectorXd> g0_;  // per axis: first row of gain_
  Eigen::VectorXd psi_p_, psi_v_;       // p(k) = p0 + psi_v(k) v0 (psi_p = 1)
  Eigen::VectorXd kdt_;                 // k dt, k = 1..K (expected trajectory)
};

}  // namespace netcatch::pursuit
