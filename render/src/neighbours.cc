// Neighbour elimination (neighbours.h).
#include "netcatch/render/neighbours.h"

#include <algorithm>

namespace netcatch::render {

NeighbourProjection ProjectNeighbour(const Intrinsics& K, const CameraPose& cam, const Eigen::Vector3d& p_Wj,
                                     const NeighbourConfig& cfg) {
  NeighbourProjection p;
  const Eigen::Vector3d p_C = ToCamera(cam, p_Wj);
  // A neighbour whose sphere reaches behind the camera still covers the image: use the sphere's
  // nearest depth in front (at least a centimetre) for the radius.
  if (p_C.z() <= 1e-3) return p;
  const auto px = Project(K, cam, p_Wj);
  if (!px) return p;
  p.in_front = true;
  p.pixel = *px;
  p.radius_px = cfg.margin * K.fx * cfg.radius / std::max(p_C.z() - cfg.radius, 0.01);
  return p;
}

std::vector<Detection> EliminateNeighbours(const std::vector<Detection>& detections, const Intrinsics& K,
                                           const CameraPose& cam, const std::vector<Eigen::Vector3d>& neighbours_W,
                                           const NeighbourConfig& cfg, std::vector<Detection>* removed) {
  std::vector<NeighbourProjection> proj;
  for (const Eigen::Vector3d& p : neighbours_W) {
    NeighbourProjection n = ProjectNeighbour(K, cam, p, cfg);
    if (n.in_front) proj.push_back(n);
  }
  std::vector<Detection> kept;
  for (const Detection& d : detections) {
    bool neighbour = false;
    const double area = std::max(d.box.area(), 1e-9);
    for (const NeighbourProjection& n : proj)
      if (IntersectionArea(d.box, n.box()) > cfg.overlap_threshold * area) { neighbour = true; break; }
    if (neighbour) {
      if (removed) removed->push_back(d);
    } else {
      kept.push_back(d);
    }
  }
  return kept;
}

}  // namespace netcatch::render
