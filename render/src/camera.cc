// Pinhole camera geometry (see camera.h for the equations and conventions).
#include "netcatch/render/camera.h"

#include <cmath>

#include <Eigen/Geometry>

namespace netcatch::render {

Eigen::Matrix3d Intrinsics::K() const {
  Eigen::Matrix3d k;
  k << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  return k;
}

Eigen::Matrix3d Intrinsics::KInverse() const {
  Eigen::Matrix3d k;
  k << 1 / fx, 0, -cx / fx, 0, 1 / fy, -cy / fy, 0, 0, 1;
  return k;
}

Intrinsics Intrinsics::FromHorizontalFov(int width, int height, double hfov_rad) {
  Intrinsics k;
  k.width = width;
  k.height = height;
  k.fx = k.fy = 0.5 * width / std::tan(0.5 * hfov_rad);
  k.cx = 0.5 * (width - 1);
  k.cy = 0.5 * (height - 1);
  return k;
}

Eigen::Vector3d CameraCentre(const Eigen::Vector3d& p_WB, const Eigen::Matrix3d& R_WB,
                             const Eigen::Vector3d& dp_cam_B) {
  return p_WB + R_WB * dp_cam_B;
}

Eigen::Matrix3d LookRotation(const Eigen::Vector3d& forward_W) {
  const Eigen::Vector3d z = forward_W.normalized();
  // Image x (right) is horizontal: z x up points right of the optical axis.
  Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ());
  if (x.norm() < 1e-9) x = Eigen::Vector3d::UnitX();
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);  // completes the right-handed frame; points down
  Eigen::Matrix3d R;
  R.col(0) = x;
  R.col(1) = y;
  R.col(2) = z;
  return R;
}

Eigen::Matrix3d GimbalRotation(double yaw, double pitch) {
  return LookRotation({std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw), std::sin(pitch)});
}

Eigen::Vector3d ToCamera(const CameraPose& cam, const Eigen::Vector3d& p_W) {
  return cam.R_WC.transpose() * (p_W - cam.p_WCam);
}

std::optional<Eigen::Vector2d> Project(const Intrinsics& K, const CameraPose& cam, const Eigen::Vector3d& p_W,
                                       double min_depth) {
  const Eigen::Vector3d p_C = ToCamera(cam, p_W);
  if (!(p_C.z() > min_depth)) return std::nullopt;
  const Eigen::Vector3d g = p_C.normalized();
  const Eigen::Vector3d pic = K.K() * g / g.z();  // DESIGN.md: K g / (e3^T g)
  return Eigen::Vector2d(pic.x(), pic.y());
}

Eigen::Vector3d PixelBearing(const Intrinsics& K, const CameraPose& cam, const Eigen::Vector2d& xy) {
  return (cam.R_WC * (K.KInverse() * Eigen::Vector3d(xy.x(), xy.y(), 1.0))).normalized();  // DESIGN.md
}

}  // namespace netcatch::render
