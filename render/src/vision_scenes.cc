// Seeded evaluation sequences (vision_scenes.h).
#include "netcatch/render/vision_scenes.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include <Eigen/Geometry>

#include "netcatch/core/rng.h"

namespace netcatch::render {

void SceneConfig::Validate(const std::string& prefix) const {
  // Size bound (issue 13): 1e5 frames is ~5-15 min of rendering and detection.
  constexpr double kMaxFrames = 1e5;
  if (double(sequences) * frames > kMaxFrames)
    throw ConfigError(JoinKey(prefix, "sequences"), FormatValue(sequences),
                      "x " + JoinKey(prefix, "frames") + " (" + FormatValue(frames) + ") must be <= " +
                          FormatValue(kMaxFrames) + " frames (208x the default evaluation's 16 x 30; ~5-15 min of "
                          "rendering and detection): lower one of them");
  if (range_max < range_min)
    throw ConfigError(JoinKey(prefix, "range_max"), FormatValue(range_max), "must be >= " + JoinKey(prefix, "range_min") + " (" + FormatValue(range_min) + " m)");
  if (camera_altitude_max < camera_altitude_min)
    throw ConfigError(JoinKey(prefix, "camera_altitude_max"), FormatValue(camera_altitude_max),
                      "must be >= " + JoinKey(prefix, "camera_altitude_min") + " (" + FormatValue(camera_altitude_min) + " m)");
  if (pursuers_in_view > pursuers - 1)
    throw ConfigError(JoinKey(prefix, "pursuers_in_view"), FormatValue(pursuers_in_view),
                      "must be <= " + JoinKey(prefix, "pursuers") + " - 1 (" + FormatValue(pursuers - 1) + "; pursuer 0 carries the camera)");
}

namespace {
constexpr double kDeg = M_PI / 180.0;
constexpr double kPursuerRadius = 0.74;  // m, bounding sphere of pursuer_m300.obj
constexpr double kTargetRadius = 0.21;   // m, bounding sphere of target_mavic.obj

Eigen::Vector3d Dir(double az, double el) {
  return {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)};
}
// A direction at angle theta from the optical axis of `frame`, towards image angle phi.
Eigen::Vector3d Offset(const Eigen::Matrix3d& frame, double theta, double phi) {
  return (frame * Eigen::Vector3d(std::tan(theta) * std::cos(phi), std::tan(theta) * std::sin(phi), 1.0)).normalized();
}
Eigen::Matrix3d YawTilt(double yaw, double roll, double pitch) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}
}  // namespace

