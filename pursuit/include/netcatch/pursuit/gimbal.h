// netcatch/pursuit/gimbal.h — two-axis stabilised gimbal camera (paper section IV-A): pitch and yaw
// with independent PID controllers, rate and angle limits, roll held at 0.
//
// Joint state: yaw relative to the body heading (rad) and pitch relative to the horizon (rad,
// negative = looking down); the mount stabilises roll and the body's tilt, as a DJI H20T does.
// The optical axis is f = [cos(pitch) cos(psi), cos(pitch) sin(psi), sin(pitch)], psi = heading +
// yaw. Camera optical frame (OpenCV): z_C = f, x_C = [sin psi, -cos psi, 0] (right), y_C = z_C x x_C
// (down). Camera centre: p_WCam = p_WB + R_WB dp_cam^B.
// Each axis: rate command = PID(angle error), clamped to max_rate (the integral grows only while
// the command is not saturated); the angle is integrated and clamped to its limits (yaw limits
// relative to the body).
#pragma once

#include "netcatch/core/config.h"
#include "netcatch/pursuit/interfaces.h"

namespace netcatch::pursuit {

struct GimbalParams {
  double kp = 6.0;                      // 1/s, PID proportional gain (rate per angle error)
  double ki = 0.5;                      // 1/s^2
  double kd = 0.1;                      // -
  double max_rate_deg = 120.0;          // deg/s, per axis
  double pitch_min_deg = -90.0;         // deg
  double pitch_max_deg = 30.0;          // deg
  double yaw_limit_deg = 320.0;         // deg, |yaw relative to body|
  Vec3d camera_offset{0.15, 0.0, -0.2}; // m, dp_cam^B: camera centre in the body frame
  std::string reference = "bearing";    // bearing (latest detection, else estimate) | estimate
  double bearing_hold = 0.3;            // s, a detection older than this is not used as reference
  double initial_pitch_deg = -15.0;     // deg
  double scan_rate_deg = 30.0;          // deg/s, yaw scan in mode search

  template <class V>
  void Visit(V& v) {
    v("kp", kp, Field{"1/s", "PID proportional gain"}.NonNegative());
    v("ki", ki, Field{"1/s^2", "PID integral gain"}.NonNegative());
    v("kd", kd, Field{"-", "PID derivative gain"}.NonNegative());
    v("max_rate_deg", max_rate_deg, Field{"deg/s", "rate limit per axis"}.Positive());
    v("pitch_min_deg", pitch_min_deg, Field{"deg", "lowest pitch"}.Range(-90, 90));
    v("pitch_max_deg", pitch_max_deg, Field{"deg", "highest pitch"}.Range(-90, 90));
    v("yaw_limit_deg", yaw_limit_deg, Field{"deg", "yaw limit relative to the body"}.Range(0, 360));
    v("camera_offset", camera_offset, Field{"m", "camera centre in the body frame"});
    v("reference", reference, Field{"-", "what the gimbal tracks"}.OneOf({"bearing", "estimate"}));
    v("bearing_hold", bearing_hold, Field{"s", "max age of a detection used as reference"}.NonNegative());
    v("initial_pitch_deg", initial_pitch_deg, Field{"deg", "pitch at start"}.Range(-90, 90));
    v("scan_rate_deg", scan_rate_deg, Field{"deg/s", "yaw scan rate in search"}.NonNegative());
  }
  void Check(const std::string& prefix) const;
};

class Gimbal {
 public:
  explicit Gimbal(const GimbalParams& p);
  /// One controller step of dt towards the world direction d_W (need not be unit) given the body.
  void Track(const Vec3& d_W, const Mat3& R_WB, double dt);
  /// Scan: yaw at the scan rate, pitch to the initial pitch.
  void Scan(const Mat3& R_WB, double dt);
  Vec3 Axis(const Mat3& R_WB) const;                 // optical axis, world
  Mat3 R_WC(const Mat3& R_WB) const;                 // camera optical frame -> world
  Vec3 CameraPosition(const Vec3& p_WB, const Mat3& R_WB) const { return p_WB + R_WB * ToVec3(p_.camera_offset); }
  double yaw() const { return yaw_; }
  double pitch() const { return pitch_; }
  const GimbalParams& params() const { return p_; }

 private:
  static Vec3 ToVec3(const Vec3d& a) { return {a[0], a[1], a[2]}; }
  void Axis1(double err, double& angle, double& integ, double& prev, double lo, double hi, double dt);
  GimbalParams p_;
  double yaw_ = 0, pitch_ = 0;
  double iy_ = 0, ip_ = 0, ey_ = 0, ep_ = 0;
};

}  // namespace netcatch::pursuit
