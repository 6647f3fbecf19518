// netcatch/net/fixed_step.h — explicit fixed-step baselines for the net: symplectic (semi-implicit)
// Euler, v += h a(r, v); r += h v, and classical RK4. The step is chosen so that it divides the
// output interval.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "netcatch/core/status.h"
#include "netcatch/net/net_dynamics.h"

namespace netcatch {

/// Record callback: (t, state) at each output time; return false to stop (timeout).
using StateRecorder = std::function<bool(double t, const double* s)>;

/// Integrates s (6N, in place) over the output times (first = start time), calling record at each.
/// Returns the status (non_finite if the state blows up); *steps receives the number of steps.
RunStatus IntegrateFixedStep(NetDynamics& dyn, const std::string& scheme, double h_max,
                             const std::vector<double>& times, std::vector<double>& s,
                             const StateRecorder& record, long* steps, double* h_used);

/// The "auto" fixed step of a scheme for this model: the linear stability limit at the
/// Gershgorin frequency bound (2/omega for symplectic Euler, 2.78/omega for RK4).
double AutoFixedStep(const NetModel& m, const std::string& scheme);

}  // namespace netcatch
