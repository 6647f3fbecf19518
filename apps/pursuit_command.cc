// `netcatch run`, `netcatch batch`, `netcatch bench pursuit`: the closed pursuit loop from the
// command line. The loop itself lives in pursuit/ (runner.h) so Python runs the same code.
// Exit codes as `netcatch net`: 0 complete, 2 bad input (key named, nothing written), 3 a run ended
// with a non-complete status (outputs written), 1 internal error.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <thread>
#include <map>

#include "cli_util.h"
#include "commands.h"
#include "netcatch/core/output.h"
#include "netcatch/pursuit/decision_log.h"
#include "netcatch/pursuit/runner.h"
#include "netcatch/pursuit/sim.h"
#include "netcatch/pursuit/trial_cost.h"

namespace netcatch::apps {
namespace fs = std::filesystem;
using namespace netcatch::pursuit;

namespace {

// Loads the scenario, applies --seed; ConfigError propagates.
LoadedScenario Load(const std::string& scenario, const std::vector<std::string>& overrides, long long seed) {
  std::vector<std::string> ov = overrides;
  if (seed >= 0) ov.push_back("seed=" + std::to_string(seed));
  LoadedScenario l = LoadPursuitScenario(scenario, ov);
  // A missing scenario file is reported by LoadYamlWithIncludes as a ConfigError already.
  return l;
}

bool CheckOut(const std::string& out, const char* cmd) { return CheckOutFolder(cmd, out); }

// What `usual` means for the guards: the shipped scenarios' trials (pursuit_default 40 s,
// paper_field 60 s) take ~0.5-1 s of CPU each with synthetic bearings, most of it full-net shots.
constexpr double kLargeLoopSeconds = 60;  // s of wall time predicted: warn above this

}  // namespace

int RunPursuitCommand(const RunCommandArgs& a) {
  LoadedScenario l;
  PursuitResult r;
  std::shared_ptr<const Envelope> env;
  try {
    l = Load(a.scenario, a.overrides, a.seed);
    env = std::make_shared<const Envelope>(BuildEnvelope(l.cfg.fire, l.cfg.gun));
  } catch (const ConfigError& e) {
    std::cerr << "netcatch run: config error: " << e.what() << "\n";
    return 2;
  }
  const std::string out = a.out.empty() ? (fs::path("out") / fs::path(l.path).stem()).string() : a.out;
  if (!CheckOut(out, "run")) return 2;
  PrintWarnings("run", ScenarioWarnings(l.cfg));
  if (!a.quiet) {
    double lo, hi;
    CapturableSpanOnAxis(*env->model, lo, hi);
    std::cout << "netcatch run: " << l.path << " (seed " << l.cfg.seed << ")\n";
    std::printf("  envelope: %s, built in %.2f s; net open %.3f-%.3f s; capturable on the gun axis %.2f-%.2f m\n",
                env->net_scenario.c_str(), env->build_seconds, env->model->t_open(), env->model->t_close(), lo, hi);
    std::cout << std::flush;
  }
  WallLimit limit(a.timeout);
  try {
    // Size guard: a run far longer than the shipped scenarios' says what it will cost first.
    if (!a.quiet && l.cfg.duration > 120) {
      const double cpu = MeasureTrialCost(l.cfg, env, l.dir).Trial(l.cfg.duration);
      if (cpu > kLargeLoopSeconds) {
        char what[96];
        std::snprintf(what, sizeof what, "run: %.6g s simulated", l.cfg.duration);
        WarnLargeCost("run", what, cpu, "", "the shipped scenarios' runs take ~1-2 s", "--timeout S");
      }
    }
    ProgressBar bar("simulating", a.quiet);
    RunOptions o;
    o.envelope = env;
    o.scenario_dir = l.dir;
    o.cancel = limit.flag();
    o.progress = [&](double f) {
      char t[48];
      std::snprintf(t, sizeof t, "%.6g of %.6g s", f * l.cfg.duration, l.cfg.duration);
      bar.Update(f, t);
    };
    r = RunPursuit(l.cfg, o);
  } catch (const ConfigError& e) {
    std::cerr << "netcatch run: config error: " << e.what() << "\n";
    return 2;
  }
  if (limit.expired() && r.status.code == RunStatus::Code::kTimeout)
    r.status.message = "--timeout " + FormatValue(a.timeout) + " s: the wall limit was reached";
  PursuitScenario cfg = l.cfg;
  // The pictures are drawn in the temporary folder too: the folder appears with all of its files.
  const bool plots = cfg.output.plots && !a.no_plots;
  std::string plot_line;
  if (!WriteStaged("run", out, [&](const std::string& dir) {
        WritePursuitRun(dir, cfg, r);
        bool ok = false;  // (the line is printed after the summary)
        if (plots) plot_line = PlotScriptLine("plot_pursuit.py", dir, "fig5.png", out, "plots", &ok);
      }))
    return 2;
  if (!a.quiet) {
    std::printf("  status: %s at t = %.2f s%s%s\n", r.status.name().c_str(), r.status.t_reached,
                r.status.message.empty() ? "" : " — ", r.status.message.c_str());
    std::printf("  shots fired: %d; verdict: %s (scorer %s%s)", r.shots, r.verdict.c_str(), r.scorer.c_str(),
                r.scorer == "envelope" ? ": the envelope's opinion, not the full-net physics" : "");
    if (r.t_capture >= 0) std::printf("; capture at t = %.2f s", r.t_capture);
    std::printf("\n  mean position error per pursuer (m):");
    for (double e : r.mean_position_error) std::printf(" %.3f", e);
    std::printf("\n  min separation %.2f m; true target capturable by someone %.0f %% of the time\n", r.min_separation,
                100 * r.capturable_fraction);
    std::printf("  %.1f s simulated in %.3f s wall (%.0fx real time)\n", r.sim_seconds, r.wall_seconds,
                r.wall_seconds > 0 ? r.sim_seconds / r.wall_seconds : 0);
    std::printf("  outputs: %s/{config.resolved.yaml, seed.txt, pursuers/target/estimates/inputs/messages.csv, events.csv, log.npz, summary.json}\n",
                out.c_str());
    std::cout << plot_line;
  }
  return r.status.ok() ? 0 : 3;
}

int RunBatchCommand(const BatchCommandArgs& a) {
  LoadedScenario l;
  std::shared_ptr<const Envelope> env;
  TrialCost cost;  // one trial's set-up, loop and shot costs (the size guard, trial_cost.h)
  try {
    l = Load(a.scenario, a.overrides, a.seed);
    // Build-time errors (missing waypoint file, unavailable scorer) are input errors too: a probe
    // trial (the scenario's first second) runs before any output exists; it also measures a
    // trial's cost for the estimate (and times one scored shot). The batch shares this envelope.
    env = std::make_shared<const Envelope>(BuildEnvelope(l.cfg.fire, l.cfg.gun));
    cost = MeasureTrialCost(l.cfg, env, l.dir);
  } catch (const ConfigError& e) {
    std::cerr << "netcatch batch: config error: " << e.what() << "\n";
    return 2;
  }
  const std::string out = a.out.empty() ? (fs::path("out") / (fs::path(l.path).stem().string() + "_batch")).string() : a.out;
  if (!CheckOut(out, "batch")) return 2;
  PrintWarnings("batch", ScenarioWarnings(l.cfg));  // once per batch, not per trial
  if (!a.quiet) {
    std::cout << "netcatch batch: " << l.path << ", " << a.trials << " trials on " << a.jobs << " threads, seeds "
              << l.cfg.seed << ".." << l.cfg.seed + a.trials - 1 << "\n";
    // Size guard (trials x duration): the estimate from the probe's measured parts (trial_cost.h).
    // An upper bound: every trial is costed for its whole duration, every armable net and a centred
    // capture per shot, while most trials end at their first verdict and a miss ends early
    // (paper_field, 100 trials: 256 s of CPU estimated, 62 s taken; issue 13's notes).
    const BatchCost est = EstimateBatch(cost, a.trials, l.cfg.duration, a.jobs,
                                        int(std::max(1u, std::thread::hardware_concurrency())));
    std::printf("  estimate: about %.3g s of CPU at most, %.3g s wall on %d threads (every trial running its whole "
                "%.6g s: %.3g s set-up + %.3g s per simulated second + %d shots x %.3g s (scorer %s); a trial "
                "ending at its verdict costs less)\n",
                est.cpu_seconds, est.wall_seconds, est.threads, l.cfg.duration, cost.setup_seconds,
                cost.seconds_per_sim_second, cost.max_shots, cost.seconds_per_shot, l.cfg.scorer.kind.c_str());
    std::cout << std::flush;
    if (est.wall_seconds > kLargeLoopSeconds) {
      char what[96], wall[64];
      std::snprintf(what, sizeof what, "batch: %d trials x %.6g s simulated", a.trials, l.cfg.duration);
      std::snprintf(wall, sizeof wall, ", %.0f s wall on %d threads", est.wall_seconds, est.threads);
      WarnLargeCost("batch", what, est.cpu_seconds, wall, "the shipped scenarios' trials take ~0.5-1 s each",
                    "--timeout S");
    }
  }
  WallLimit limit(a.timeout);
  ProgressBar bar("trials", a.quiet);
  auto progress = [&](int done, int total) {
    bar.Update(double(done) / total, std::to_string(done) + "/" + std::to_string(total));
  };
  const BatchResult b = RunBatch(l.cfg, a.trials, a.jobs, l.dir, progress, env, limit.flag());
  bar.Done();
  if (!WriteStaged("batch", out, [&](const std::string& dir) {
        WriteText((fs::path(dir) / "config.resolved.yaml").string(), ToYaml(l.cfg));
        WriteText((fs::path(dir) / "seed.txt").string(), std::to_string(l.cfg.seed) + "\n");
        WriteJson((fs::path(dir) / "summary.json").string(), BatchJson(b));
        if (l.cfg.output.decision_states) WriteDecisionLog(dir, b.decision_header, b.decisions, b.decision_paths);
      }))
    return 2;
  if (b.shots_pierced > 0) {
    char which[160];
    std::snprintf(which, sizeof which, "%d of %d scored shots had a thread or node reach the target's surface",
                  b.shots_pierced, b.shots_scored);
    PrintWarnings("batch", {PierceWarning(which, "summary.json shots.pierced; each run's shots[].pierced_queries", true,
                                          0, "contact.frequency of the scorer's net (fire.net_scenario)")});
  }
  if (!a.quiet) {
    std::printf("  capture rate %d/%d = %.1f %% (95 %% Wilson CI %.1f-%.1f %%), scorer %s%s\n", b.captures, b.valid,
                100 * b.capture_rate, 100 * b.ci_low, 100 * b.ci_high, b.scorer.c_str(),
                b.scorer == "envelope" ? " (the envelope's opinion, not the full-net physics)" : "");
    {
      const nlohmann::json o = BatchJson(b)["outcomes"];  // the counts and intervals summary.json holds
      std::printf("  outcomes of the %d completed trials (95 %% Wilson CI): ", b.valid);
      for (const auto& [key, label] : {std::pair<const char*, const char*>{"captured", "captured"}, {"grazed", ", grazed"},
                                       {"missed", ", missed"}, {"none", ", no shot scored"}})
        std::printf("%s %d (%.0f-%.0f %%)", label, o[key]["count"].get<int>(), 100 * o[key]["ci"][0].get<double>(),
                    100 * o[key]["ci"][1].get<double>());
      std::printf("\n");
    }
    if (b.mean_time_to_capture >= 0) std::printf("  mean time to capture %.2f s", b.mean_time_to_capture);
    else std::printf("  no capture");
    std::printf("; mean shots fired %.2f; failed trials %d", b.mean_shots, b.failed);
    if (b.failed > 0) {
      // Which statuses, and the first failed trial's message (summary.json's per_trial has each).
      std::map<std::string, int> by;
      const BatchRow* first = nullptr;
      for (const BatchRow& r : b.rows)
        if (r.status != "complete") {
          ++by[r.status];
          if (!first) first = &r;
        }
      const char* sep = " (";
      for (const auto& [name, k] : by) std::printf("%s%s %d", sep, name.c_str(), k), sep = ", ";
      std::printf("); first: trial %d (seed %llu): %s", first->trial, static_cast<unsigned long long>(first->seed),
                  first->message.c_str());
    }
    std::printf("\n");
    std::printf("  wall %.2f s (envelope %.2f s); outputs: %s/summary.json\n", b.wall_seconds, b.envelope_build_seconds,
                out.c_str());
  }
  return b.failed == 0 ? 0 : 3;
}

int RunBenchPursuit(const BenchPursuitArgs& a) {
  if (!a.json.empty() && !CheckOutFile("bench pursuit", "--json", a.json)) return 2;
  nlohmann::json j;
  try {
    // 1) paper_sim, 30 s, 4 pursuers, no shot (no capture mode), logging on: real-time factor on one core.
    LoadedScenario sim = LoadPursuitScenario("paper_sim", {"modes.commands=[\"0 surround\"]", "duration=30"});
    auto env = std::make_shared<const Envelope>(BuildEnvelope(sim.cfg.fire, sim.cfg.gun));
    const int repeats = a.quick ? 1 : 5;
    double best = 1e300, sim_s = 0;
    for (int k = 0; k < repeats; ++k) {
      RunOptions o;
      o.envelope = env;
      o.scenario_dir = sim.dir;
      const PursuitResult r = RunPursuit(sim.cfg, o);
      best = std::min(best, r.wall_seconds);
      sim_s = r.sim_seconds;
    }
    std::printf("paper_sim: %.0f s simulated, 4 pursuers, no shot: best of %d %.4f s wall => %.0fx real time "
                "(goal >= 500x)\n", sim_s, repeats, best, sim_s / best);
    j["paper_sim"] = {{"sim_seconds", sim_s}, {"wall_seconds", best}, {"real_time_factor", sim_s / best},
                      {"repeats", repeats}, {"envelope_build_seconds", env->build_seconds}};
    // 2) paper_field batch.
    LoadedScenario field = LoadPursuitScenario("paper_field", {});
    const int trials = a.quick ? std::min(10, a.trials) : a.trials;  // --quick --trials 2: a 2-trial smoke batch
    const BatchResult b = RunBatch(field.cfg, trials, a.jobs, field.dir);
    std::printf("paper_field: %d trials on %d threads in %.2f s wall (envelope %.2f s); capture rate %.1f %% "
                "[%.1f, %.1f] (scorer %s)\n", trials, a.jobs, b.wall_seconds, b.envelope_build_seconds,
                100 * b.capture_rate, 100 * b.ci_low, 100 * b.ci_high, b.scorer.c_str());
    j["paper_field_batch"] = {{"trials", trials}, {"jobs", a.jobs}, {"wall_seconds", b.wall_seconds},
                              {"envelope_build_seconds", b.envelope_build_seconds}, {"capture_rate", b.capture_rate},
                              {"ci_low", b.ci_low}, {"ci_high", b.ci_high}, {"scorer", b.scorer}};
  } catch (const ConfigError& e) {
    std::cerr << "netcatch bench pursuit: config error: " << e.what() << "\n";
    return 2;
  }
  if (!a.json.empty() &&
      !WriteOutFile("bench pursuit", "--json", a.json, [&](const std::string& path) { WriteJson(path, j); }))
    return 2;
  return 0;
}

}  // namespace netcatch::apps
