// netcatch/pursuit/interfaces.h — the small interfaces between the pursuit loop's layers.
//
// This header is the contract between the parts of the pursuit loop built in parallel:
//   * the bearing sensor (synthetic here; the vision pipeline of render/ implements the same
//     interface behind `sensing: vision`),
//   * the cooperative estimation network (STT and baselines, with the comms graph inside),
//   * the scenario runner (vehicles, control, formation, gimbals, modes, auto-fire) that wires them.
// Frames: world ENU (W), body FLU (B), camera optical (C: z forward, x right, y down). SI units.
// Keep it small; add to it only what several layers need.
#pragma once

#include <cstdint>
#include <memory>
#include <random>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace netcatch::pursuit {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

/// Rigid pose of one vehicle at one instant (what a sensor or renderer may see of it).
struct VehicleSnapshot {
  Vec3 p_W = Vec3::Zero();        // m, position of the body origin
  Mat3 R_WB = Mat3::Identity();   // body FLU -> world
  Vec3 v_W = Vec3::Zero();        // m/s
};

/// Everything a bearing sensor of pursuer `self` may use at time t: its camera pose and the true
/// scene (the target and every pursuer). Read-only snapshot.
struct SensorContext {
  double t = 0.0;                          // s, simulation time
  int self = 0;                            // index of the observing pursuer
  Vec3 p_WCam = Vec3::Zero();              // m, camera centre: p_WB + R_WB dp_cam^B
  Mat3 R_WC = Mat3::Identity();            // camera optical frame -> world
  VehicleSnapshot target;                  // true target state
  std::vector<VehicleSnapshot> pursuers;   // true pursuer states (index = pursuer id)
};

/// One bearing measurement: unit vector g from the camera to the target, in world coordinates.
struct Bearing {
  bool valid = false;        // false: no detection this step (out of view, dropout, miss)
  double t_measured = 0.0;   // s, time the image/measurement was taken (t - latency)
  Vec3 g_W = Vec3::UnitX();  // unit bearing, world frame
  Vec3 p_W = Vec3::Zero();   // m, camera position when it was taken
};

/// A bearing sensor (synthetic, or the vision pipeline). Called once per pursuer per sensor step.
/// Latency is the sensor's own business: it may return a measurement taken earlier.
class BearingSensor {
 public:
  virtual ~BearingSensor() = default;
  virtual Bearing Measure(const SensorContext& ctx, std::mt19937_64& rng) = 0;
};

/// The cooperative estimation network of all pursuers: per-pursuer estimators plus the comms
/// graph (rates, latency, loss) over which they exchange {g_j, p_j, x^-_j}. The runner calls Step
/// once per estimation step with each pursuer's latest bearing and reads each pursuer's estimate.
class EstimationNetwork {
 public:
  virtual ~EstimationNetwork() = default;
  /// Advance all pursuers' estimators to time t (step dt) with their own bearings (index = pursuer).
  virtual void Step(double t, double dt, const std::vector<Bearing>& bearings, std::mt19937_64& rng) = 0;
  /// Pursuer i's estimate of the target state [p_W; v_W] (m, m/s).
  virtual Vec6 Estimate(int i) const = 0;
  /// Pursuer i's estimate covariance (or the inverse of its information matrix), for logging.
  virtual Mat6 Covariance(int i) const = 0;
  /// True once pursuer i has been initialised by enough bearings to trust its estimate.
  virtual bool Initialised(int i) const = 0;
};

}  // namespace netcatch::pursuit
