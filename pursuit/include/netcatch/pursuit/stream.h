// netcatch/pursuit/stream.h — a synthetic bearing stream for tests and benchmarks of the
// estimators: the paper_sim geometry (paper section VI-A) without vehicle dynamics.
//
// The target flies a horizontal circle (radius 10 m, 3 m/s, altitude 10 m; or a straight line at
// the same speed), n pursuers sit on a circle of radius `formation_radius` around the TRUE target,
// `formation_height` above it, at phases 2 pi i / n + formation_rate t, each camera looking
// straight at the target. Bearings come from SyntheticBearingSensor (noise, dropout, latency) with
// one generator per pursuer derived from the seed; measurement step dt.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "netcatch/pursuit/interfaces.h"

namespace netcatch::pursuit {

struct PaperSimStreamParams {
  int n_pursuers = 4;
  std::string motion = "circle";  // circle | line
  double target_radius = 10.0;    // m (circle)
  double target_speed = 3.0;      // m/s
  double altitude = 10.0;         // m, target height
  double formation_radius = 7.0;  // m, pursuers' horizontal distance to the target
  double formation_height = 2.0;  // m, pursuers above the target
  double formation_rate = 0.0;    // rad/s, rotation of the formation phases
  double dt = 0.1;                // s, measurement step
  double duration = 30.0;         // s
  double bearing_sigma = 0.01;    // rad
  double dropout_probability = 0.0;
  double sensor_latency = 0.0;    // s
};

/// One measurement step: time, true target, each pursuer's bearing (index = pursuer).
struct StreamStep {
  double t = 0.0;
  VehicleSnapshot target;
  std::vector<Bearing> bearings;
};

/// The whole stream (deterministic in params and seed). Step 0 is at t = 0.
std::vector<StreamStep> MakePaperSimStream(const PaperSimStreamParams& p, std::uint64_t seed);

/// Position and velocity errors of a network run over a stream, counted from t >= t_from over
/// every pursuer (an uninitialised pursuer at t >= t_from makes the run not `all_initialised`).
struct StreamErrors {
  double position_rmse = 0.0;        // m
  double position_mean = 0.0;        // m, mean of |p_hat - p|
  double position_max = 0.0;         // m
  double velocity_rmse = 0.0;        // m/s
  bool all_initialised = true;
  bool finite = true;
  int samples = 0;
};

/// Runs `net` over the stream (Step with each step's bearings, dt = stream dt) and scores it.
StreamErrors RunOnStream(EstimationNetwork& net, const std::vector<StreamStep>& stream, double t_from,
                         std::mt19937_64& rng);

}  // namespace netcatch::pursuit
