// Two-axis gimbal with independent PID loops; see gimbal.h.
#include "netcatch/pursuit/gimbal.h"

#include <algorithm>
#include <cmath>

#include "netcatch/pursuit/so3_controller.h"

namespace netcatch::pursuit {

namespace {
constexpr double kDeg = M_PI / 180;
double Wrap(double a) { return std::remainder(a, 2 * M_PI); }
}  // namespace

void GimbalParams::Check(const std::string& prefix) const {
  if (!(pitch_min_deg < pitch_max_deg))
    throw ConfigError(JoinKey(prefix, "pitch_max_deg"), FormatValue(pitch_max_deg),
                      "must be > gimbal.pitch_min_deg (" + FormatValue(pitch_min_deg) + " deg)");
}

Gimbal::Gimbal(const GimbalParams& p) : p_(p) { pitch_ = std::clamp(p.initial_pitch_deg, p.pitch_min_deg, p.pitch_max_deg) * kDeg; }

void Gimbal::Axis1(double err, double& angle, double& integ, double& prev, double lo, double hi, double dt) {
  const double deriv = (err - prev) / dt;
  prev = err;
  const double rmax = p_.max_rate_deg * kDeg;
  // Anti-windup by conditional integration: the integral only grows while the rate command is
  // not saturated (a long slew would otherwise wind it up and overshoot for seconds).
  const double unsat = p_.kp * err + p_.ki * (integ + err * dt) + p_.kd * deriv;
  if (std::fabs(unsat) < rmax) integ = std::clamp(integ + err * dt, -0.5, 0.5);
  const double rate = std::clamp(p_.kp * err + p_.ki * integ + p_.kd * deriv, -rmax, rmax);
  angle = std::clamp(angle + rate * dt, lo, hi);
}

void Gimbal::Track(const Vec3& d, const Mat3& R_WB, double dt) {
  const double heading = Heading(R_WB);
  const double want_psi = std::atan2(d.y(), d.x());
  const double want_pitch = std::atan2(d.z(), std::hypot(d.x(), d.y()));
  const double ylim = p_.yaw_limit_deg * kDeg;
  // Yaw error along the shortest way round, unless that would cross the yaw limit.
  double err_y = Wrap(want_psi - (heading + yaw_));
  if (yaw_ + err_y > ylim || yaw_ + err_y < -ylim) err_y = err_y > 0 ? err_y - 2 * M_PI : err_y + 2 * M_PI;
  Axis1(err_y, yaw_, iy_, ey_, -ylim, ylim, dt);
  Axis1(want_pitch - pitch_, pitch_, ip_, ep_, p_.pitch_min_deg * kDeg, p_.pitch_max_deg * kDeg, dt);
}

void Gimbal::Scan(const Mat3&, double dt) {
  const double ylim = p_.yaw_limit_deg * kDeg;
  yaw_ += p_.scan_rate_deg * kDeg * dt;
  if (yaw_ > ylim) yaw_ -= 2 * M_PI;  // keep within the limit (a slip ring would do this)
  if (ylim < M_PI) yaw_ = std::clamp(yaw_, -ylim, ylim);
  const double want = p_.initial_pitch_deg * kDeg;
  pitch_ += std::clamp(want - pitch_, -p_.max_rate_deg * kDeg * dt, p_.max_rate_deg * kDeg * dt);
  iy_ = ip_ = ey_ = ep_ = 0;
}

Vec3 Gimbal::Axis(const Mat3& R_WB) const {
  const double psi = Heading(R_WB) + yaw_;
  return {std::cos(pitch_) * std::cos(psi), std::cos(pitch_) * std::sin(psi), std::sin(pitch_)};
}

Mat3 Gimbal::R_WC(const Mat3& R_WB) const {
  const double psi = Heading(R_WB) + yaw_;
  Mat3 R;
  R.col(2) = Axis(R_WB);
  R.col(0) = Vec3(std::sin(psi), -std::cos(psi), 0);
  R.col(1) = R.col(2).cross(R.col(0));
  return R;
}

}  // namespace netcatch::pursuit
