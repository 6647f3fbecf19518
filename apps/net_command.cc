// `netcatch net`: load and check the scenario, run the shot, write the outputs, print a summary
// (the opening, and the net centre's path along the gun axis for aiming).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "aim_report.h"
#include "cli_util.h"
#include "commands.h"
#include "netcatch/core/config.h"
#include "netcatch/net/fixed_step.h"
#include "netcatch/net/net_model.h"
#include "netcatch/net/net_shot.h"
#include "netcatch/net/warnings.h"

namespace netcatch::apps {
namespace fs = std::filesystem;

int RunNetCommand(const NetCommandArgs& a) {
  const std::string path = a.config.empty() ? (fs::path(DataDir()) / "scenarios" / "net_default.yaml").string() : a.config;
  NetShotConfig cfg;
  try {
    cfg = LoadConfig<NetShotConfig>(path, a.overrides);
  } catch (const ConfigError& e) {
    // Bad input: say which key, what was given and what was expected; write nothing.
    std::cerr << "netcatch net: config error: " << e.what() << "\n";
    return 2;
  }
  const std::string out = a.out.empty() ? (fs::path("out") / fs::path(path).stem()).string() : a.out;
  if (!CheckOutFolder("net", out)) return 2;
  PrintWarnings("net", NetConfigWarnings(cfg));
  if (!a.quiet) {
    std::cout << "netcatch net: " << path << "\n";
    PrintDiffFromDefaults(cfg);
  }
  // Size guard (issue 13): the explicit shot's cost is predictable, nodes x steps at ~11 ns per
  // node-step (symplectic Euler, README table: 0.059 s for 365 nodes x 15,000 steps); a shot far
  // above the default's (~0.06 s) says what it will cost before it starts. CVODE's step count is
  // not known in advance: its progress lines (below) extrapolate the remaining time instead.
  // Under --quiet nobody sees the estimate or the progress: a shot above kQuietShotLimit is
  // refused naming the key that makes it large (the largest factor against the default shot:
  // duration, net.nodes_per_side or the step), unless solver.timeout bounds it.
  if (cfg.solver.method == "explicit") {
    const NetModel m = BuildNetModel(cfg.net, cfg.gravity);
    const double h = cfg.solver.fixed_step.is_auto ? AutoFixedStep(m, cfg.solver.explicit_scheme)
                                                   : cfg.solver.fixed_step.value;
    const double steps = std::ceil(cfg.duration / h);
    // Beyond the caches a node-step costs more: 24 ns measured for 1,000,004 nodes (124 s of CPU for
    // 5,148 steps, estimated 57 s at 11 ns).
    const double node_step = (m.num_nodes > 100000 ? 24e-9 : 11e-9) * (cfg.solver.explicit_scheme == "rk4" ? 4 : 1);
    const double estimate = m.num_nodes * steps * node_step;
    char what[120];
    std::snprintf(what, sizeof what, "shot: %d nodes x %.3g steps of %.3g s", m.num_nodes, steps, h);
    constexpr double kQuietShotLimit = 60;  // s of CPU: 1000x the default shot
    if (a.quiet && estimate > kQuietShotLimit && !(cfg.solver.timeout > 0)) {
      const NetShotConfig d;
      const NetModel md = BuildNetModel(d.net, d.gravity);
      const double r_duration = cfg.duration / d.duration, r_nodes = double(m.num_nodes) / md.num_nodes,
                   r_step = AutoFixedStep(md, d.solver.explicit_scheme) / h;
      std::string key = "duration", value = FormatValue(cfg.duration);
      if (r_nodes >= r_duration && r_nodes >= r_step) {
        key = "net.nodes_per_side";
        value = std::to_string(cfg.net.nodes_per_side);
      } else if (r_step > r_duration) {
        key = cfg.solver.fixed_step.is_auto ? "the explicit step (its stability limit: net.*)" : "solver.fixed_step";
        value = FormatValue(h);
      }
      std::fprintf(stderr,
                   "netcatch net: config error: %s: %s makes a large %s: about %.0f s of CPU, above the --quiet "
                   "limit of %.0f s (the default shot takes 0.06 s); lower it, or set solver.timeout (a wall "
                   "limit) or drop --quiet (the estimate and progress are shown) to run it\n",
                   key.c_str(), value.c_str(), what, estimate, kQuietShotLimit);
      return 2;
    }
    if (!a.quiet && estimate > 10)
      WarnLargeCost("net", what, estimate, "", "the default shot takes 0.06 s", "solver.timeout");
  }
  ProgressBar bar("integrating", a.quiet);
  ProgressFn progress = [&](double frac) {
    bar.Update(frac);
    return true;
  };
  NetShotResult r;
  try {
    r = SimulateNet(cfg, progress);
  } catch (const ConfigError& e) {
    std::cerr << "netcatch net: config error: " << e.what() << "\n";
    return 2;
  }
  bar.Done();
  if (!WriteStaged("net", out, [&](const std::string& dir) { WriteNetShot(dir, cfg, ToYaml(cfg), r); })) return 2;
  if (!a.quiet) {
    std::printf("  net: %d nodes, %d threads, %.4f kg; method %s\n", r.model.num_nodes, r.model.num_threads(),
                r.model.total_mass(), r.stats.method.c_str());
    std::printf("  status: %s at t = %.4f s%s%s\n", r.status.name().c_str(), r.status.t_reached,
                r.status.message.empty() ? "" : " — ", r.status.message.c_str());
    std::printf("  wall %.3f s; %ld steps, %ld RHS evals, %ld Jacobian evals\n", r.wall_seconds, r.stats.steps,
                r.stats.rhs_evals, r.stats.jac_evals);
    PrintOpeningReport(r, cfg.launch);
    PrintAimReport(r, cfg.launch);
    std::printf("  outputs: %s/{config.resolved.yaml, corners.csv%s, stats.json}\n", out.c_str(),
                cfg.output.nodes ? ", nodes.npz" : "");
  }
  return r.status.ok() ? 0 : 3;
}

}  // namespace netcatch::apps
