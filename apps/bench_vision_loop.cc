// `netcatch bench vision-loop`: the closed pursuit loop with vision bearings (sensing.model: vision)
// against the same scenario with synthetic bearings — real-time factor, frames per second, time per
// frame (render, detect), detection rate and bearing error in the loop, estimate error.
//
// The figures are printed (and written with --json FILE), never asserted. The cameras run at the
// estimation rate (the sensor is called once per estimation step), so --hz sets rates.estimation_hz
// and, to keep the rate ratios integers, control_hz = hz * ceil(control/hz) and physics_hz likewise.
// llvmpipe's thread count is LP_NUM_THREADS, set from --threads before any GL context exists.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "cli_util.h"
#include "commands.h"
#include "netcatch/core/output.h"
#include "netcatch/pursuit/runner.h"
#include "netcatch/vision_bridge/vision_sensor.h"

namespace netcatch::apps {
using namespace netcatch::pursuit;

namespace {

double MeanOf(const std::vector<double>& v) {
  double s = 0;
  int n = 0;
  for (double x : v)
    if (std::isfinite(x)) s += x, ++n;
  return n ? s / n : -1;
}

// Mean position error of the primary estimator over the rows at least `settle` s after each
// pursuer's estimate was first initialised (the initialisation transient excluded).
double SettledError(const PursuitResult& r, double settle) {
  const Table& e = r.estimates;
  if (e.rows() == 0) return -1;
  const auto t = e.Column("t"), who = e.Column("pursuer"), est = e.Column("estimator"), init = e.Column("initialised"),
             err = e.Column("err_p");
  std::vector<double> t0;
  double sum = 0;
  int n = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (est[i] != 0 || init[i] == 0 || !std::isfinite(err[i])) continue;
    const std::size_t k = static_cast<std::size_t>(who[i]);
    if (t0.size() <= k) t0.resize(k + 1, -1);
    if (t0[k] < 0) t0[k] = t[i];
    if (t[i] >= t0[k] + settle) sum += err[i], ++n;
  }
  return n ? sum / n : -1;
}

}  // namespace

