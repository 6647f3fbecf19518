// netcatch/render/vision_pipeline.h — one pursuer's vision sensor: render its gimbal camera, detect
// (global-local), eliminate neighbours, and turn the chosen box into a world bearing (paper
// section IV-C, corrected): g_W = normalise(R_WC K^-1 [cx + n_x, cy + n_y, 1]^T), n ~ N(0, sigma_px^2).
//
// It maps 1:1 onto pursuit's Bearing {valid, t_measured, g_W, p_W}: valid, g_W, and p_W = p_WCam;
// latency (t_measured) is the wrapper's business. The renderer may be shared by several pipelines
// (one GL context for all cameras); each pipeline keeps its own global-local search state.
#pragma once

#include <memory>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "netcatch/core/config.h"
#include "netcatch/render/detector.h"
#include "netcatch/render/neighbours.h"
#include "netcatch/render/renderer.h"

namespace netcatch::render {

struct BearingConfig {
  double pixel_noise_px = 0.5;  // px, standard deviation of the box centre noise, per axis
  template <class V>
  void Visit(V& v) {
    v("pixel_noise_px", pixel_noise_px, Field{"px", "box-centre noise (std dev per axis)"}.NonNegative());
  }
};

/// The vision sensor's parameters (the `vision:` block of a scenario).
struct VisionConfig {
  CameraConfig camera;
  RenderConfig render;
  DetectorConfig detector;
  NeighbourConfig neighbours;
  BearingConfig bearing;

  template <class V>
  void Visit(V& v) {
    v.Section("camera", camera);
    v.Section("render", render);
    v.Section("detector", detector);
    v.Section("neighbours", neighbours);
    v.Section("bearing", bearing);
  }
  void Validate(const std::string& prefix = "") const {
    render.Validate(JoinKey(prefix, "render"));
    detector.Validate(JoinKey(prefix, "detector"));
  }
};

/// One vision measurement.
struct VisionMeasurement {
  bool valid = false;                                 // a target detection survived elimination
  Eigen::Vector3d g_W = Eigen::Vector3d::UnitX();     // unit bearing, world
  Eigen::Vector3d p_WCam = Eigen::Vector3d::Zero();   // m, camera centre when the image was taken
  Detection detection;                                // the chosen box (when valid)
  std::vector<Detection> candidates;                  // all detections in the searched region
  std::vector<Detection> eliminated;                  // those removed as neighbours
  bool local = false;                                 // searched the local window (else the whole frame)
  cv::Rect roi;                                       // px, the searched region
};

class VisionPipeline {
 public:
  VisionPipeline(const VisionConfig& cfg, std::shared_ptr<Renderer> renderer);

  /// Renders `scene` from `cam`, detects, eliminates the neighbours at `neighbours_W` (positions
  /// received over comms) and returns the bearing. `frame` (optional) receives the image and truth.
  VisionMeasurement Measure(const SceneSnapshot& scene, const CameraPose& cam,
                            const std::vector<Eigen::Vector3d>& neighbours_W, std::mt19937_64& rng,
                            Frame* frame = nullptr);
  /// The same from an image already rendered (or a real one) with this pipeline's intrinsics.
  VisionMeasurement Process(const Image& image, const CameraPose& cam, const std::vector<Eigen::Vector3d>& neighbours_W,
                            std::mt19937_64& rng);
  const Intrinsics& intrinsics() const { return K_; }
  void Reset() { tracker_.Reset(); }

 private:
  VisionConfig cfg_;
  Intrinsics K_;
  std::shared_ptr<Renderer> renderer_;
  ClassicalDetector detector_;
  GlobalLocalTracker tracker_;
  Frame scratch_;
};

}  // namespace netcatch::render
