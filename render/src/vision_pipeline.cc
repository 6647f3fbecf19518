// The vision sensor of one pursuer (vision_pipeline.h).
#include "netcatch/render/vision_pipeline.h"

namespace netcatch::render {

VisionPipeline::VisionPipeline(const VisionConfig& cfg, std::shared_ptr<Renderer> renderer)
    : cfg_(cfg), K_(cfg.camera.Resolve()), renderer_(std::move(renderer)), detector_(cfg.detector), tracker_(cfg.detector) {}

VisionMeasurement VisionPipeline::Measure(const SceneSnapshot& scene, const CameraPose& cam,
                                          const std::vector<Eigen::Vector3d>& neighbours_W, std::mt19937_64& rng,
                                          Frame* frame) {
  Frame& f = frame ? *frame : scratch_;
  f.truth = renderer_->RenderInto(scene, K_, cam, f.image);
  return Process(f.image, cam, neighbours_W, rng);
}

VisionMeasurement VisionPipeline::Process(const Image& image, const CameraPose& cam,
                                          const std::vector<Eigen::Vector3d>& neighbours_W, std::mt19937_64& rng) {
  VisionMeasurement m;
  m.p_WCam = cam.p_WCam;
  m.local = tracker_.local();
  m.roi = tracker_.NextRoi(image.width, image.height);
  m.candidates = detector_.Detect(AsMat(image), m.roi);
  const std::vector<Detection> kept = EliminateNeighbours(m.candidates, K_, cam, neighbours_W, cfg_.neighbours, &m.eliminated);
  const auto chosen = tracker_.Update(kept);
  if (!chosen) return m;
  m.valid = true;
  m.detection = *chosen;
  std::normal_distribution<double> noise(0.0, 1.0);
  const double s = cfg_.bearing.pixel_noise_px;
  const double nx = s > 0 ? s * noise(rng) : 0.0, ny = s > 0 ? s * noise(rng) : 0.0;
  m.g_W = PixelBearing(K_, cam, {chosen->box.cx() + nx, chosen->box.cy() + ny});  // DESIGN.md corrected eq.
  return m;
}

}  // namespace netcatch::render