int RunBenchVisionLoop(const BenchVisionLoopArgs& a) {
  if (!a.json.empty() && !CheckOutFile("bench vision-loop", "--json", a.json)) return 2;
  if (a.threads >= 0) setenv("LP_NUM_THREADS", std::to_string(a.threads).c_str(), 1);
  const char* lp = std::getenv("LP_NUM_THREADS");
  nlohmann::json j;
  try {
    const int cameras = a.quick ? std::min(a.cameras, 2) : a.cameras;
    const double duration = a.quick ? 1.5 : a.duration;
    LoadedScenario base = LoadPursuitScenario(a.scenario, a.overrides);
    const double hz = a.hz > 0 ? a.hz : base.cfg.rates.estimation_hz;
    const double control = hz * std::ceil(base.cfg.rates.control_hz / hz - 1e-9);
    const double physics = control * std::ceil(base.cfg.rates.physics_hz / control - 1e-9);
    std::vector<std::string> ov = a.overrides;
    ov.push_back("pursuers.count=" + std::to_string(cameras));
    ov.push_back("duration=" + FormatValue(duration));
    ov.push_back("rates.estimation_hz=" + FormatValue(hz));
    ov.push_back("rates.control_hz=" + FormatValue(control));
    ov.push_back("rates.physics_hz=" + FormatValue(physics));
    if (cameras != base.cfg.pursuers.count) ov.push_back("comms.topology=complete");
    std::vector<std::string> ov_vision = ov, ov_synth = ov;
    ov_vision.push_back("sensing.model=vision");
    ov_synth.push_back("sensing.model=synthetic");
    const LoadedScenario vis = LoadPursuitScenario(a.scenario, ov_vision);
    const LoadedScenario syn = LoadPursuitScenario(a.scenario, ov_synth);
    auto env = std::make_shared<const Envelope>(BuildEnvelope(vis.cfg.fire, vis.cfg.gun));

    std::printf("netcatch bench vision-loop: %s, %d cameras at %g Hz (%dx%d, hfov %g deg), control %g Hz, "
                "physics %g Hz, %g s; LP_NUM_THREADS=%s\n",
                vis.path.c_str(), cameras, hz, vis.cfg.sensing.vision.camera.width,
                vis.cfg.sensing.vision.camera.height, vis.cfg.sensing.vision.camera.hfov_deg, control, physics,
                duration, lp ? lp : "unset");
    auto run = [&](const LoadedScenario& l) {
      RunOptions o;
      o.envelope = env;
      o.scenario_dir = l.dir;
      o.log = true;  // the estimate error needs the tables
      return RunPursuit(l.cfg, o);
    };
    vision_bridge::ResetGlobalVisionStats();
    const PursuitResult rv = run(vis);
    const vision_bridge::VisionLoopStats s = vision_bridge::GlobalVisionStats();
    const PursuitResult rs = run(syn);

    const double rtf_v = rv.sim_seconds / rv.wall_seconds, rtf_s = rs.sim_seconds / rs.wall_seconds;
    const double fps = s.frames / rv.wall_seconds;
    const double det_rate = s.target_visible ? double(s.valid_visible) / s.target_visible : -1;
    const double precision = s.valid ? double(s.correct) / s.valid : -1;
    const double err_med = Quantile(s.bearing_errors, 0.5), err_p95 = Quantile(s.bearing_errors, 0.95);
    const double pe_v = MeanOf(rv.mean_position_error), pe_s = MeanOf(rs.mean_position_error);
    const double se_v = SettledError(rv, 2.0), se_s = SettledError(rs, 2.0);
    std::printf("  vision:    %.1f s simulated in %.2f s wall => %.2fx real time (goal >= 1x); status %s, verdict %s "
                "(scorer %s)\n",
                rv.sim_seconds, rv.wall_seconds, rtf_v, rv.status.name().c_str(), rv.verdict.c_str(), rv.scorer.c_str());
    std::printf("             %lld frames = %.0f frames/s; per frame render %.2f ms, detect %.2f ms; %.0f %% in the "
                "local window\n",
                static_cast<long long>(s.frames), fps, 1e3 * s.render_seconds / std::max<double>(1, s.frames),
                1e3 * s.detect_seconds / std::max<double>(1, s.frames), 100.0 * s.local / std::max<double>(1, s.frames));
    std::printf("             target in view in %lld frames, detected in %lld (%.1f %%); %lld detections, %lld on the "
                "target (precision %.3f); bearing error median %.2f mrad, p95 %.2f mrad\n",
                static_cast<long long>(s.target_visible), static_cast<long long>(s.valid_visible), 100 * det_rate,
                static_cast<long long>(s.valid), static_cast<long long>(s.correct), precision, 1e3 * err_med,
                1e3 * err_p95);
    std::printf("             mean estimate error %.3f m once initialised, %.3f m from 2 s after initialisation\n", pe_v,
                se_v);
    std::printf("  synthetic: %.1f s simulated in %.3f s wall => %.0fx real time; status %s, verdict %s; mean estimate "
                "error %.3f m once initialised, %.3f m from 2 s after\n",
                rs.sim_seconds, rs.wall_seconds, rtf_s, rs.status.name().c_str(), rs.verdict.c_str(), pe_s, se_s);
    j["scenario"] = vis.path;
    j["cameras"] = cameras;
    j["camera_hz"] = hz;
    j["width"] = vis.cfg.sensing.vision.camera.width;
    j["height"] = vis.cfg.sensing.vision.camera.height;
    j["lp_num_threads"] = lp ? lp : "unset";
    j["vision"] = {{"sim_seconds", rv.sim_seconds}, {"wall_seconds", rv.wall_seconds}, {"real_time_factor", rtf_v},
                   {"frames", s.frames}, {"frames_per_second", fps},
                   {"render_ms_per_frame", 1e3 * s.render_seconds / std::max<double>(1, s.frames)},
                   {"detect_ms_per_frame", 1e3 * s.detect_seconds / std::max<double>(1, s.frames)},
                   {"target_visible_frames", s.target_visible}, {"detected_visible_frames", s.valid_visible},
                   {"detection_rate", det_rate}, {"detections", s.valid}, {"correct_detections", s.correct},
                   {"precision", precision}, {"bearing_error_median_rad", err_med}, {"bearing_error_p95_rad", err_p95},
                   {"mean_position_error", pe_v}, {"settled_position_error", se_v}, {"status", rv.status.name()}, {"verdict", rv.verdict},
                   {"scorer", rv.scorer}};
    j["synthetic"] = {{"sim_seconds", rs.sim_seconds}, {"wall_seconds", rs.wall_seconds},
                      {"real_time_factor", rtf_s}, {"mean_position_error", pe_s}, {"settled_position_error", se_s}, {"status", rs.status.name()},
                      {"verdict", rs.verdict}};
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "netcatch bench vision-loop: config error: %s\n", e.what());
    return 2;
  }
  if (!a.json.empty() &&
      !WriteOutFile("bench vision-loop", "--json", a.json, [&](const std::string& path) { WriteJson(path, j); }))
    return 2;
  return 0;
}

}  // namespace netcatch::apps
