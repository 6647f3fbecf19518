// The synthetic bearing sensor and the sensor factory registry. See sensing.h.
#include "netcatch/pursuit/sensing.h"

#include <cmath>
#include <map>
#include <mutex>
#include <numbers>

namespace netcatch::pursuit {

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;

// An orthonormal basis (e1, e2) of the plane normal to the unit vector g.
void TangentBasis(const Vec3& g, Vec3& e1, Vec3& e2) {
  const Vec3 helper = std::abs(g.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  e1 = g.cross(helper).normalized();
  e2 = g.cross(e1);
}

struct Registry {
  std::mutex mutex;
  std::map<std::string, BearingSensorFactory> factories;
};
Registry& GetRegistry() {
  static Registry r;
  return r;
}
}  // namespace

Vec3 PerturbBearing(const Vec3& g, double sigma, std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  const double n1 = n(rng);
  const double n2 = n(rng);
  Vec3 e1, e2;
  TangentBasis(g, e1, e2);
  return (g + sigma * (n1 * e1 + n2 * e2)).normalized();
}

SyntheticBearingSensor::SyntheticBearingSensor(const SensingParams& p)
    : p_(p), fov_(p.fov == "rect" ? Fov::kRect : p.fov == "cone" ? Fov::kCone : Fov::kNone) {}

bool SyntheticBearingSensor::Visible(const Vec3& g_W, double range, const Mat3& R_WC) const {
  if (!(range <= p_.max_range)) return false;
  const Vec3 g_C = R_WC.transpose() * g_W;  // optical frame: z forward, x right, y down
  if (fov_ == Fov::kRect) {
    if (!(g_C.z() > 0)) return false;
    return std::atan2(std::abs(g_C.x()), g_C.z()) <= p_.fov_horizontal_half_angle_deg * kDeg &&
           std::atan2(std::abs(g_C.y()), g_C.z()) <= p_.fov_vertical_half_angle_deg * kDeg;
  }
  if (fov_ == Fov::kCone) {
    const double angle = std::atan2(g_C.head<2>().norm(), g_C.z());
    return angle <= p_.fov_cone_half_angle_deg * kDeg;
  }
  return true;
}

Bearing SyntheticBearingSensor::Measure(const SensorContext& ctx, std::mt19937_64& rng) {
  // Fixed draw order: dropout, then the two noise normals (always drawn).
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const bool dropped = u(rng) < p_.dropout_probability;
  Bearing b;
  b.t_measured = ctx.t;
  b.p_W = ctx.p_WCam;
  const Vec3 d = ctx.target.p_W - ctx.p_WCam;
  const double range = d.norm();
  const Vec3 g_true = range > 0 ? Vec3(d / range) : Vec3(Vec3::UnitX());
  const Vec3 g_noisy = PerturbBearing(g_true, p_.noise_sigma, rng);
  b.valid = !dropped && range > 0 && Visible(g_true, range, ctx.R_WC);
  b.g_W = g_noisy;

  if (p_.latency <= 0) return b;
  buffer_.push_back(b);
  // Deliver the newest measurement taken at least `latency` ago, once; older due ones are
  // superseded. Invalid when none is due (the first `latency` seconds).
  const double due = ctx.t - p_.latency + 1e-9;
  Bearing out;
  out.t_measured = ctx.t - p_.latency;
  out.p_W = ctx.p_WCam;
  while (!buffer_.empty() && buffer_.front().t_measured <= due) {
    out = buffer_.front();
    buffer_.pop_front();
  }
  return out;
}

void RegisterBearingSensorFactory(const std::string& name, BearingSensorFactory fn) {
  Registry& r = GetRegistry();
  std::lock_guard<std::mutex> lock(r.mutex);
  r.factories[name] = std::move(fn);
}

std::unique_ptr<BearingSensor> MakeBearingSensor(const SensingParams& p, int pursuer) {
  if (p.model == "synthetic") return std::make_unique<SyntheticBearingSensor>(p);
  BearingSensorFactory fn;
  {
    Registry& r = GetRegistry();
    std::lock_guard<std::mutex> lock(r.mutex);
    auto it = r.factories.find(p.model);
    if (it != r.factories.end()) fn = it->second;
  }
  if (!fn)
    throw ConfigError("sensing.model", "'" + p.model + "'",
                      "has no sensor factory registered in this program (vision needs the render module; "
                      "use synthetic)");
  return fn(p, pursuer);
}

}  // namespace netcatch::pursuit
