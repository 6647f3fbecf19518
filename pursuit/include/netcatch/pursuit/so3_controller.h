// netcatch/pursuit/so3_controller.h — the geometric tracking controller on SO(3) of Lee, Leok and
// McClamroch (2010), driven by a desired acceleration and yaw (the MPC's output, paper section VI-B).
//
//   f_W   = m (a_des + g e3) + D v             desired force (gravity and drag compensated)
//   b3_d  = f_W / |f_W|,  b1_c = [cos yaw, sin yaw, 0],  b2_d = b3_d x b1_c / |.|,  b1_d = b2_d x b3_d
//   f     = f_W . R e3                          collective thrust
//   e_R   = 1/2 vee(R_d^T R - R^T R_d),  e_w = w - R^T R_d w_d   (w_d = 0: commands change at the
//                                                                  control rate, held in between)
//   tau   = -k_R e_R - k_w e_w + w x J w        (gains scaled by J: k_R = J wn^2, k_w = J 2 zeta wn)
// a_des is first limited to |a_des| <= max_accel and to the vehicle's tilt limit.
#pragma once

#include "netcatch/core/config.h"
#include "netcatch/pursuit/quadrotor.h"

namespace netcatch::pursuit {

struct So3Gains {
  double attitude_bandwidth = 12.0;   // rad/s, wn of the attitude loop
  double attitude_damping = 0.9;      // zeta of the attitude loop
  double yaw_bandwidth = 4.0;         // rad/s, wn of the yaw axis
  double max_accel = 8.0;             // m/s^2, limit on |a_des| (horizontal part also tilt-limited)
  double position_kp = 2.0;           // 1/s^2, setpoint mode only (hold/takeoff tests): a = kp e_p + kd e_v
  double position_kd = 2.8;           // 1/s

  template <class V>
  void Visit(V& v) {
    v("attitude_bandwidth", attitude_bandwidth, Field{"rad/s", "natural frequency of the attitude loop"}.Positive());
    v("attitude_damping", attitude_damping, Field{"-", "damping ratio of the attitude loop"}.Positive());
    v("yaw_bandwidth", yaw_bandwidth, Field{"rad/s", "natural frequency of the yaw axis"}.Positive());
    v("max_accel", max_accel, Field{"m/s^2", "limit on the desired acceleration"}.Positive());
    v("position_kp", position_kp, Field{"1/s^2", "PD setpoint gain (position)"}.Positive());
    v("position_kd", position_kd, Field{"1/s", "PD setpoint gain (velocity)"}.Positive());
  }
};

struct AttitudeTarget {
  Mat3 R_d = Mat3::Identity();  // desired attitude
  double f = 0;                 // N, thrust
};

class So3Controller {
 public:
  So3Controller(const Quadrotor& quad, const So3Gains& gains);
  /// The desired acceleration after the acceleration and tilt limits.
  Vec3 LimitAccel(const Vec3& a_des) const;
  /// Thrust and desired attitude from the desired acceleration (m/s^2, world) and yaw (rad).
  AttitudeTarget Outer(const QuadState& s, const Vec3& a_des, double yaw) const;
  /// Body moment from the attitude target (inner loop, run at the physics rate).
  QuadCommand Inner(const QuadState& s, const AttitudeTarget& t) const;
  /// Both loops at once.
  QuadCommand Compute(const QuadState& s, const Vec3& a_des, double yaw) const { return Inner(s, Outer(s, a_des, yaw)); }
  /// PD setpoint law: a = a_ff + kp (p_ref - p) + kd (v_ref - v).
  Vec3 Setpoint(const QuadState& s, const Vec3& p_ref, const Vec3& v_ref, const Vec3& a_ff = Vec3::Zero()) const;

 private:
  const Quadrotor& quad_;
  So3Gains gains_;
  Mat3 kR_, kW_;
  double tan_tilt_;
};

/// Heading of a body (rad): the yaw of its x axis projected on the horizontal plane.
double Heading(const Mat3& R_WB);

}  // namespace netcatch::pursuit
