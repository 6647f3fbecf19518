// netcatch/net/bullet_net.h — the Bullet btSoftBody peer backend (solver.method: bullet).
//
// The same nodes, masses and launch state as the full net, stepped by Bullet's position-based
// soft-body solver so the two can be compared shot for shot. See the .cc for what Bullet's model
// can and cannot represent (it is constraint-based, not Kelvin-Voigt).
#pragma once

#include <vector>

#include "netcatch/core/status.h"
#include "netcatch/net/fixed_step.h"
#include "netcatch/net/net_config.h"
#include "netcatch/net/net_model.h"

namespace netcatch {

struct BulletRunInfo {
  long steps = 0;
  double step = 0;  // s
};

/// Steps the net from s0 (6N) through the output times with Bullet, calling record at each
/// (with s = [r; v], 6N). h: Bullet time step (s), iterations: position-solver iterations.
RunStatus IntegrateBullet(const NetModel& m, const NetShotConfig& cfg, const std::vector<double>& s0, double h,
                          int iterations, const std::vector<double>& times, const StateRecorder& record,
                          BulletRunInfo* info);

}  // namespace netcatch
