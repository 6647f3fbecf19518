// netcatch/core/state_bound.h — the one test of "this state has blown up", shared by every net
// integrator's driver (fixed_step.cc's explicit schemes and Bullet, net_shot.cc's CVODE loop,
// shoot.cc's contact steppers) and by the pursuit loop's vehicles (pursuit/quadrotor.h
// QuadState::Bounded, checked by PursuitSim after every physics step).
//
// A state blows up when an entry is not finite, or when it is finite but absurd: an unstable step
// or a wrong force sign can grow the net exponentially for a whole shot without overflowing (a
// planted force-sign bug grew it to 1e67 m with status "complete", closing21.md), so finiteness
// alone lets such a run report success. Every entry of our net states is a position (m, world
// frame) or a velocity (m/s); a real shot stays within ~100 m and ~100 m/s (a 1 s shot at the
// launcher's 30 m/s spans ~30 m), so kStateBound = 1e6 is four orders of magnitude above any
// physical state and far below where a divergence overflows.
// (duration <= 100 s keeps even a 100 s free fall at 4.9e4 m.) Inputs that put a real state past it
// (a launch at 1e6 m/s) end the same way: the thread and contact laws mean nothing there.
// Vehicles: a pursuit trial may run for hours of simulated time and place its scenario anywhere, so
// a vehicle's position is only required finite; its rates (velocity m/s, angular velocity rad/s) and
// its actuator state (thrust N, moment N m) are bounded by kStateBound: a quadrotor of the loop
// moves at ~10 m/s, turns at ~10 rad/s and pushes ~10-50 N, and a diverging vehicle (an unstable
// motor lag under RK4 grows ~19 % per physics step) crosses 1e6 in those long before its position
// or anything else overflows.
#pragma once

#include <cmath>
#include <cstddef>

namespace netcatch {

inline constexpr double kStateBound = 1e6;  // m or m/s: a state entry beyond it has diverged
/// How the drivers' messages (status non_finite) name the failed test.
inline constexpr char kStateBoundFailure[] = "non-finite or diverged state (an entry beyond 1e6 m or m/s)";
/// The pursuit loop's message (a vehicle's position non-finite, or a rate or actuator beyond 1e6).
inline constexpr char kVehicleStateBoundFailure[] =
    "a vehicle state became non-finite or diverged (position not finite, or a velocity, angular velocity, "
    "thrust or moment beyond 1e6 in SI units)";

/// True when every entry of y[0..n) is finite and |y[i]| <= kStateBound (NaN fails both).
inline bool StateBounded(const double* y, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i)
    if (!(std::fabs(y[i]) <= kStateBound)) return false;
  return true;
}

}  // namespace netcatch
