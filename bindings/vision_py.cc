// netcatch vision from Python (render/): render a gimbal camera view to a numpy image with its
// ground-truth boxes, and run the classical detector on a numpy image.
//
//   netcatch.Renderer(config=None, overrides=None, **kw)   one GL context (OSMesa or EGL) + meshes
//   Renderer.render(target_position, ..., camera_position, camera_rotation | look_at) -> (img, truth)
//   netcatch.render_view(...)                              the same with a renderer cached per config
//   netcatch.detect(image, config=None, roi=None, ...)      -> list of boxes
//   netcatch.vision_defaults() / vision_describe()          the vision config schema
// The config is data/scenarios/vision_default.yaml's schema (render/vision_scenes.h); only the
// camera, render and detector sections matter here. Rendering and detection run with the GIL
// released; a Renderer serialises its own calls (one GL context is not thread-safe).
#include <map>
#include <memory>
#include <mutex>
#include <optional>

#include <Eigen/LU>
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "netcatch/render/detector.h"
#include "netcatch/render/vision_scenes.h"
#include "py_config.h"

namespace netcatch::py_bindings {
namespace {

using namespace netcatch::render;

VisionRunConfig ResolveVision(const py::object& config, const py::object& overrides, const py::dict& kwargs) {
  YAML::Node root = LoadConfigRoot(config, "scenarios/vision_default.yaml");
  ApplyPythonOverrides(root, overrides, kwargs);
  return ReadConfig<VisionRunConfig>(root);
}

py::dict BoxDict(const PixelBox& b) {
  py::dict d;
  d["x0"] = b.x0;
  d["y0"] = b.y0;
  d["x1"] = b.x1;
  d["y1"] = b.y1;
  return d;
}

Eigen::Matrix3d RotationOr(const std::optional<Eigen::Matrix3d>& R) { return R ? *R : Eigen::Matrix3d::Identity(); }

class PyRenderer {
 public:
  explicit PyRenderer(const VisionRunConfig& cfg) : cfg_(cfg), K_(cfg.vision.camera.Resolve()) {
    renderer_ = MakeRenderer(cfg.vision.render);
    CheckImageSize(*renderer_, cfg.vision.camera, "camera");
  }

  py::tuple Render(const Eigen::Vector3d& target_position, const std::optional<Eigen::Matrix3d>& target_rotation,
                   const py::object& pursuers, const Eigen::Vector3d& camera_position,
                   const std::optional<Eigen::Matrix3d>& camera_rotation, const std::optional<Eigen::Vector3d>& look_at,
                   int observer) {
    SceneSnapshot scene;
    scene.target.p_W = target_position;
    scene.target.R_WB = RotationOr(target_rotation);
    scene.observer = observer;
    if (!pursuers.is_none())
      for (const py::handle& p : pursuers) {
        BodyPose b;
        if (py::isinstance<py::tuple>(p) && py::len(p) == 2) {
          b.p_W = p.cast<py::tuple>()[0].cast<Eigen::Vector3d>();
          b.R_WB = p.cast<py::tuple>()[1].cast<Eigen::Matrix3d>();
        } else {
          b.p_W = p.cast<Eigen::Vector3d>();
        }
        scene.pursuers.push_back(b);
      }
    CameraPose cam;
    cam.p_WCam = camera_position;
    if (camera_rotation && look_at) throw ConfigError("camera_rotation", "given with look_at", "one of the two");
    if (camera_rotation) {
      cam.R_WC = *camera_rotation;
      if ((cam.R_WC.transpose() * cam.R_WC - Eigen::Matrix3d::Identity()).norm() > 1e-6 || cam.R_WC.determinant() < 0)
        throw ConfigError("camera_rotation", "not a rotation", "an orthonormal 3x3 matrix with determinant +1 (R_WC)");
    } else {
      const Eigen::Vector3d aim = look_at ? *look_at : target_position;
      if ((aim - camera_position).norm() < 1e-9) throw ConfigError("look_at", "the camera position", "a distinct point");
      cam.R_WC = LookRotation(aim - camera_position);
    }
    Frame f;
    {
      py::gil_scoped_release nogil;
      std::lock_guard<std::mutex> lock(mutex_);
      f = renderer_->Render(scene, K_, cam);
    }
    auto* owned = new std::vector<unsigned char>(std::move(f.image.rgb));
    py::capsule free_when_done(owned, [](void* p) noexcept { delete static_cast<std::vector<unsigned char>*>(p); });
    py::array_t<unsigned char> img({static_cast<py::ssize_t>(K_.height), static_cast<py::ssize_t>(K_.width), py::ssize_t{3}},
                                   owned->data(), free_when_done);
    py::list truth;
    for (const ObjectTruth& t : f.truth) {
      py::dict d;
      d["object"] = t.object == 0 ? std::string("target") : "pursuer " + std::to_string(t.object - 1);
      d["visible"] = t.visible;
      d["in_front"] = t.in_front;
      d["box"] = BoxDict(t.box);
      d["box_unclipped"] = BoxDict(t.box_unclipped);
      d["range"] = t.range;
      truth.append(d);
    }
    py::dict cam_out;
    cam_out["R_WC"] = cam.R_WC;
    cam_out["p_WCam"] = cam.p_WCam;
    cam_out["K"] = K_.K();
    return py::make_tuple(img, truth, cam_out);
  }
  std::string Description() const { return renderer_->Description(); }

