// `netcatch bench vision`: frames per second of the renderer (640x480 and 1280x720, the project's
// meshes: the target and 3 pursuers in view) and of the detector (the 320x320 local window and the
// whole 1280x720 frame). Figures are printed (and written with --json), never asserted.
// llvmpipe's thread count is LP_NUM_THREADS: set here from --threads before the GL context exists
// (default 1: the goals are for one core) and reported.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>

#include "cli_util.h"
#include "commands.h"
#include "netcatch/core/output.h"
#include "netcatch/render/vision_scenes.h"

namespace netcatch::apps {
using namespace netcatch::render;

int RunBenchVision(const BenchVisionArgs& a) {
  if (!a.json.empty() && !CheckOutFile("bench vision", "--json", a.json)) return 2;
  if (a.threads >= 0) setenv("LP_NUM_THREADS", std::to_string(a.threads).c_str(), 1);
  const char* lp = std::getenv("LP_NUM_THREADS");
  VisionRunConfig cfg;
  cfg.vision.render.backend = a.backend;
  std::unique_ptr<Renderer> renderer;
  try {
    renderer = MakeRenderer(cfg.vision.render);
  } catch (const ConfigError& e) {
    std::cerr << "netcatch bench vision: config error: " << e.what() << "\n";
    return 2;
  }
  const int n_render = a.quick ? 20 : 300, n_global = a.quick ? 10 : 100, n_local = a.quick ? 50 : 1000;
  using Clock = std::chrono::steady_clock;
  auto fps = [](int n, Clock::time_point t0) { return n / std::chrono::duration<double>(Clock::now() - t0).count(); };

  // A fixed scene: the first frame of sequence 0 with 3 pursuers in view (default camera, sky).
  cfg.scenes.pursuers = 4;
  cfg.scenes.pursuers_in_view = 3;
  const Intrinsics K720 = cfg.vision.camera.Resolve();
  const SceneSample s = GenerateSequence(cfg.scenes, K720, 0, cfg.seed).front();
  Intrinsics K480 = Intrinsics::FromHorizontalFov(640, 480, 2 * std::atan(0.5 * K720.width / K720.fx));

  nlohmann::json j;
  j["renderer"] = renderer->Description();
  j["lp_num_threads"] = lp ? nlohmann::json(lp) : nlohmann::json(nullptr);
  std::printf("netcatch bench vision: %s, LP_NUM_THREADS=%s\n", renderer->Description().c_str(), lp ? lp : "unset");
  Image image;
  for (const auto& [name, K, goal] : {std::tuple{"render_640x480_fps", K480, 300.0}, std::tuple{"render_1280x720_fps", K720, 150.0}}) {
    for (int i = 0; i < 5; ++i) renderer->RenderInto(s.scene, K, s.cam, image);
    const auto t0 = Clock::now();
    for (int i = 0; i < n_render; ++i) renderer->RenderInto(s.scene, K, s.cam, image);
    const double f = fps(n_render, t0);
    j[name] = f;
    std::printf("  %-28s %8.1f frames/s   (goal >= %.0f)\n", name, f, goal);
  }
  // Detection on the 1280x720 frame.
  const std::vector<ObjectTruth> truth = renderer->RenderInto(s.scene, K720, s.cam, image);
  ClassicalDetector det(cfg.vision.detector);
  const cv::Mat m = AsMat(image);
  const PixelBox& tb = truth.front().box;
  const int side = cfg.vision.detector.local_window;
  const cv::Rect local(std::clamp(int(tb.cx()) - side / 2, 0, K720.width - side),
                       std::clamp(int(tb.cy()) - side / 2, 0, K720.height - side), side, side);
  std::size_t found = 0;
  for (int i = 0; i < 3; ++i) found = det.Detect(m, local).size();
  auto t0 = Clock::now();
  for (int i = 0; i < n_local; ++i) found = det.Detect(m, local).size();
  j["detect_local_320_fps"] = fps(n_local, t0);
  std::printf("  %-28s %8.1f frames/s   (goal >= 300; %zu detections)\n", "detect_local_320_fps",
              j["detect_local_320_fps"].get<double>(), found);
  t0 = Clock::now();
  for (int i = 0; i < n_global; ++i) found = det.Detect(m).size();
  j["detect_global_1280x720_fps"] = fps(n_global, t0);
  std::printf("  %-28s %8.1f frames/s   (goal >= 30; %zu detections)\n", "detect_global_1280x720_fps",
              j["detect_global_1280x720_fps"].get<double>(), found);
  if (!a.json.empty() &&
      !WriteOutFile("bench vision", "--json", a.json, [&](const std::string& path) { WriteJson(path, j); }))
    return 2;
  return 0;
}

}  // namespace netcatch::apps
