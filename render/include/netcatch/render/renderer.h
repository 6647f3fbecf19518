// netcatch/render/renderer.h — the offscreen renderer of a gimbal camera (paper section IV-A: the
// images the detector sees) and the ground truth that comes with each frame.
//
// A Renderer draws a SceneSnapshot from a camera (intrinsics K, pose R_WC / p_WCam): a sky gradient
// with a sun and a procedural cloud layer, a procedurally textured ground plane z = 0, and the
// target and pursuer meshes (data/meshes, loaded with core's LoadMesh), flat-shaded with a sun
// (Lambert) plus sky ambient light. It returns the RGB image (top-down rows) and, for each vehicle,
// the ground-truth box of its projected mesh vertices. Renders are deterministic: the procedural
// textures come from fixed seeds, no time or randomness enters a frame.
//
// Backends (the GL context lives behind this interface, since Mesa removed OSMesa in 25.1):
//   "osmesa"  Mesa's off-screen library (llvmpipe), the default;
//   "egl"     EGL surfaceless platform (EGL_MESA_platform_surfaceless), same llvmpipe here.
// GL entry points are loaded through the backend's GetProcAddress, so neither backend links libGL
// (STACK.md: -lGL next to OSMesa gives black frames). llvmpipe's thread count is LP_NUM_THREADS,
// read when the first context is made.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "netcatch/core/config.h"
#include "netcatch/render/camera.h"
#include "netcatch/render/scene.h"

namespace netcatch::render {

/// Camera intrinsics as configured (a zoom camera by default: 1280x720, 30 deg horizontal FOV).
struct CameraConfig {
  int width = 1280;                    // px
  int height = 720;                    // px
  double hfov_deg = 30.0;              // deg, horizontal field of view (used for fx/fy = auto)
  AutoDouble fx = AutoDouble::Auto();  // px, auto: 0.5 width / tan(hfov/2)
  AutoDouble fy = AutoDouble::Auto();  // px, auto: = fx
  AutoDouble cx = AutoDouble::Auto();  // px, auto: (width - 1) / 2
  AutoDouble cy = AutoDouble::Auto();  // px, auto: (height - 1) / 2

  template <class V>
  void Visit(V& v) {
    v("width", width, Field{"px", "image width"}.AtLeast(16));
    v("height", height, Field{"px", "image height"}.AtLeast(16));
    v("hfov_deg", hfov_deg, Field{"deg", "horizontal field of view (sets fx, fy when auto)"}.Range(0.5, 170));
    v("fx", fx, Field{"px", "focal length x, or auto"}.Positive());
    v("fy", fy, Field{"px", "focal length y, or auto (= fx)"}.Positive());
    v("cx", cx, Field{"px", "principal point x, or auto (centre)"});
    v("cy", cy, Field{"px", "principal point y, or auto (centre)"});
  }
  /// The intrinsics with the auto values resolved.
  Intrinsics Resolve() const;
};

/// What the renderer draws and how.
struct RenderConfig {
  std::string backend = "osmesa";                         // osmesa | egl
  std::string target_mesh = "meshes/target_mavic.obj";    // relative to the data folder, or absolute
  std::string pursuer_mesh = "meshes/pursuer_m300.obj";
  Vec3d target_color{0.42, 0.43, 0.45};                   // linear RGB albedo in [0, 1]
  Vec3d pursuer_color{0.16, 0.16, 0.17};
  double sun_azimuth_deg = 135.0;    // deg, from east, counter-clockwise
  double sun_elevation_deg = 50.0;   // deg above the horizon
  double cloud_cover = 0.45;         // fraction of the sky covered by clouds, [0, 1]
  double cloud_altitude = 1500.0;    // m, height of the cloud layer
  int texture_seed = 7;              // seed of the procedural cloud and ground textures
  int background_downscale = 4;      // the sky/ground is shaded at 1/this resolution, then enlarged
  int background_cell = 16;          // px, the sky/ground is shaded at grid nodes this far apart
  double near = 0.05;                // m, near clip plane
  double far = 5000.0;               // m, far clip plane