std::vector<SceneSample> GenerateSequence(const SceneConfig& cfg, const Intrinsics& K, int index, std::uint64_t seed) {
  std::mt19937_64 rng = RngStreams(seed).Stream("vision.sequence." + std::to_string(index));
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::normal_distribution<double> N(0.0, 1.0);
  auto uni = [&](double lo, double hi) { return lo + (hi - lo) * U(rng); };

  // Stratified: sequence i looks at the sky when floor((i + 1) f) > floor(i f), so any run of
  // sequences has the fraction f of sky ones, evenly interleaved.
  const bool sky = std::floor((index + 1) * cfg.sky_fraction + 1e-9) > std::floor(index * cfg.sky_fraction + 1e-9);
  const double hfov = 2 * std::atan(0.5 * K.width / K.fx);
  const double vfov = 2 * std::atan(0.5 * K.height / K.fy);

  const double h = uni(cfg.camera_altitude_min, cfg.camera_altitude_max);
  const Eigen::Vector3d cam_p(uni(-100, 100), uni(-100, 100), h);
  const double r0 = uni(cfg.range_min, cfg.range_max), r1 = uni(cfg.range_min, cfg.range_max);
  const double az0 = uni(-M_PI, M_PI);
  const double el0 = sky ? uni(8, 45) * kDeg : -uni(12, 55) * kDeg;
  // Angular rate of the line of sight from the target's speed across it (at the middle range).
  const double rate = cfg.target_speed / (0.5 * (r0 + r1));
  const double rate_dir = uni(-M_PI, M_PI);
  // Gimbal error: smooth offsets of the optical axis from the line of sight.
  const double amp_x = cfg.max_offset_fraction * 0.5 * hfov * U(rng), amp_y = cfg.max_offset_fraction * 0.5 * vfov * U(rng);
  const double fq_x = uni(0.2, 1.0), fq_y = uni(0.2, 1.0), ph_x = uni(0, 2 * M_PI), ph_y = uni(0, 2 * M_PI);
  const double t_yaw0 = uni(-M_PI, M_PI), t_yaw_rate = uni(-1, 1);
  const double t_roll = uni(-15, 15) * kDeg, t_pitch = uni(-15, 15) * kDeg;

  // Pursuers in view: fixed in the line-of-sight frame, beside the target.
  struct Placed { double theta, phi, range, yaw; };
  std::vector<Placed> in_view;
  for (int k = 0; k < cfg.pursuers_in_view; ++k) {
    Placed p;
    const double r_mid = 0.5 * (r0 + r1);
    p.range = uni(std::max(4.0, 0.5 * r_mid), std::min(1.5 * r_mid, 80.0));
    const double theta_min = 2.0 * kPursuerRadius / (p.range - kPursuerRadius) + 2.0 * kTargetRadius / cfg.range_min;
    const double theta_max = std::max(1.3 * theta_min, 0.4 * hfov);
    p.theta = uni(theta_min, theta_max);
    p.phi = uni(-M_PI, M_PI);
    p.yaw = uni(-M_PI, M_PI);
    in_view.push_back(p);
  }
  std::vector<Eigen::Vector3d> behind_offsets;
  for (int j = 1 + cfg.pursuers_in_view; j < cfg.pursuers; ++j)
    behind_offsets.emplace_back(uni(-8, 8), uni(-8, 8), uni(-2, 2));

  std::vector<SceneSample> out;
  for (int f = 0; f < cfg.frames; ++f) {
    SceneSample s;
    s.sequence = index;
    s.frame = f;
    s.sky = sky;
    s.t = f * cfg.dt;
    const double r = r0 + (r1 - r0) * (cfg.frames > 1 ? f / double(cfg.frames - 1) : 0.0);
    const double az = az0 + rate * s.t * std::cos(rate_dir);
    double el = el0 + rate * s.t * std::sin(rate_dir);
    el = sky ? std::clamp(el, 5 * kDeg, 60 * kDeg) : std::min(el, -8 * kDeg);
    // Keep the target above the ground: limit the depression angle at this range.
    const double el_floor = std::asin(std::clamp((cfg.target_min_altitude - h) / r, -1.0, 1.0));
    el = std::max(el, el_floor);
    const Eigen::Vector3d los = Dir(az, el);
    s.scene.target.p_W = cam_p + r * los;
    s.scene.target.R_WB = YawTilt(t_yaw0 + t_yaw_rate * s.t, t_roll, t_pitch);
    // The camera looks along the line of sight with the gimbal error.
    const Eigen::Matrix3d los_frame = LookRotation(los);
    const double ox = amp_x * std::sin(2 * M_PI * fq_x * s.t + ph_x), oy = amp_y * std::sin(2 * M_PI * fq_y * s.t + ph_y);
    const Eigen::Vector3d fwd = (los_frame * Eigen::Vector3d(std::tan(ox), std::tan(oy), 1.0)).normalized();
    s.cam.R_WC = LookRotation(fwd);
    s.cam.p_WCam = cam_p;
    // Pursuer 0 carries the camera: its body is level, yawed along the camera axis.
    BodyPose observer;
    observer.R_WB = YawTilt(std::atan2(fwd.y(), fwd.x()), 0, 0);
    const Eigen::Vector3d dp(cfg.camera_offset_body[0], cfg.camera_offset_body[1], cfg.camera_offset_body[2]);
    observer.p_W = cam_p - observer.R_WB * dp;  // p_WCam = p_WB + R_WB dp_cam^B
    s.scene.pursuers.push_back(observer);
    for (const Placed& p : in_view) {
      BodyPose b;
      b.p_W = cam_p + p.range * Offset(los_frame, p.theta, p.phi);
      b.p_W.z() = std::max(b.p_W.z(), 2.0);
      b.R_WB = YawTilt(p.yaw, 0, 0);
      s.scene.pursuers.push_back(b);
    }
    for (const Eigen::Vector3d& o : behind_offsets) {
      BodyPose b;
      b.p_W = cam_p - 12.0 * los + o;
      b.p_W.z() = std::max(b.p_W.z(), 2.0);
      s.scene.pursuers.push_back(b);
    }
    s.scene.observer = 0;
    for (std::size_t j = 1; j < s.scene.pursuers.size(); ++j)
      s.neighbours_W.push_back(s.scene.pursuers[j].p_W + cfg.neighbour_position_noise * Eigen::Vector3d(N(rng), N(rng), N(rng)));
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace netcatch::render
