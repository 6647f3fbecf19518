// Rigid-body quadrotor with motor lag and linear drag, RK4 (see quadrotor.h).
#include "netcatch/pursuit/quadrotor.h"

#include <algorithm>
#include <cmath>
#include <type_traits>

#include "netcatch/core/state_bound.h"

namespace netcatch::pursuit {

void QuadParams::Check(const std::string& prefix) const {
  for (int i = 0; i < 3; ++i) {
    if (!(inertia[i] > 0)) throw ConfigError(JoinKey(prefix, "inertia"), FormatValue(inertia), "must be 3 numbers > 0 (kg m^2)");
    if (!(max_moment[i] > 0))
      throw ConfigError(JoinKey(prefix, "max_moment"), FormatValue(max_moment), "must be 3 numbers > 0 (N m)");
  }
  // A principal inertia triple must satisfy the triangle inequalities of a physical body.
  if (inertia[0] + inertia[1] < inertia[2] || inertia[1] + inertia[2] < inertia[0] || inertia[0] + inertia[2] < inertia[1])
    throw ConfigError(JoinKey(prefix, "inertia"), FormatValue(inertia), "must satisfy the triangle inequality (Jxx + Jyy >= Jzz, ...)");
}

bool QuadState::Bounded() const {
  return p.allFinite() && StateBounded(v.data(), 3) && StateBounded(q.coeffs().data(), 4) && StateBounded(w.data(), 3) &&
         StateBounded(&f, 1) && StateBounded(tau.data(), 3);
}

Quadrotor::Quadrotor(const QuadParams& params, double gravity) : params_(params), g_(gravity) {
  J_ = ToVec(params.inertia).asDiagonal();
  J_inv_ = J_.inverse();
}

QuadCommand Quadrotor::Clamp(const QuadCommand& c) const {
  QuadCommand o;
  o.f = std::clamp(c.f, 0.0, params_.max_thrust);
  for (int i = 0; i < 3; ++i) o.tau[i] = std::clamp(c.tau[i], -params_.max_moment[i], params_.max_moment[i]);
  return o;
}

Quadrotor::Deriv Quadrotor::F(const QuadState& s, const QuadCommand& c, const Vec3& wind) const {
  Deriv d;
  const Mat3 R = s.q.toRotationMatrix();
  d.dp = s.v;
  d.dv = Vec3(0, 0, -g_) + (s.f * R.col(2) - params_.drag_coefficient * (s.v - wind)) / params_.mass;
  // q' = 1/2 q (x) [0, w]
  const Eigen::Quaterniond qw = s.q * Eigen::Quaterniond(0, s.w.x(), s.w.y(), s.w.z());
  d.dq = 0.5 * Eigen::Vector4d(qw.w(), qw.x(), qw.y(), qw.z());
  d.dw = J_inv_ * (s.tau - s.w.cross(J_ * s.w));
  d.df = (c.f - s.f) / params_.motor_time_constant;
  d.dtau = (c.tau - s.tau) / params_.motor_time_constant;
  return d;
}

namespace {
QuadState Add(const QuadState& s, double h, const auto& d) {
  QuadState o;
  o.p = s.p + h * d.dp;
  o.v = s.v + h * d.dv;
  o.q = Eigen::Quaterniond(s.q.w() + h * d.dq[0], s.q.x() + h * d.dq[1], s.q.y() + h * d.dq[2], s.q.z() + h * d.dq[3]);
  o.w = s.w + h * d.dw;
  o.f = s.f + h * d.df;
  o.tau = s.tau + h * d.dtau;
  return o;
}
}  // namespace

void Quadrotor::Step(QuadState& s, const QuadCommand& cmd_in, double dt, const Vec3& wind) const {
  const QuadCommand c = Clamp(cmd_in);
  const Deriv k1 = F(s, c, wind);
  const Deriv k2 = F(Add(s, dt / 2, k1), c, wind);
  const Deriv k3 = F(Add(s, dt / 2, k2), c, wind);
  const Deriv k4 = F(Add(s, dt, k3), c, wind);
  auto comb = [](const auto& a, const auto& b, const auto& cc, const auto& d) {
    using T = std::decay_t<decltype(a)>;
    return T((a + 2 * b + 2 * cc + d) / 6.0);
  };
  s.p += dt * comb(k1.dp, k2.dp, k3.dp, k4.dp);
  s.v += dt * comb(k1.dv, k2.dv, k3.dv, k4.dv);
  const Eigen::Vector4d dq = comb(k1.dq, k2.dq, k3.dq, k4.dq);
  s.q = Eigen::Quaterniond(s.q.w() + dt * dq[0], s.q.x() + dt * dq[1], s.q.y() + dt * dq[2], s.q.z() + dt * dq[3]);
  s.q.normalize();
  s.w += dt * comb(k1.dw, k2.dw, k3.dw, k4.dw);
  s.f += dt * (k1.df + 2 * k2.df + 2 * k3.df + k4.df) / 6.0;
  s.tau += dt * comb(k1.dtau, k2.dtau, k3.dtau, k4.dtau);
}

}  // namespace netcatch::pursuit
