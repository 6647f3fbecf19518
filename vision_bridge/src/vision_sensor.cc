// The vision bearing sensor of the pursuit loop (vision_sensor.h).
#include "netcatch/vision_bridge/vision_sensor.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <string>

#include "netcatch/pursuit/sensing.h"
#include "netcatch/render/vision_scenes.h"

namespace netcatch::vision_bridge {

namespace {

constexpr const char* kSettingsKey = "sensing.vision.settings";

std::mutex g_stats_mutex;
VisionLoopStats& GlobalStatsUnlocked() {
  static VisionLoopStats s;
  return s;
}

// A ConfigError from the settings file, re-keyed so the message names the scenario key first.
ConfigError Rekey(const std::string& file, const ConfigError& e) {
  return ConfigError(kSettingsKey, "'" + file + "'", std::string("holds a bad setting: ") + e.what());
}

}  // namespace

void VisionLoopStats::Add(const VisionLoopStats& o) {
  frames += o.frames;
  target_visible += o.target_visible;
  valid += o.valid;
  valid_visible += o.valid_visible;
  correct += o.correct;
  local += o.local;
  render_seconds += o.render_seconds;
  detect_seconds += o.detect_seconds;
  bearing_errors.insert(bearing_errors.end(), o.bearing_errors.begin(), o.bearing_errors.end());
}

VisionLoopStats GlobalVisionStats() {
  std::lock_guard<std::mutex> lock(g_stats_mutex);
  return GlobalStatsUnlocked();
}

void ResetGlobalVisionStats() {
  std::lock_guard<std::mutex> lock(g_stats_mutex);
  GlobalStatsUnlocked() = VisionLoopStats{};
}

render::VisionConfig ResolveVisionConfig(const pursuit::SensingParams& p) {
  const pursuit::VisionSensingParams& v = p.vision;
  render::VisionConfig cfg;
  if (!v.settings.empty()) {
    const std::string path = render::ResolveDataPath(v.settings);
    if (!std::filesystem::is_regular_file(path))
      throw ConfigError(kSettingsKey, "'" + v.settings + "'",
                        "must be a netcatch vision config file (relative to the data folder " + DataDir() +
                            ", or absolute)");
    try {
      cfg = LoadConfig<render::VisionRunConfig>(path, {}).vision;
    } catch (const ConfigError& e) {
      throw Rekey(v.settings, e);
    }
  }
  // The camera and the pixel noise are the scenario's.
  cfg.camera.width = v.camera.width;
  cfg.camera.height = v.camera.height;
  cfg.camera.hfov_deg = v.camera.hfov_deg;
  cfg.camera.fx = v.camera.fx;
  cfg.camera.fy = v.camera.fy;
  cfg.camera.cx = v.camera.cx;
  cfg.camera.cy = v.camera.cy;
  cfg.bearing.pixel_noise_px = v.pixel_noise_px;
  return cfg;
}

std::shared_ptr<render::Renderer> ThreadRenderer(const render::RenderConfig& cfg) {
  // Keyed by the resolved render settings; weak: the renderer dies with the last sensor using it
  // (so no GL context outlives its thread or the program's static destruction).
  thread_local std::map<std::string, std::weak_ptr<render::Renderer>> cache;
  const std::string key = ToYaml(cfg);
  if (auto r = cache[key].lock()) return r;
  std::shared_ptr<render::Renderer> r;
  try {
    r = render::MakeRenderer(cfg);
  } catch (const ConfigError& e) {
    throw ConfigError(kSettingsKey, "(render block)", std::string("cannot make the renderer: ") + e.what());
  }
  cache[key] = r;
  return r;
}

VisionBearingSensor::VisionBearingSensor(const pursuit::SensingParams& p, const render::VisionConfig& cfg,
                                         std::shared_ptr<render::Renderer> renderer)
    : p_(p), renderer_(std::move(renderer)), pipeline_(cfg, renderer_) {
  render::CheckImageSize(*renderer_, cfg.camera, "sensing.vision.camera");  // the scenario's camera (ResolveVisionConfig)
}

VisionBearingSensor::~VisionBearingSensor() {
  std::lock_guard<std::mutex> lock(g_stats_mutex);
  GlobalStatsUnlocked().Add(stats_);
}

void VisionBearingSensor::KnownNeighbours(const pursuit::SensorContext& ctx, std::mt19937_64& rng) {
  neighbours_.clear();
  const int n = static_cast<int>(ctx.pursuers.size());
  if (p_.vision.neighbours == "true") {
    for (int j = 0; j < n; ++j)
      if (j != ctx.self) neighbours_.push_back(ctx.pursuers[j].p_W);
    return;
  }
  // comms: the broadcasts sent now are in flight for neighbour_latency; use the newest one due.
  Broadcast b;
  b.t = ctx.t;
  for (const auto& s : ctx.pursuers) b.p_W.push_back(s.p_W);
  broadcasts_.push_back(std::move(b));
  const double due = ctx.t - p_.vision.neighbour_latency + 1e-9;
  // Before the first broadcast of the run is due, the radio is taken to have been on before the
  // start (pursuers sitting at their start positions): the first positions are known.
  while (broadcasts_.size() > 1 && broadcasts_[1].t <= due) broadcasts_.pop_front();
  const Broadcast* known = &broadcasts_.front();
  std::normal_distribution<double> normal(0.0, 1.0);
  const double s = p_.vision.neighbour_position_sigma;
  for (int j = 0; j < n; ++j) {
    if (j == ctx.self) continue;
    const double nx = normal(rng), ny = normal(rng), nz = normal(rng);  // always drawn
    if (j < static_cast<int>(known->p_W.size()))
      neighbours_.push_back(known->p_W[j] + s * Eigen::Vector3d(nx, ny, nz));
  }
}

pursuit::Bearing VisionBearingSensor::Measure(const pursuit::SensorContext& ctx, std::mt19937_64& rng) {
  using Clock = std::chrono::steady_clock;
  KnownNeighbours(ctx, rng);

  scene_.target.p_W = ctx.target.p_W;
  scene_.target.R_WB = ctx.target.R_WB;
  scene_.pursuers.resize(ctx.pursuers.size());
  for (std::size_t j = 0; j < ctx.pursuers.size(); ++j) {
    scene_.pursuers[j].p_W = ctx.pursuers[j].p_W;
    scene_.pursuers[j].R_WB = ctx.pursuers[j].R_WB;
  }
  scene_.observer = ctx.self;
  render::CameraPose cam;
  cam.R_WC = ctx.R_WC;
  cam.p_WCam = ctx.p_WCam;

  const auto t0 = Clock::now();
  frame_.truth = renderer_->RenderInto(scene_, pipeline_.intrinsics(), cam, frame_.image);
  const auto t1 = Clock::now();
  last_ = pipeline_.Process(frame_.image, cam, neighbours_, rng);
  const auto t2 = Clock::now();

  // Bookkeeping against the ground truth (never fed back into the loop).
  ++stats_.frames;
  stats_.render_seconds += std::chrono::duration<double>(t1 - t0).count();
  stats_.detect_seconds += std::chrono::duration<double>(t2 - t1).count();
  if (last_.local) ++stats_.local;
  const bool visible = !frame_.truth.empty() && frame_.truth[0].visible;
  if (visible) ++stats_.target_visible;
  if (last_.valid) {
    ++stats_.valid;
    if (visible) {
      ++stats_.valid_visible;
      const render::PixelBox& tb = frame_.truth[0].box;
      const double x = last_.detection.box.cx(), y = last_.detection.box.cy();
      if (x >= tb.x0 - 2 && x <= tb.x1 + 2 && y >= tb.y0 - 2 && y <= tb.y1 + 2) {
        ++stats_.correct;
        const Eigen::Vector3d g_true = (ctx.target.p_W - ctx.p_WCam).normalized();
        stats_.bearing_errors.push_back(std::acos(std::clamp(g_true.dot(last_.g_W), -1.0, 1.0)));
      }
    }
  }

  pursuit::Bearing b;
  b.valid = last_.valid;
  b.t_measured = ctx.t;
  b.g_W = last_.g_W;
  b.p_W = ctx.p_WCam;
  if (p_.latency <= 0) return b;
  // Same delivery rule as the synthetic sensor (sensing.h): newest taken >= latency ago, once.
  delay_.push_back(b);
  const double due = ctx.t - p_.latency + 1e-9;
  pursuit::Bearing out;
  out.t_measured = ctx.t - p_.latency;
  out.p_W = ctx.p_WCam;
  while (!delay_.empty() && delay_.front().t_measured <= due) {
    out = delay_.front();
    delay_.pop_front();
  }
  return out;
}

void RegisterVisionSensor() {
  pursuit::RegisterBearingSensorFactory("vision", [](const pursuit::SensingParams& p, int /*pursuer*/) {
    const render::VisionConfig cfg = ResolveVisionConfig(p);
    return std::unique_ptr<pursuit::BearingSensor>(
        std::make_unique<VisionBearingSensor>(p, cfg, ThreadRenderer(cfg.render)));
  });
}

}  // namespace netcatch::vision_bridge
