// netcatch/render/neighbours.h — neighbour elimination (paper section IV-B, corrected in DESIGN.md).
//
// Each pursuer receives its neighbours' positions p_Wj over the comms network, projects them into
// its own image,
//     p_j^C = R_WC^T (p_Wj - p_WCam),   g = p_j^C / |p_j^C|,   [x, y, 1]^T = K g / (e3^T g),
// and draws around each a square of half-side r_px = margin * fx * radius / p_j^C.z (the pursuer's
// bounding-sphere radius at its depth). A detection whose area lies inside such a square by more than
// overlap_threshold is a neighbour, not the target, and is dropped.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "netcatch/core/config.h"
#include "netcatch/render/camera.h"
#include "netcatch/render/detector.h"

namespace netcatch::render {

struct NeighbourConfig {
  double radius = 0.74;            // m, bounding-sphere radius of a pursuer (M300 mesh: 0.74 m)
  double margin = 1.5;             // scale of the projected radius (covers comms position error)
  double overlap_threshold = 0.3;  // fraction of a detection's area inside a neighbour's square

  template <class V>
  void Visit(V& v) {
    v("radius", radius, Field{"m", "bounding-sphere radius of a neighbour pursuer"}.Positive());
    v("margin", margin, Field{"-", "scale of the projected neighbour radius"}.Positive());
    v("overlap_threshold", overlap_threshold,
      Field{"-", "fraction of a detection inside a neighbour's square that removes it"}.Range(0, 1));
  }
};

/// A neighbour's projection: pixel centre and square half-side.
struct NeighbourProjection {
  bool in_front = false;
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();  // px
  double radius_px = 0;                             // px, half-side of its square
  PixelBox box() const { return {pixel.x() - radius_px, pixel.y() - radius_px, pixel.x() + radius_px, pixel.y() + radius_px}; }
};

/// Projects one neighbour (DESIGN.md corrected equation).
NeighbourProjection ProjectNeighbour(const Intrinsics& K, const CameraPose& cam, const Eigen::Vector3d& p_Wj,
                                     const NeighbourConfig& cfg);

/// Keeps the detections that are not neighbours; `removed` (optional) receives the others.
std::vector<Detection> EliminateNeighbours(const std::vector<Detection>& detections, const Intrinsics& K,
                                           const CameraPose& cam, const std::vector<Eigen::Vector3d>& neighbours_W,
                                           const NeighbourConfig& cfg, std::vector<Detection>* removed = nullptr);

}  // namespace netcatch::render
