// `netcatch shoot`: a net shot at a rigid target (full net + FCL contact + target motion) with the
// capture verdict. Outputs: those of `netcatch net` plus target.csv, contacts.csv, verdict.json.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "cli_util.h"
#include "commands.h"
#include "netcatch/core/config.h"
#include "netcatch/net/shoot.h"

namespace netcatch::apps {
namespace fs = std::filesystem;

int RunShootCommand(const ShootCommandArgs& a) {
  const std::string path =
      a.config.empty() ? (fs::path(DataDir()) / "scenarios" / "shoot_default.yaml").string() : a.config;
  ShootConfig cfg;
  TriangleMesh mesh;
  try {
    std::vector<std::string> overrides = a.overrides;
    if (a.full_window) overrides.push_back("capture.stop_at_verdict=false");
    cfg = LoadConfig<ShootConfig>(path, overrides);
    mesh = LoadTargetMesh(cfg.target.mesh);
  } catch (const ConfigError& e) {
    std::cerr << "netcatch shoot: config error: " << e.what() << "\n";
    return 2;
  }
  const std::string out = a.out.empty() ? (fs::path("out") / fs::path(path).stem()).string() : a.out;
  if (!CheckOutFolder("shoot", out)) return 2;
  if (!a.quiet) {
    std::cout << "netcatch shoot: " << path << "\n";
    PrintDiffFromDefaults(cfg);
  }
  ProgressBar bar("integrating", a.quiet);
  ShotResult r;
  try {
    r = SimulateShot(cfg, mesh, [&](double f) {
      bar.Update(f);
      return true;
    });
  } catch (const ConfigError& e) {
    std::cerr << "netcatch shoot: config error: " << e.what() << "\n";
    return 2;
  }
  bar.Done();
  // The picture is drawn into the staged folder, so it appears with the rest or not at all.
  bool plotted = false;
  if (!WriteStaged("shoot", out, [&](const std::string& dir) {
        WriteShot(dir, cfg, ToYaml(cfg), r);
        if (!a.no_plots && cfg.output.nodes) plotted = RunPlotScript("plot_net.py", dir, "shot.png", true);
      }))
    return 2;
  if (!a.quiet) {
    const NetShotResult& n = r.net;
    const CaptureVerdict& v = r.verdict;
    std::printf("  net: %d nodes, %.4f kg; target %s, %.2f kg; method %s\n", n.model.num_nodes, n.model.total_mass(),
                cfg.target.motion.c_str(), cfg.target.mass, n.stats.method.c_str());
    std::printf("  status: %s at t = %.4f s%s%s\n", n.status.name().c_str(), n.status.t_reached,
                n.status.message.empty() ? "" : " — ", n.status.message.c_str());
    std::printf("  wall %.3f s (contact %.3f s in %ld queries; %ld steps culled); %ld steps\n", n.wall_seconds,
                r.contact_seconds, r.contact_queries, r.contact_skipped, n.stats.steps);
    std::printf("  verdict: %s", OutcomeName(v.outcome));
    if (v.first_contact_time >= 0)
      std::printf(" — first contact at %.4f s, in contact %.3f s, held %s, enclosure depth %.3f m (need %.3f)",
                  v.first_contact_time, v.contact_time, v.contact_held ? "yes" : "no", v.enclosure_depth,
                  cfg.capture.enclosure_margin);
    std::printf("\n  window: %s\n", cfg.capture.stop_at_verdict
                                          ? "ends at the verdict (without contact: once none is possible before `duration`); --full-window runs the whole duration"
                                          : "the whole duration (capture.stop_at_verdict: false)");
    std::printf("  outputs: %s/{config.resolved.yaml, corners.csv, target.csv, contacts.csv, verdict.json, stats.json%s%s}\n",
                out.c_str(), cfg.output.nodes ? ", nodes.npz" : "", plotted ? ", shot.png" : "");
    if (!a.no_plots && !plotted)
      std::printf("  picture: none (%s)\n", cfg.output.nodes ? "python3 with numpy + matplotlib not available or "
                                                               "apps/plot_net.py failed"
                                                             : "output.nodes is false");
  }
  return r.net.status.ok() ? 0 : 3;
}

}  // namespace netcatch::apps