  template <class V>
  void Visit(V& v) {
    v("backend", backend, Field{"-", "GL context: osmesa | egl (surfaceless)"}.OneOf({"osmesa", "egl"}));
    v("target_mesh", target_mesh, Field{"-", "target mesh file (relative to the data folder or absolute)"});
    v("pursuer_mesh", pursuer_mesh, Field{"-", "pursuer mesh file"});
    v("target_color", target_color, Field{"-", "target albedo, linear RGB in [0, 1]"});
    v("pursuer_color", pursuer_color, Field{"-", "pursuer albedo, linear RGB in [0, 1]"});
    v("sun_azimuth_deg", sun_azimuth_deg, Field{"deg", "sun azimuth from east, counter-clockwise"});
    v("sun_elevation_deg", sun_elevation_deg, Field{"deg", "sun elevation"}.Range(-90, 90));
    v("cloud_cover", cloud_cover, Field{"-", "fraction of the sky under cloud"}.Range(0, 1));
    v("cloud_altitude", cloud_altitude, Field{"m", "cloud layer height"}.Positive());
    v("texture_seed", texture_seed, Field{"-", "seed of the procedural cloud and ground textures"}.AtLeast(0));
    v("background_downscale", background_downscale,
      Field{"-", "sky and ground shaded at 1/this resolution (bilinear enlarge); 1 = full"}.AtLeast(1));
    v("background_cell", background_cell,
      Field{"px", "sky and ground shaded on a grid of this spacing, interpolated between"}.AtLeast(1));
    v("near", near, Field{"m", "near clip plane"}.Positive());
    v("far", far, Field{"m", "far clip plane"}.Positive());
  }
  /// Cross-field checks (colours in [0, 1], near < far); throws ConfigError.
  void Validate(const std::string& prefix) const;
};

/// Ground truth of one vehicle in one frame, from its projected mesh vertices.
struct ObjectTruth {
  int object = 0;          // 0 target, 1 + j pursuer j
  bool in_front = false;   // every mesh vertex is in front of the near plane
  bool visible = false;    // in front and the box overlaps the image
  PixelBox box;            // px, box of the projected vertices, clipped to the image
  PixelBox box_unclipped;  // px, before clipping (meaningful when in_front)
  double range = 0;        // m, camera centre to the body origin
};

/// One rendered frame.
struct Frame {
  Image image;
  std::vector<ObjectTruth> truth;  // target first, then every pursuer drawn
};

/// The ground-truth boxes alone (no GL): what Renderer::Render returns in Frame::truth.
std::vector<ObjectTruth> GroundTruthBoxes(const Intrinsics& K, const CameraPose& cam, const SceneSnapshot& scene,
                                          const std::vector<Eigen::Vector3d>& target_vertices_B,
                                          const std::vector<Eigen::Vector3d>& pursuer_vertices_B, double near);

/// The renderer interface (one GL context per instance; not thread-safe).
class Renderer {
 public:
  virtual ~Renderer() = default;
  /// Draws the scene from `cam` with intrinsics `K` (any size; the frame buffer follows it).
  virtual Frame Render(const SceneSnapshot& scene, const Intrinsics& K, const CameraPose& cam) = 0;
  /// Draws into `out` (reusing its buffer) and returns the truth; no allocation when the size repeats.
  virtual std::vector<ObjectTruth> RenderInto(const SceneSnapshot& scene, const Intrinsics& K,
                                              const CameraPose& cam, Image& out) = 0;
  /// "osmesa" or "egl", and the GL_RENDERER / GL_VERSION strings of the context.
  virtual std::string Description() const = 0;
  /// The largest image side (px) the context can draw: min(GL_MAX_RENDERBUFFER_SIZE, GL_MAX_VIEWPORT_DIMS).
  virtual int MaxImageSide() const = 0;
};

/// Throws ConfigError (key `prefix`.width / .height, e.g. camera.width) when the camera's image is
/// larger than `r` can draw (Renderer::MaxImageSide; llvmpipe: 16384). Before: "GL frame buffer
/// incomplete", an internal error (exit 1), at the first frame (issue 13, fuzz_cli.py).
void CheckImageSize(const Renderer& r, const CameraConfig& camera, const std::string& prefix);

/// Makes a renderer for the configured backend. Throws ConfigError (key render.backend) when the
/// context cannot be created, or (key render.target_mesh / pursuer_mesh) for a bad mesh file.
std::unique_ptr<Renderer> MakeRenderer(const RenderConfig& cfg);

/// Resolves a data-relative path (absolute paths are returned unchanged).
std::string ResolveDataPath(const std::string& path);

}  // namespace netcatch::render
