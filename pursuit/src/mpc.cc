// Analytic unconstrained MPC, eq. (6); see mpc.h.
#include "netcatch/pursuit/mpc.h"

#include <Eigen/Dense>

namespace netcatch::pursuit {

void MpcParams::Check(const std::string& prefix) const {
  for (int i = 0; i < 3; ++i) {
    if (!(q[i] >= 0)) throw ConfigError(JoinKey(prefix, "q"), FormatValue(q), "must be 3 numbers >= 0 (1/m^2)");
    if (!(r[i] > 0)) throw ConfigError(JoinKey(prefix, "r"), FormatValue(r), "must be 3 numbers > 0 (s^4/m^2)");
  }
}

AnalyticMpc::AnalyticMpc(const MpcParams& p) : p_(p), K_(p.horizon) {
  const double dt = p.dt;
  Eigen::MatrixXd Phi = Eigen::MatrixXd::Zero(K_, K_);
  psi_p_ = Eigen::VectorXd::Ones(K_);
  psi_v_.resize(K_);
  kdt_.resize(K_);
  for (int k = 1; k <= K_; ++k) {
    psi_v_[k - 1] = k * dt;
    kdt_[k - 1] = k * dt;
    for (int j = 0; j <= k - 1; ++j) Phi(k - 1, j) = dt * dt / 2 + (k - 1 - j) * dt * dt;
  }
  for (int a = 0; a < 3; ++a) {
    const Eigen::MatrixXd H = p.q[a] * Phi.transpose() * Phi + p.r[a] * Eigen::MatrixXd::Identity(K_, K_);
    Eigen::MatrixXd G = H.ldlt().solve(p.q[a] * Phi.transpose());
    g0_.push_back(G.row(0));
    gain_.push_back(std::move(G));
  }
}

Eigen::MatrixXd AnalyticMpc::Solve(const Vec6& x0, const Vec6& xe) const {
  Eigen::MatrixXd U(K_, 3);
  for (int a = 0; a < 3; ++a) {
    const Eigen::VectorXd err = (xe[a] + kdt_.array() * xe[3 + a]).matrix() - (psi_p_ * x0[a] + psi_v_ * x0[3 + a]);
    U.col(a) = gain_[a] * err;
  }
  return U;
}

Vec3 AnalyticMpc::FirstInput(const Vec6& x0, const Vec6& xe) const {
  Vec3 u;
  for (int a = 0; a < 3; ++a) {
    // err(k) = p_exp(k) - p(k)|_{U=0} = (xe_p - x0_p) + k dt (xe_v - x0_v)
    const double dp = xe[a] - x0[a], dv = xe[3 + a] - x0[3 + a];
    u[a] = g0_[a].sum() * dp + g0_[a].dot(kdt_) * dv;
  }
  return u;
}

}  // namespace netcatch::pursuit
