// Box arithmetic, camera config resolution, render config checks and the ground-truth boxes.
#include <algorithm>
#include <cmath>
#include <filesystem>

#include "netcatch/render/renderer.h"
#include "netcatch/render/scene.h"

namespace netcatch::render {

double IntersectionArea(const PixelBox& a, const PixelBox& b) {
  const double w = std::min(a.x1, b.x1) - std::max(a.x0, b.x0);
  const double h = std::min(a.y1, b.y1) - std::max(a.y0, b.y0);
  return (w > 0 && h > 0) ? w * h : 0.0;
}

double IoU(const PixelBox& a, const PixelBox& b) {
  const double i = IntersectionArea(a, b);
  const double u = a.area() + b.area() - i;
  return u > 0 ? i / u : 0.0;
}

Intrinsics CameraConfig::Resolve() const {
  Intrinsics k = Intrinsics::FromHorizontalFov(width, height, hfov_deg * M_PI / 180.0);
  if (!fx.is_auto) k.fx = fx.value;
  k.fy = fy.is_auto ? k.fx : fy.value;
  if (!cx.is_auto) k.cx = cx.value;
  if (!cy.is_auto) k.cy = cy.value;
  return k;
}

void RenderConfig::Validate(const std::string& prefix) const {
  for (const auto& [key, c] : {std::pair{"target_color", target_color}, std::pair{"pursuer_color", pursuer_color}})
    for (double x : c)
      if (!(x >= 0 && x <= 1)) throw ConfigError(JoinKey(prefix, key), FormatValue(c), "each component in [0, 1]");
  if (!(far > near)) throw ConfigError(JoinKey(prefix, "far"), FormatValue(far), "must be > " + JoinKey(prefix, "near") + " (" + FormatValue(near) + " m)");
}

std::string ResolveDataPath(const std::string& path) {
  namespace fs = std::filesystem;
  if (fs::path(path).is_absolute()) return path;
  return (fs::path(DataDir()) / path).string();
}

namespace {
ObjectTruth BoxOf(int object, const Intrinsics& K, const CameraPose& cam, const BodyPose& b,
                  const std::vector<Eigen::Vector3d>& vertices_B, double near) {
  ObjectTruth t;
  t.object = object;
  t.range = (b.p_W - cam.p_WCam).norm();
  const Eigen::Matrix3d R_CB = cam.R_WC.transpose() * b.R_WB;
  const Eigen::Vector3d t_C = cam.R_WC.transpose() * (b.p_W - cam.p_WCam);
  double x0 = INFINITY, y0 = INFINITY, x1 = -INFINITY, y1 = -INFINITY;
  bool all_front = true;
  for (const Eigen::Vector3d& v : vertices_B) {
    const Eigen::Vector3d p = R_CB * v + t_C;
    if (!(p.z() > near)) { all_front = false; continue; }
    const double x = K.fx * p.x() / p.z() + K.cx, y = K.fy * p.y() / p.z() + K.cy;
    x0 = std::min(x0, x); x1 = std::max(x1, x);
    y0 = std::min(y0, y); y1 = std::max(y1, y);
  }
  t.in_front = all_front && !vertices_B.empty();
  if (!t.in_front) return t;
  t.box_unclipped = {x0, y0, x1, y1};
  const double lo = -0.5;
  t.box = {std::clamp(x0, lo, K.width - 0.5), std::clamp(y0, lo, K.height - 0.5), std::clamp(x1, lo, K.width - 0.5),
           std::clamp(y1, lo, K.height - 0.5)};
  t.visible = t.box.x1 > t.box.x0 && t.box.y1 > t.box.y0;
  return t;
}
}  // namespace

std::vector<ObjectTruth> GroundTruthBoxes(const Intrinsics& K, const CameraPose& cam, const SceneSnapshot& scene,
                                          const std::vector<Eigen::Vector3d>& target_vertices_B,
                                          const std::vector<Eigen::Vector3d>& pursuer_vertices_B, double near) {
  std::vector<ObjectTruth> out;
  out.push_back(BoxOf(0, K, cam, scene.target, target_vertices_B, near));
  for (std::size_t j = 0; j < scene.pursuers.size(); ++j)
    if (static_cast<int>(j) != scene.observer)
      out.push_back(BoxOf(1 + static_cast<int>(j), K, cam, scene.pursuers[j], pursuer_vertices_B, near));
  return out;
}

}  // namespace netcatch::render
