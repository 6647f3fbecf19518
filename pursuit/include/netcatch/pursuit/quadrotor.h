// netcatch/pursuit/quadrotor.h — rigid-body quadrotor: parameters (a config schema), state, and one
// fixed physics step (classical RK4).
//
// Model (world ENU W, body FLU B, SI units):
//   p' = v
//   m v' = -m g e3 + f R e3 - D (v - wind)          collective thrust f along body z, linear drag D
//   q' = 1/2 q (x) [0, w]                            unit quaternion (body -> world), never Euler angles
//   J w' = tau - w x J w
//   f' = (f_cmd - f) / tau_motor,  tau' = (tau_cmd - tau) / tau_motor   first-order motor lag
// Commands are clamped to the thrust and moment limits before they enter the lag. The quaternion is
// renormalised after each step. Parameters live in data/vehicles/*.yaml with units and sources.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "netcatch/core/config.h"
#include "netcatch/pursuit/interfaces.h"

namespace netcatch::pursuit {

/// Physical parameters of one quadrotor (schema: data/vehicles/m300.yaml, mavic.yaml).
struct QuadParams {
  std::string name = "generic";
  double mass = 1.0;                         // kg, take-off mass incl. payload
  Vec3d inertia{0.01, 0.01, 0.02};           // kg m^2, principal moments Jxx, Jyy, Jzz (body FLU)
  double max_thrust = 20.0;                  // N, collective thrust limit (min 0)
  Vec3d max_moment{1.0, 1.0, 0.2};           // N m, |tau_x|, |tau_y|, |tau_z| limits
  double motor_time_constant = 0.03;         // s, first-order lag of thrust and moments
  double drag_coefficient = 0.3;             // N s/m, linear drag D (isotropic)
  double max_speed = 15.0;                   // m/s, speed the planner may ask for
  double max_tilt_deg = 35.0;                // deg, tilt the position loop may ask for
  double radius = 0.3;                       // m, bounding-sphere radius (separation, contact)

  template <class V>
  void Visit(V& v) {
    v("name", name, Field{"-", "vehicle name"});
    v("mass", mass, Field{"kg", "take-off mass incl. payload"}.Positive());
    v("inertia", inertia, Field{"kg m^2", "principal moments of inertia Jxx, Jyy, Jzz (body FLU)"});
    v("max_thrust", max_thrust, Field{"N", "collective thrust limit"}.Positive());
    v("max_moment", max_moment, Field{"N m", "body moment limits |tau_x|, |tau_y|, |tau_z|"});
    v("motor_time_constant", motor_time_constant, Field{"s", "first-order motor lag"}.Positive());
    v("drag_coefficient", drag_coefficient, Field{"N s/m", "linear drag coefficient"}.NonNegative());
    v("max_speed", max_speed, Field{"m/s", "speed limit of the planner"}.Positive());
    v("max_tilt_deg", max_tilt_deg, Field{"deg", "tilt limit of the position loop"}.Range(1, 80));
    v("radius", radius, Field{"m", "bounding-sphere radius"}.Positive());
  }
  /// Cross-field checks (called by the owning config's Validate); prefix = key path of this section.
  void Check(const std::string& prefix) const;
};

struct QuadState {
  Vec3 p = Vec3::Zero();                          // m, world
  Vec3 v = Vec3::Zero();                          // m/s, world
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();  // body -> world
  Vec3 w = Vec3::Zero();                          // rad/s, body angular velocity
  double f = 0.0;                                 // N, actual collective thrust (after the lag)
  Vec3 tau = Vec3::Zero();                        // N m, actual body moment (after the lag)

  Mat3 R() const { return q.toRotationMatrix(); }
  /// p finite; v, q, w, f and tau finite and within kStateBound (core/state_bound.h: a diverged
  /// vehicle, e.g. an unstable motor lag, fails here long before anything overflows).
  bool Bounded() const;
  VehicleSnapshot Snapshot() const { return {p, R(), v}; }
};

struct QuadCommand {
  double f = 0.0;                 // N, collective thrust
  Vec3 tau = Vec3::Zero();        // N m, body moment
};

class Quadrotor {
 public:
  Quadrotor(const QuadParams& params, double gravity);
  const QuadParams& params() const { return params_; }
  const Mat3& J() const { return J_; }
  /// The command after clamping to the limits.
  QuadCommand Clamp(const QuadCommand& c) const;
  /// One RK4 step of dt (s) with the (clamped) command held constant and a constant wind (m/s, world).
  void Step(QuadState& s, const QuadCommand& cmd, double dt, const Vec3& wind = Vec3::Zero()) const;
  /// Hover thrust m g (N).
  double HoverThrust() const { return params_.mass * g_; }
  double gravity() const { return g_; }

 private:
  struct Deriv {
    Vec3 dp, dv;
    Eigen::Vector4d dq;  // w, x, y, z
    Vec3 dw;
    double df;
    Vec3 dtau;
  };
  Deriv F(const QuadState& s, const QuadCommand& c, const Vec3& wind) const;

  QuadParams params_;
  double g_;
  Mat3 J_, J_inv_;
};

inline Vec3 ToVec(const Vec3d& a) { return {a[0], a[1], a[2]}; }

}  // namespace netcatch::pursuit
