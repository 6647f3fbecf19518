// Geometric SO(3) controller (Lee, Leok, McClamroch 2010); see so3_controller.h.
#include "netcatch/pursuit/so3_controller.h"

#include <cmath>

namespace netcatch::pursuit {

namespace {
Vec3 Vee(const Mat3& S) { return {S(2, 1), S(0, 2), S(1, 0)}; }
}  // namespace

double Heading(const Mat3& R) { return std::atan2(R(1, 0), R(0, 0)); }

So3Controller::So3Controller(const Quadrotor& quad, const So3Gains& g) : quad_(quad), gains_(g) {
  const Mat3& J = quad.J();
  const Vec3 wn(g.attitude_bandwidth, g.attitude_bandwidth, g.yaw_bandwidth);
  kR_ = J * Mat3(wn.cwiseProduct(wn).asDiagonal());
  kW_ = J * Mat3((2 * g.attitude_damping * wn).asDiagonal());
  tan_tilt_ = std::tan(quad.params().max_tilt_deg * M_PI / 180);
}

Vec3 So3Controller::LimitAccel(const Vec3& a_in) const {
  Vec3 a = a_in;
  const double n = a.norm();
  if (n > gains_.max_accel) a *= gains_.max_accel / n;
  // Tilt limit: |a_xy| <= tan(tilt) (g + a_z), with a_z kept above -0.8 g so thrust stays positive.
  const double g = quad_.gravity();
  a.z() = std::max(a.z(), -0.8 * g);
  const double h = std::hypot(a.x(), a.y());
  const double hmax = tan_tilt_ * (g + a.z());
  if (h > hmax) {
    a.x() *= hmax / h;
    a.y() *= hmax / h;
  }
  return a;
}

AttitudeTarget So3Controller::Outer(const QuadState& s, const Vec3& a_des, double yaw) const {
  const Vec3 a = LimitAccel(a_des);
  const Vec3 fW = quad_.params().mass * (a + Vec3(0, 0, quad_.gravity())) + quad_.params().drag_coefficient * s.v;
  const Vec3 b3 = fW.normalized();
  const Vec3 b1c(std::cos(yaw), std::sin(yaw), 0);
  Vec3 b2 = b3.cross(b1c);
  if (b2.norm() < 1e-6) b2 = b3.cross(Vec3::UnitX());
  b2.normalize();
  AttitudeTarget t;
  t.R_d.col(0) = b2.cross(b3);
  t.R_d.col(1) = b2;
  t.R_d.col(2) = b3;
  t.f = fW.dot(s.R().col(2));
  return t;
}

QuadCommand So3Controller::Inner(const QuadState& s, const AttitudeTarget& t) const {
  const Mat3 R = s.R();
  const Vec3 eR = 0.5 * Vee(t.R_d.transpose() * R - R.transpose() * t.R_d);
  const Vec3 eW = s.w;  // w_d = 0
  QuadCommand c;
  c.f = t.f;
  c.tau = -kR_ * eR - kW_ * eW + s.w.cross(quad_.J() * s.w);
  return quad_.Clamp(c);
}

Vec3 So3Controller::Setpoint(const QuadState& s, const Vec3& p_ref, const Vec3& v_ref, const Vec3& a_ff) const {
  return a_ff + gains_.position_kp * (p_ref - s.p) + gains_.position_kd * (v_ref - s.v);
}

}  // namespace netcatch::pursuit
