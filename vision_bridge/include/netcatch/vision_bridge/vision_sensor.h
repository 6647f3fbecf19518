// netcatch/vision_bridge/vision_sensor.h — vision in the pursuit loop: `sensing.model: vision`.
//
// The bridge is the one place that sees both pursuit/ (the BearingSensor interface, the scenario's
// `sensing` section) and render/ (renderer, detector, VisionPipeline); render never includes pursuit
// and pursuit never includes render. Programs call RegisterVisionSensor() once at start (the CLI's
// main, the Python module's init), which registers the factory with
// pursuit::RegisterBearingSensorFactory("vision", ...).
//
// One VisionBearingSensor per pursuer (its own global-local search state), per step:
//   1. the scene: the target and every pursuer from the SensorContext snapshot (true poses: this is
//      what the camera photographs), the observer itself not drawn; the camera pose is the gimbal's
//      (ctx.p_WCam, ctx.R_WC);
//   2. render (OSMesa or EGL, settings' render block), detect in the global frame or the local
//      window (paper section IV-C), eliminate the neighbours (paper section IV-B, DESIGN.md corrected
//      projection) at the positions of sensing.vision.neighbours: `comms` (default) = what the pursuer
//      would know: each other pursuer's broadcast position, neighbour_latency old, with GNSS error
//      N(0, neighbour_position_sigma^2) per axis (3 normals per neighbour, always drawn); during the
//      first neighbour_latency of a run the start positions are known (the radio was on before the
//      start: without them, pursuers standing in each other's view are taken for the target and the
//      estimators initialise on them); `true` = the true current positions;
//   3. the bearing g_W = normalise(R_WC K^-1 [cx + n_x, cy + n_y, 1]^T) of the chosen box, taken at
//      ctx.t from p_WCam;
//   4. latency: the measurement is delivered sensing.latency later, through the same ring buffer
//      rule as the synthetic sensor (the newest one taken at least `latency` ago, each at most once).
//
// Renderers (one GL context each) are not thread-safe and Mesa's dispatch is per thread, so the
// sensors of one thread share one renderer made in that thread (ThreadRenderer), and a batch's
// trials, each run entirely in one worker thread, each get their own: `netcatch batch --jobs J`
// works with vision (J renderers at most). The renderer lives as long as a sensor uses it.
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <random>
#include <vector>

#include "netcatch/pursuit/estimation_config.h"
#include "netcatch/pursuit/interfaces.h"
#include "netcatch/render/renderer.h"
#include "netcatch/render/vision_pipeline.h"

namespace netcatch::vision_bridge {

/// The render::VisionConfig of sensing.vision: the settings file's render / detector / neighbours
/// blocks (in-class defaults when empty), the camera and pixel noise of sensing.vision. Throws
/// ConfigError naming sensing.vision.settings (and the file's key) for a bad or missing file.
render::VisionConfig ResolveVisionConfig(const pursuit::SensingParams& p);

/// The renderer of the calling thread for this render config (made on first use; shared by the
/// thread's sensors while any holds it). Throws ConfigError as render::MakeRenderer, keys prefixed
/// with sensing.vision.settings.
std::shared_ptr<render::Renderer> ThreadRenderer(const render::RenderConfig& cfg);

/// What the vision sensors saw: counts over frames (one frame = one Measure call), timings.
struct VisionLoopStats {
  std::int64_t frames = 0;             // images rendered and searched
  std::int64_t target_visible = 0;     // frames where the target's true box overlaps the image
  std::int64_t valid = 0;              // frames with a detection kept (before latency)
  std::int64_t valid_visible = 0;      // valid frames where the target was visible
  std::int64_t correct = 0;            // valid and the box centre lies within the true box (+2 px)
  std::int64_t local = 0;              // frames searched in the local window
  double render_seconds = 0, detect_seconds = 0;  // wall time rendering / detect+eliminate+bearing
  std::vector<double> bearing_errors;  // rad, angle(g, true bearing) of the correct detections
  void Add(const VisionLoopStats& o);
};

/// The process-wide sum of the stats of every destroyed sensor (for benchmarks and reports).
VisionLoopStats GlobalVisionStats();
void ResetGlobalVisionStats();

/// The vision bearing sensor of one pursuer.
class VisionBearingSensor final : public pursuit::BearingSensor {
 public:
  VisionBearingSensor(const pursuit::SensingParams& p, const render::VisionConfig& cfg,
                      std::shared_ptr<render::Renderer> renderer);
  ~VisionBearingSensor() override;  // adds its stats to GlobalVisionStats()
  pursuit::Bearing Measure(const pursuit::SensorContext& ctx, std::mt19937_64& rng) override;

  /// The last image's measurement (before latency), frame and neighbour positions used.
  const render::VisionMeasurement& last() const { return last_; }
  const render::Frame& last_frame() const { return frame_; }
  const std::vector<Eigen::Vector3d>& last_neighbours() const { return neighbours_; }
  const VisionLoopStats& stats() const { return stats_; }
  const render::Intrinsics& intrinsics() const { return pipeline_.intrinsics(); }

 private:
  struct Broadcast {
    double t = 0;
    std::vector<Eigen::Vector3d> p_W;  // every pursuer's true position at t
  };
  void KnownNeighbours(const pursuit::SensorContext& ctx, std::mt19937_64& rng);

  pursuit::SensingParams p_;
  std::shared_ptr<render::Renderer> renderer_;
  render::VisionPipeline pipeline_;
  render::Frame frame_;
  render::SceneSnapshot scene_;
  render::VisionMeasurement last_;
  std::vector<Eigen::Vector3d> neighbours_;
  std::deque<Broadcast> broadcasts_;   // positions in flight (comms)
  std::deque<pursuit::Bearing> delay_;  // bearings in flight (latency)
  VisionLoopStats stats_;
};

/// Registers the factory of `sensing.model: vision` (idempotent).
void RegisterVisionSensor();

}  // namespace netcatch::vision_bridge
