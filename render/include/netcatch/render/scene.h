// netcatch/render/scene.h — what the renderer and the vision pipeline may see of the world: a
// read-only snapshot of the vehicles' poses (MuJoCo's scene/renderer split). The pursuit loop
// fills it from its own state; render/ never includes pursuit headers.
#pragma once

#include <vector>

#include <Eigen/Core>

namespace netcatch::render {

/// Pose of one rigid vehicle: its body frame (FLU, mesh frame) in world.
struct BodyPose {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();       // m, body origin (centre of mass), world
  Eigen::Matrix3d R_WB = Eigen::Matrix3d::Identity();  // body FLU -> world
};

/// The vehicles at one instant. Object index 0 is the target, 1 + j is pursuer j.
struct SceneSnapshot {
  BodyPose target;
  std::vector<BodyPose> pursuers;
  int observer = -1;  // pursuer carrying the camera: not drawn (-1: draw every pursuer)
};

/// An RGB8 image, rows top-down (row 0 is the top of the picture), tightly packed.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<unsigned char> rgb;  // height * width * 3 bytes, R G B
  const unsigned char* Pixel(int x, int y) const { return rgb.data() + 3 * (static_cast<std::size_t>(y) * width + x); }
};

/// An axis-aligned pixel box in OpenCV pixel coordinates (pixel centres at integers).
struct PixelBox {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // px, left, top, right, bottom (x0 <= x1, y0 <= y1)
  double width() const { return x1 - x0; }
  double height() const { return y1 - y0; }
  double area() const { return width() * height(); }
  double cx() const { return 0.5 * (x0 + x1); }
  double cy() const { return 0.5 * (y0 + y1); }
};

/// Area of the intersection of two boxes (0 when disjoint).
double IntersectionArea(const PixelBox& a, const PixelBox& b);
/// Intersection over union (0 when both are empty).
double IoU(const PixelBox& a, const PixelBox& b);

}  // namespace netcatch::render
