// `netcatch vision eval` and `netcatch vision dataset`: the vision pipeline (render/) on seeded
// sequences (render/vision_scenes.h).
//
//   eval     renders every sequence through one observing pursuer's global-local detector, neighbour
//            elimination and bearing, and scores the chosen box against the target's ground truth:
//            recall and precision (overall, per target size in pixels, per background), bearing
//            error (median, 95th percentile), render and detect frames per second. Writes
//            config.resolved.yaml, frames.csv (one row per frame), summary.json and examples/*.png
//            (boxes drawn: truth green, chosen detection red, other candidates yellow, eliminated
//            candidates magenta, neighbour squares blue). Plots: python3 apps/plot_vision.py DIR.
//   dataset  writes images/NNNNNN.png, labels/NNNNNN.txt (YOLO: class cx cy w h, normalised; class 0
//            target, 1 pursuer) and dataset.yaml.
// Everything but the *_fps figures is deterministic in config + seed.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <set>

#include <opencv2/imgproc.hpp>

#include "cli_util.h"
#include "commands.h"
#include "netcatch/core/config.h"
#include "netcatch/core/output.h"
#include "netcatch/core/rng.h"
#include "netcatch/render/vision_scenes.h"

namespace netcatch::apps {
namespace fs = std::filesystem;
using namespace netcatch::render;

namespace {

using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

// Loads the config and makes the renderer; prints the error and returns false on bad input.
bool Load(const char* cmd, const std::string& config, const std::vector<std::string>& overrides, const std::string& out,
          VisionRunConfig& cfg, std::shared_ptr<Renderer>& renderer, std::string& path) {
  path = config.empty() ? (fs::path(DataDir()) / "scenarios" / "vision_default.yaml").string() : config;
  try {
    cfg = LoadConfig<VisionRunConfig>(path, overrides);
  } catch (const ConfigError& e) {
    std::cerr << "netcatch vision " << cmd << ": config error: " << e.what() << "\n";
    return false;
  }
  if (!CheckOutFolder((std::string("vision ") + cmd).c_str(), out)) return false;
  try {
    renderer = MakeRenderer(cfg.vision.render);
    CheckImageSize(*renderer, cfg.vision.camera, "camera");
  } catch (const ConfigError& e) {
    std::cerr << "netcatch vision " << cmd << ": config error: " << e.what() << "\n";
    return false;
  }
  return true;
}

bool Matches(const PixelBox& d, const PixelBox& truth, double iou) {
  return IoU(d, truth) >= iou || (d.cx() >= truth.x0 && d.cx() <= truth.x1 && d.cy() >= truth.y0 && d.cy() <= truth.y1);
}


struct Tally {
  long visible = 0, tp = 0, fn = 0, fp = 0, candidate_hit = 0;
  std::vector<double> errors;
  nlohmann::json ToJson() const {
    return {{"frames_target_visible", visible}, {"true_positives", tp}, {"false_negatives", fn},
            {"false_positives", fp},
            {"recall", JsonNumberOrNull(visible ? double(tp) / visible : NAN)},
            {"precision", JsonNumberOrNull(tp + fp ? double(tp) / (tp + fp) : NAN)},
            {"detector_recall", JsonNumberOrNull(visible ? double(candidate_hit) / visible : NAN)},
            {"bearing_error_median_rad", JsonNumberOrNull(Quantile(errors, 0.5))},
            {"bearing_error_p95_rad", JsonNumberOrNull(Quantile(errors, 0.95))}};
  }
};

void DrawBox(cv::Mat& bgr, const PixelBox& b, const cv::Scalar& c, int grow) {
  cv::rectangle(bgr, cv::Point(int(std::floor(b.x0)) - grow, int(std::floor(b.y0)) - grow),
                cv::Point(int(std::ceil(b.x1)) + grow, int(std::ceil(b.y1)) + grow), c, 1);
}

std::string Env(const char* name) {
  const char* v = std::getenv(name);
  return v ? v : "";
}

}  // namespace

int RunVisionEval(const VisionCommandArgs& a) {
  VisionRunConfig cfg;
  std::shared_ptr<Renderer> renderer;
  std::string path;
  const std::string out_guess = a.out.empty() ? "out/vision_eval" : a.out;
  if (!Load("eval", a.config, a.overrides, out_guess, cfg, renderer, path)) return 2;
  const std::string out = out_guess;
  // Written in a temporary folder moved to --out whole at the end (a re-run replaces the last one).
  std::unique_ptr<StagedDir> staged;
  try {
    staged = std::make_unique<StagedDir>(out);
  } catch (const std::runtime_error& e) {
    std::cerr << "netcatch vision eval: config error: --out: '" << out << "' cannot be written: " << e.what() << "\n";
    return 2;
  }
  const std::string dir = staged->path();
  fs::create_directories(fs::path(dir) / "examples");
  WriteText((fs::path(dir) / "config.resolved.yaml").string(), ToYaml(cfg));
  const Intrinsics K = cfg.vision.camera.Resolve();
  if (!a.quiet)
    std::cout << "netcatch vision eval: " << path << "\n  renderer " << renderer->Description() << " (LP_NUM_THREADS="
              << (Env("LP_NUM_THREADS").empty() ? "unset" : Env("LP_NUM_THREADS")) << ")\n  " << cfg.scenes.sequences
              << " sequences x " << cfg.scenes.frames << " frames at " << K.width << "x" << K.height << std::endl;

  const std::vector<double> edges = {0, 3, 6, 12, 24, 48, 96, 1e9};
  std::vector<Tally> bins(edges.size() - 1);
  Tally all, sky, ground, sky_ge12;
  long fp_invisible = 0, pursuer_chosen = 0, frames_total = 0;
  double render_s = 0, detect_s = 0;
  CsvWriter csv((fs::path(dir) / "frames.csv").string(),
                {"sequence", "frame", "sky", "range_m", "target_visible", "target_size_px", "valid", "match",
                 "candidates", "eliminated", "local", "det_cx", "det_cy", "gt_cx", "gt_cy", "bearing_error_rad",
                 "candidate_match", "chose_pursuer"});
  const int total_frames = cfg.scenes.sequences * cfg.scenes.frames;
  // Example frames spread over the run, alternating between neighbouring sequences (sky, ground)
  // and moving through the frames of a sequence.
  std::set<int> examples;
  const int n_examples = std::min(cfg.eval.example_frames, total_frames);
  for (int k = 0; k < n_examples; ++k)
    examples.insert((k * total_frames / n_examples + (k % 2) * cfg.scenes.frames + (7 * k) % cfg.scenes.frames) % total_frames);
  Image image;
  for (int si = 0; si < cfg.scenes.sequences; ++si) {
    const std::vector<SceneSample> seq = GenerateSequence(cfg.scenes, K, si, cfg.seed);
    VisionPipeline pipeline(cfg.vision, renderer);
    std::mt19937_64 noise = RngStreams(cfg.seed).Stream("vision.pixel_noise." + std::to_string(si));
    for (const SceneSample& s : seq) {
      const auto t0 = Clock::now();
      const std::vector<ObjectTruth> truth = renderer->RenderInto(s.scene, K, s.cam, image);
      const auto t1 = Clock::now();
      const VisionMeasurement m = pipeline.Process(image, s.cam, s.neighbours_W, noise);
      const auto t2 = Clock::now();
      render_s += Seconds(t0, t1);
      detect_s += Seconds(t1, t2);
      ++frames_total;

      const ObjectTruth& gt = truth.front();
      const double size = gt.visible ? std::max(gt.box.width(), gt.box.height()) : 0.0;
      const bool match = m.valid && gt.visible && Matches(m.detection.box, gt.box, cfg.eval.match_iou);
      bool cand_match = false;
      for (const Detection& d : m.candidates) cand_match |= gt.visible && Matches(d.box, gt.box, cfg.eval.match_iou);
      bool chose_pursuer = false;
      if (m.valid && !match)
        for (std::size_t k = 1; k < truth.size(); ++k)
          chose_pursuer |= truth[k].visible && Matches(m.detection.box, truth[k].box, cfg.eval.match_iou);
      double err = NAN;
      if (match) {
        const Eigen::Vector3d g_true = (s.scene.target.p_W - s.cam.p_WCam).normalized();
        err = std::acos(std::clamp(g_true.dot(m.g_W), -1.0, 1.0));
      }
      std::vector<Tally*> tallies = {&all, s.sky ? &sky : &ground};
      if (gt.visible) {
        const auto it = std::upper_bound(edges.begin(), edges.end(), size);
        tallies.push_back(&bins[std::max<std::ptrdiff_t>(0, it - edges.begin() - 1)]);
        if (s.sky && size >= 12) tallies.push_back(&sky_ge12);
      }
      for (Tally* t : tallies) {
        if (gt.visible) {
          ++t->visible;
          t->candidate_hit += cand_match;
          if (match) { ++t->tp; t->errors.push_back(err); } else { ++t->fn; }
        }
        if (m.valid && !match) ++t->fp;
      }
      if (m.valid && !match && !gt.visible) ++fp_invisible;
      pursuer_chosen += chose_pursuer;
      csv.Row({double(s.sequence), double(s.frame), double(s.sky), truth.front().range, double(gt.visible), size,
               double(m.valid), double(match), double(m.candidates.size()), double(m.eliminated.size()), double(m.local),
               m.valid ? m.detection.box.cx() : NAN, m.valid ? m.detection.box.cy() : NAN,
               gt.visible ? gt.box.cx() : NAN, gt.visible ? gt.box.cy() : NAN, err, double(cand_match),
               double(chose_pursuer)});

      // Example frames, evenly spread over the run.
      const int idx = si * cfg.scenes.frames + s.frame;
      if (examples.count(idx)) {
        cv::Mat bgr;
        cv::cvtColor(AsMat(image), bgr, cv::COLOR_RGB2BGR);
        for (const ObjectTruth& t : truth)
          if (t.visible) DrawBox(bgr, t.box, cv::Scalar(0, 200, 0), 1);
        for (const Eigen::Vector3d& p : s.neighbours_W) {
          const NeighbourProjection n = ProjectNeighbour(K, s.cam, p, cfg.vision.neighbours);
          if (n.in_front) DrawBox(bgr, n.box(), cv::Scalar(255, 80, 0), 0);
        }
        for (const Detection& d : m.candidates) DrawBox(bgr, d.box, cv::Scalar(0, 220, 255), 3);
        for (const Detection& d : m.eliminated) DrawBox(bgr, d.box, cv::Scalar(255, 0, 255), 4);
        if (m.valid) DrawBox(bgr, m.detection.box, cv::Scalar(0, 0, 255), 5);
        if (m.local) cv::rectangle(bgr, m.roi, cv::Scalar(200, 200, 200), 1);
        char name[64];
        std::snprintf(name, sizeof name, "seq%03d_frame%03d_%s.png", s.sequence, s.frame, s.sky ? "sky" : "ground");
        cv::Mat rgb;
        cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
        WritePng((fs::path(dir) / "examples" / name).string(), rgb.cols, rgb.rows, 3, rgb.data, rgb.step);
      }
    }
  }

  nlohmann::json table = nlohmann::json::array();
  for (std::size_t b = 0; b < bins.size(); ++b) {
    nlohmann::json row = bins[b].ToJson();
    row["size_min_px"] = edges[b];
    row["size_max_px"] = b + 2 == edges.size() ? nlohmann::json(nullptr) : nlohmann::json(edges[b + 1]);
    table.push_back(row);
  }
  nlohmann::json j = all.ToJson();
  j["render_fps"] = frames_total / render_s;
  j["detect_fps"] = frames_total / detect_s;
  j["frames"] = frames_total;
  j["false_positives_target_not_visible"] = fp_invisible;
  j["chose_a_pursuer"] = pursuer_chosen;
  j["per_size"] = table;
  j["sky"] = sky.ToJson();
  j["ground"] = ground.ToJson();
  j["sky_target_at_least_12px"] = sky_ge12.ToJson();
  j["seed"] = cfg.seed;
  j["resolution"] = {K.width, K.height};
  j["renderer"] = renderer->Description();
  j["lp_num_threads"] = Env("LP_NUM_THREADS").empty() ? nlohmann::json(nullptr) : nlohmann::json(Env("LP_NUM_THREADS"));
  j["definitions"] =
      "per frame, the pipeline's chosen box (after neighbour elimination) against the target's truth box: a match is "
      "IoU >= eval.match_iou or the box centre inside the truth box. recall = matches / frames with the target "
      "visible; precision = matches / frames with a chosen box; detector_recall = frames where any candidate "
      "matched; bearing error = angle between the measured bearing (with bearing.pixel_noise_px) and the true "
      "direction camera -> target centre, over matches. render_fps / detect_fps are wall-clock (not reproducible).";
  csv.Close();
  WriteJson((fs::path(dir) / "summary.json").string(), j);
  try {
    staged->Commit();
  } catch (const std::runtime_error& e) {
    std::cerr << "netcatch vision eval: config error: --out: '" << out << "' cannot be written: " << e.what() << "\n";
    return 2;
  }
  if (!a.quiet) {
    std::printf("  recall %.4f  precision %.4f  (sky >= 12 px: recall %.4f precision %.4f)\n",
                j["recall"].is_null() ? NAN : j["recall"].get<double>(),
                j["precision"].is_null() ? NAN : j["precision"].get<double>(),
                sky_ge12.visible ? double(sky_ge12.tp) / sky_ge12.visible : NAN,
                sky_ge12.tp + sky_ge12.fp ? double(sky_ge12.tp) / (sky_ge12.tp + sky_ge12.fp) : NAN);
    std::printf("  bearing error median %.3g rad, p95 %.3g rad\n", Quantile(all.errors, 0.5), Quantile(all.errors, 0.95));
    std::printf("  render %.1f frames/s, detect %.1f frames/s\n", frames_total / render_s, frames_total / detect_s);
    std::printf("  %-12s %8s %8s %8s %8s\n", "size px", "frames", "recall", "precis.", "det.rec");
    for (std::size_t b = 0; b < bins.size(); ++b) {
      const Tally& t = bins[b];
      char label[32];
      std::snprintf(label, sizeof label, b + 2 == edges.size() ? "%.0f+" : "%.0f-%.0f", edges[b], edges[b + 1]);
      std::printf("  %-12s %8ld %8.3f %8.3f %8.3f\n", label, t.visible, t.visible ? double(t.tp) / t.visible : NAN,
                  t.tp + t.fp ? double(t.tp) / (t.tp + t.fp) : NAN, t.visible ? double(t.candidate_hit) / t.visible : NAN);
    }
    std::printf("  outputs: %s/{config.resolved.yaml, frames.csv, summary.json, examples/}\n", out.c_str());
  }
  return 0;
}

int RunVisionDataset(const VisionDatasetArgs& a) {
  VisionRunConfig cfg;
  std::shared_ptr<Renderer> renderer;
  std::string path;
  const std::string out = a.out.empty() ? "out/vision_dataset" : a.out;
  if (a.frames < 1) {
    std::cerr << "netcatch vision dataset: config error: --frames: " << a.frames << " must be >= 1\n";
    return 2;
  }
  if (!Load("dataset", a.config, a.overrides, out, cfg, renderer, path)) return 2;
  // Written in a temporary folder moved to --out whole at the end (a re-run replaces the last one).
  std::unique_ptr<StagedDir> staged;
  try {
    staged = std::make_unique<StagedDir>(out);
  } catch (const std::runtime_error& e) {
    std::cerr << "netcatch vision dataset: config error: --out: '" << out << "' cannot be written: " << e.what() << "\n";
    return 2;
  }
  const std::string dir = staged->path();
  fs::create_directories(fs::path(dir) / "images");
  fs::create_directories(fs::path(dir) / "labels");
  WriteText((fs::path(dir) / "config.resolved.yaml").string(), ToYaml(cfg));
  const Intrinsics K = cfg.vision.camera.Resolve();
  Image image;
  int written = 0;
  long labels_target = 0, labels_pursuer = 0;
  for (int si = 0; written < a.frames; ++si) {
    for (const SceneSample& s : GenerateSequence(cfg.scenes, K, si, cfg.seed)) {
      if (written >= a.frames) break;
      const std::vector<ObjectTruth> truth = renderer->RenderInto(s.scene, K, s.cam, image);
      char stem[32];
      std::snprintf(stem, sizeof stem, "%06d", written);
      WritePng((fs::path(dir) / "images" / (std::string(stem) + ".png")).string(), image.width, image.height, 3,
               image.rgb.data());
      std::string lines;
      for (const ObjectTruth& t : truth) {
        if (!t.visible) continue;
        // YOLO: box centre and size over the image size, the image spanning [-0.5, W - 0.5].
        char line[128];
        std::snprintf(line, sizeof line, "%d %.6f %.6f %.6f %.6f\n", t.object == 0 ? 0 : 1, (t.box.cx() + 0.5) / K.width,
                      (t.box.cy() + 0.5) / K.height, t.box.width() / K.width, t.box.height() / K.height);
        lines += line;
        (t.object == 0 ? labels_target : labels_pursuer)++;
      }
      WriteText((fs::path(dir) / "labels" / (std::string(stem) + ".txt")).string(), lines);
      ++written;
    }
  }
  WriteText((fs::path(dir) / "dataset.yaml").string(),
            "# netcatch vision dataset (YOLO format): rendered by netcatch, seed " + std::to_string(cfg.seed) +
                ", config in config.resolved.yaml\npath: " + fs::absolute(out).string() +
                "\ntrain: images\nval: images\nnc: 2\nnames: [target, pursuer]\n");
  try {
    staged->Commit();
  } catch (const std::runtime_error& e) {
    std::cerr << "netcatch vision dataset: config error: --out: '" << out << "' cannot be written: " << e.what() << "\n";
    return 2;
  }
  if (!a.quiet)
    std::printf("netcatch vision dataset: %d images (%dx%d), %ld target and %ld pursuer labels in %s/\n", written,
                K.width, K.height, labels_target, labels_pursuer, out.c_str());
  return 0;
}

}  // namespace netcatch::apps