 private:
  VisionRunConfig cfg_;
  Intrinsics K_;
  std::unique_ptr<Renderer> renderer_;
  std::mutex mutex_;
};

// render_view's renderers, one per resolved config text (creating a GL context costs ~0.1 s).
std::map<std::string, std::shared_ptr<PyRenderer>>& Cache() {
  static auto* cache = new std::map<std::string, std::shared_ptr<PyRenderer>>();  // never destroyed:
  return *cache;  // GL teardown at interpreter exit is not worth the risk
}

py::list Detect(const py::array& image, const py::object& config, const py::object& overrides,
                const std::optional<std::array<int, 4>>& roi, const py::kwargs& kwargs) {
  const VisionRunConfig cfg = ResolveVision(config, overrides, kwargs);
  if (image.ndim() != 3 || image.shape(2) != 3 || image.dtype().kind() != 'u' || image.itemsize() != 1)
    throw ConfigError("image", "shape/dtype", "an (H, W, 3) uint8 RGB array");
  const auto arr = py::array_t<unsigned char, py::array::c_style | py::array::forcecast>::ensure(image);
  const int h = static_cast<int>(arr.shape(0)), w = static_cast<int>(arr.shape(1));
  const cv::Mat m(h, w, CV_8UC3, const_cast<unsigned char*>(arr.data()));
  cv::Rect r;
  if (roi) r = cv::Rect((*roi)[0], (*roi)[1], (*roi)[2], (*roi)[3]);
  std::vector<Detection> found;
  {
    py::gil_scoped_release nogil;
    ClassicalDetector det(cfg.vision.detector);
    found = det.Detect(m, r);
  }
  py::list out;
  for (const Detection& d : found) {
    py::dict b = BoxDict(d.box);
    b["score"] = d.score;
    b["level"] = d.level;
    out.append(b);
  }
  return out;
}

}  // namespace

void BindVision(py::module_& m) {
  py::class_<PyRenderer, std::shared_ptr<PyRenderer>>(m, "Renderer",
      R"doc(An offscreen renderer of the gimbal camera (render/renderer.h): OSMesa or EGL (render.backend),
the target and pursuer meshes, sky with sun and clouds, textured ground. config/overrides/kwargs as
for netcatch.net_shot, on the vision schema (data/scenarios/vision_default.yaml; vision_defaults()).)doc")
      .def(py::init([](const py::object& config, const py::object& overrides, const py::kwargs& kw) {
             return std::make_shared<PyRenderer>(ResolveVision(config, overrides, kw));
           }),
           py::arg("config") = py::none(), py::arg("overrides") = py::none())
      .def("render", &PyRenderer::Render, py::arg("target_position"), py::arg("target_rotation") = py::none(),
           py::arg("pursuers") = py::none(), py::arg("camera_position"), py::arg("camera_rotation") = py::none(),
           py::arg("look_at") = py::none(), py::arg("observer") = -1,
           R"doc(Render one frame.

target_position  (3,) m, world ENU; target_rotation (3, 3) body FLU -> world (default identity)
pursuers         list of (3,) positions or (position, rotation) pairs
camera_position  (3,) m, optical centre; camera_rotation (3, 3) R_WC (optical frame: z forward,
                 x right, y down -> world), or look_at (3,) a point to aim at with zero roll
                 (default: the target)
observer         index of a pursuer not drawn (the one carrying the camera), -1: none
Returns (image, truth, camera): image (H, W, 3) uint8 RGB, rows top-down; truth a list of dicts
{object, visible, in_front, box {x0, y0, x1, y1} (px, clipped; OpenCV pixel centres), box_unclipped,
range (m)}, target first; camera {R_WC, p_WCam, K}.)doc")
      .def_property_readonly("description", &PyRenderer::Description);

  m.def("render_view",
        [](const Eigen::Vector3d& target_position, const std::optional<Eigen::Matrix3d>& target_rotation,
           const py::object& pursuers, const Eigen::Vector3d& camera_position,
           const std::optional<Eigen::Matrix3d>& camera_rotation, const std::optional<Eigen::Vector3d>& look_at,
           int observer, const py::object& config, const py::object& overrides, const py::kwargs& kw) {
          const VisionRunConfig cfg = ResolveVision(config, overrides, kw);
          const std::string key = ToYaml(cfg);
          auto& cache = Cache();
          auto it = cache.find(key);
          if (it == cache.end()) it = cache.emplace(key, std::make_shared<PyRenderer>(cfg)).first;
          return it->second->Render(target_position, target_rotation, pursuers, camera_position, camera_rotation,
                                    look_at, observer);
        },
        py::arg("target_position"), py::arg("target_rotation") = py::none(), py::arg("pursuers") = py::none(),
        py::arg("camera_position"), py::arg("camera_rotation") = py::none(), py::arg("look_at") = py::none(),
        py::arg("observer") = -1, py::arg("config") = py::none(), py::arg("overrides") = py::none(),
        "Renderer(config, overrides, **kwargs).render(...), with the renderer kept for later calls with\n"
        "the same config. Returns (image (H, W, 3) uint8, truth boxes, camera).");

  m.def("detect", &Detect, py::arg("image"), py::arg("config") = py::none(), py::arg("overrides") = py::none(),
        py::arg("roi") = py::none(),
        R"doc(Run the classical detector (render/detector.h) on an (H, W, 3) uint8 RGB image.

roi      None (the whole image) or (x, y, width, height) px: search only there (the local window)
config / overrides / kwargs: the vision schema; the detector.* keys apply.
Returns a list of dicts {x0, y0, x1, y1 (px, OpenCV pixel centres), score (0-1], level (pyramid)},
best score first. Class-agnostic: the target and pursuers alike.)doc");

  m.def("vision_defaults", [] {
    VisionRunConfig c;
    py::dict d;
    PyDictWriter w(d);
    c.Visit(w);
    return d;
  }, "Nested dict of every vision config key (data/scenarios/vision_default.yaml schema) with its default.");
  m.def("vision_describe", [] {
    VisionRunConfig c;
    py::list rows;
    PyRowWriter w(rows);
    c.Visit(w);
    return rows;
  }, "The vision config schema as (dotted key, default, unit, description) rows.");
}

}  // namespace netcatch::py_bindings
