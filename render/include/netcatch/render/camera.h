// netcatch/render/camera.h — the pinhole gimbal camera: intrinsics K, pose (R_WC, p_WCam), projection
// of world points to pixels and back-projection of pixels to world bearings (paper section IV-B/C,
// with the corrections of DESIGN.md).
//
// Frames: world ENU (W), body FLU (B), camera optical (C: z forward, x right, y down, as OpenCV).
// Pixel coordinates follow OpenCV: x to the right, y down, the centre of pixel (i, j) (column i,
// row j of the top-down image) is at (x, y) = (i, j); the image spans [-0.5, W - 0.5] x [-0.5, H - 0.5].
//
//   bearing of pixel (x, y):   g_W = normalise(R_WC K^-1 [x, y, 1]^T)    (the paper prints K)
//   pixel of a point p_W:      p_C = R_WC^T (p_W - p_WCam),  g = p_C / |p_C|,
//                              [x, y, 1]^T = K g / (e3^T g)              (the paper prints K^-1)
//   camera centre:             p_WCam = p_WB + R_WB dp_cam^B
#pragma once

#include <optional>

#include <Eigen/Core>

namespace netcatch::render {

/// Pinhole intrinsics (pixels) and the image size.
struct Intrinsics {
  int width = 1280;   // px
  int height = 720;   // px
  double fx = 2389.0; // px, focal length along x
  double fy = 2389.0; // px, focal length along y
  double cx = 639.5;  // px, principal point x (image centre for a symmetric lens)
  double cy = 359.5;  // px, principal point y

  /// K as a 3x3 matrix.
  Eigen::Matrix3d K() const;
  /// K^-1 (closed form).
  Eigen::Matrix3d KInverse() const;
  /// Intrinsics of a centred lens with horizontal field of view hfov (rad), square pixels.
  static Intrinsics FromHorizontalFov(int width, int height, double hfov_rad);
};

/// Camera pose: optical frame -> world rotation and the optical centre in world.
struct CameraPose {
  Eigen::Matrix3d R_WC = Eigen::Matrix3d::Identity();  // camera optical frame -> world
  Eigen::Vector3d p_WCam = Eigen::Vector3d::Zero();    // m, optical centre, world
};

/// p_WCam = p_WB + R_WB dp_cam^B (DESIGN.md correction of the paper's neighbour equation).
Eigen::Vector3d CameraCentre(const Eigen::Vector3d& p_WB, const Eigen::Matrix3d& R_WB,
                             const Eigen::Vector3d& dp_cam_B);

/// R_WC of a camera whose optical axis points along `forward_W` with zero roll (image x axis
/// horizontal, image y pointing as far down as it can). forward_W need not be unit; it must not be
/// vertical (then the image x axis is taken as world east).
Eigen::Matrix3d LookRotation(const Eigen::Vector3d& forward_W);

/// R_WC of a gimbal at world yaw (rad, about z from east, counter-clockwise) and pitch (rad, up
/// positive), roll zero: the optical axis is [cos p cos y, cos p sin y, sin p].
Eigen::Matrix3d GimbalRotation(double yaw, double pitch);

/// A point in camera coordinates: p_C = R_WC^T (p_W - p_WCam).
Eigen::Vector3d ToCamera(const CameraPose& cam, const Eigen::Vector3d& p_W);

/// The pixel where a world point projects, [x, y] = (K g / (e3^T g))_{0,1} with g = p_C / |p_C|;
/// nullopt when the point is not in front of the camera (p_C.z <= min_depth).
std::optional<Eigen::Vector2d> Project(const Intrinsics& K, const CameraPose& cam, const Eigen::Vector3d& p_W,
                                       double min_depth = 1e-6);

/// The unit world bearing of pixel (x, y): g_W = normalise(R_WC K^-1 [x, y, 1]^T).
Eigen::Vector3d PixelBearing(const Intrinsics& K, const CameraPose& cam, const Eigen::Vector2d& xy);

}  // namespace netcatch::render
