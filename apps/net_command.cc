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
  // Size guard (issue 13, net/shot_cost.h): the estimate and, under --quiet, the limit.
  if (!GuardShotCost("net", cfg, a.quiet)) return 2;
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
