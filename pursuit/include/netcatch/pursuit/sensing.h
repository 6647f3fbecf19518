// netcatch/pursuit/sensing.h — bearing sensors of the pursuers (paper section IV-D).
//
// The synthetic sensor turns the true scene into the bearing g = (p_T - p_cam) / |p_T - p_cam|
// (world frame) and degrades it like a camera and detector would:
//   * field of view, tested on the true bearing in the camera optical frame (R_WC^T g; z forward,
//     x right, y down): `rect` |atan2(x, z)| <= h and |atan2(y, z)| <= v with z > 0, or `cone`
//     angle(g_C, z_C) <= half-angle; and a maximum range;
//   * dropout: a detection is missed with a fixed probability;
//   * noise: a tangent-plane Gaussian, g' = normalise(g + sigma (n1 e1 + n2 e2)) with e1, e2 an
//     orthonormal basis of the plane normal to g, n1, n2 ~ N(0, 1) (a small random rotation whose
//     angle has std sigma per axis);
//   * latency: every measurement is stored in a ring buffer with the time it was taken; Measure()
//     returns the newest one taken at least `latency` ago, each at most once (invalid when none
//     is due, e.g. during the first `latency` seconds).
// Every call draws the same number of random numbers (dropout, then two normals) whatever the
// outcome, so changing the field of view never shifts the noise of later measurements.
//
// `model: vision` is built by a factory the application registers with
// RegisterBearingSensorFactory("vision", fn); MakeBearingSensor throws a ConfigError naming
// sensing.model when none is registered.
#pragma once

#include <deque>
#include <functional>
#include <memory>
#include <string>

#include "netcatch/pursuit/estimation_config.h"
#include "netcatch/pursuit/interfaces.h"

namespace netcatch::pursuit {

/// The synthetic bearing sensor of one pursuer (keeps its own latency buffer).
class SyntheticBearingSensor final : public BearingSensor {
 public:
  explicit SyntheticBearingSensor(const SensingParams& p);
  Bearing Measure(const SensorContext& ctx, std::mt19937_64& rng) override;
  /// True if the true bearing g_W (unit, world) at range `range` from a camera with orientation
  /// R_WC is inside the field of view and range limit.
  bool Visible(const Vec3& g_W, double range, const Mat3& R_WC) const;

 private:
  SensingParams p_;
  enum class Fov { kNone, kRect, kCone } fov_;
  std::deque<Bearing> buffer_;  // measurements taken, oldest first (latency)
};

/// Perturbs the unit vector g by the tangent-plane Gaussian of std sigma (rad); draws 2 normals.
Vec3 PerturbBearing(const Vec3& g, double sigma, std::mt19937_64& rng);

/// Builds the sensor of pursuer `pursuer` (one instance per pursuer).
using BearingSensorFactory = std::function<std::unique_ptr<BearingSensor>(const SensingParams&, int pursuer)>;
/// Registers (or replaces) the factory of `sensing.model: name`. "synthetic" is built in.
void RegisterBearingSensorFactory(const std::string& name, BearingSensorFactory fn);
/// The sensor for `p.model`; throws ConfigError("sensing.model", ...) if no factory is registered.
std::unique_ptr<BearingSensor> MakeBearingSensor(const SensingParams& p, int pursuer);

}  // namespace netcatch::pursuit
