// `netcatch shoot`: a net shot at a rigid target (full net + FCL contact + target motion) with the
// capture verdict. Outputs: those of `netcatch net` plus target.csv, contacts.csv, verdict.json,
// shot.png. `netcatch shoot map`: capture maps (net/shoot_map.h).
#include <cmath>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include <fstream>

#include "aim_report.h"
#include "cli_util.h"
#include "commands.h"
#include "netcatch/core/config.h"
#include "netcatch/net/aim.h"
#include "netcatch/net/shoot.h"
#include "netcatch/net/shoot_map.h"
#include "netcatch/net/warnings.h"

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
  if (!GuardShotCost("shoot", cfg, a.quiet)) return 2;  // the net's part of the shot (net/shot_cost.h)
  // The net centre's free flight: the aiming report, --aim (net/aim.h) and the reach warning.
  NetShotResult free_flight;
  try {
    free_flight = SimulateNet(static_cast<const NetShotConfig&>(cfg));
  } catch (const ConfigError& e) {
    std::cerr << "netcatch shoot: config error: " << e.what() << "\n";
    return 2;
  }
  std::string aim_line;
  if (a.aim_given) {
    const CentrePath path = NetCentrePath(free_flight, cfg.launch);
    const CentreAtRange c = CentrePathAt(path, cfg.launch, a.aim);
    if (!(a.aim > 0) || !c.reached) {
      char why[200];
      std::snprintf(why, sizeof why, "is beyond the net's reach: expected a range (m along the gun axis) its centre reaches, %.3f to %.3f m within duration = %g s",
                    path.range.empty() ? 0.0 : path.range.front(), path.reach, cfg.duration);
      std::cerr << "netcatch shoot: config error: "
                << ConfigError("--aim", FormatValue(a.aim), a.aim > 0 ? why : "expected a range > 0 (m along the gun axis)")
                       .what()
                << " (nothing written)\n";
      return 2;
    }
    const Eigen::Vector3d v(cfg.target.velocity[0], cfg.target.velocity[1], cfg.target.velocity[2]);
    const Eigen::Vector3d acc(cfg.target.acceleration[0], cfg.target.acceleration[1], cfg.target.acceleration[2]);
    const Eigen::Vector3d p0 = TargetStartFor(c.p_W, c.t, v, acc);
    cfg.target.position = {p0.x(), p0.y(), p0.z()};
    char line[300];
    std::snprintf(line, sizeof line,
                  "  --aim %g m: the net's centre gets there at %.4f s at (%.4f, %.4f, %.4f) m (drop %.4f m); "
                  "target.position = [%.6g, %.6g, %.6g] (the target is there at %.4f s)\n",
                  a.aim, c.t, c.p_W.x(), c.p_W.y(), c.p_W.z(), c.drop(), p0.x(), p0.y(), p0.z(), c.t);
    aim_line = line;
  }
  const std::string out = a.out.empty() ? (fs::path("out") / fs::path(path).stem()).string() : a.out;
  if (!CheckOutFolder("shoot", out)) return 2;
  PrintWarnings("shoot", ShootConfigWarnings(cfg, NetCentrePath(free_flight, cfg.launch)));
  if (!a.quiet) {
    std::cout << "netcatch shoot: " << path << "\n";
    PrintDiffFromDefaults(cfg);
    std::cout << aim_line;
    PrintAimReport(free_flight, cfg.launch);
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
  if (r.pierced_queries > 0) {
    char which[160], detail[200];
    std::snprintf(which, sizeof which,
                  "a thread or node of the net reached the target's surface in %ld contact queries", r.pierced_queries);
    std::snprintf(detail, sizeof detail,
                  "deepest penetration %.2f mm; a thread's contact radius, net.thread_radius + contact.thickness, "
                  "is %.2f mm",
                  1e3 * r.max_penetration, 1e3 * (cfg.net.thread_radius + cfg.contact.thickness));
    PrintWarnings("shoot", {PierceWarning(which, detail, false, cfg.contact.frequency)});
  }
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
      std::printf(" — first contact at %.4f s, in contact %.3f s, held %s, enclosure depth %.3f m (the target's "
                  "centre inside the net's outline seen along the approach by this much; need >= %.3f)",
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

int RunShootMapCommand(const ShootMapArgs& a) {
  const std::string path =
      a.config.empty() ? (fs::path(DataDir()) / "scenarios" / "shoot_default.yaml").string() : a.config;
  ShootConfig cfg;
  TriangleMesh mesh;
  MapParams p;
  try {
    cfg = LoadConfig<ShootConfig>(path, a.overrides);
    mesh = LoadTargetMesh(cfg.target.mesh);
    p.range = ParseGridAxis("--range", a.range, true);
    p.offset = ParseGridAxis("--offset", a.offset);
    p.height = ParseGridAxis("--height", a.height);
    p.perturb = a.perturb;
    p.jitter = a.jitter;
    p.jobs = a.jobs;
  } catch (const ConfigError& e) {
    std::cerr << "netcatch shoot map: config error: " << e.what() << " (nothing written)\n";
    return 2;
  }
  const std::string out =
      a.out.empty() ? (fs::path("out") / (fs::path(path).stem().string() + "_map")).string() : a.out;
  if (!GuardShotCost("shoot map", cfg, a.quiet)) return 2;  // one point's shot (net/shot_cost.h)
  if (!CheckOutFolder("shoot map", out)) return 2;
  PrintWarnings("shoot map", NetConfigWarnings(cfg));
  if (!a.quiet) {
    std::cout << "netcatch shoot map: " << path << "\n";
    PrintDiffFromDefaults(cfg);
  }
  ProgressBar bar("shooting", a.quiet);
  MapResult r;
  try {
    r = ShootMap(cfg, mesh, p, [&](double f) {
      bar.Update(f);
      return true;
    });
  } catch (const ConfigError& e) {
    bar.Done();
    std::cerr << "netcatch shoot map: config error: " << e.what() << " (nothing written)\n";
    return 2;
  }
  bar.Done();
  {
    // As netcatch shoot warns for one shot: points whose shot had a thread through the target.
    int pierced = 0;
    double deepest = 0;
    for (const MapCell& c : r.cells) {
      pierced += c.pierced_queries > 0;
      deepest = std::max(deepest, c.max_penetration);
    }
    if (pierced > 0) {
      char which[160], detail[120];
      std::snprintf(which, sizeof which,
                    "%d of %zu points' shots had a thread or node reach the target's surface", pierced, r.cells.size());
      std::snprintf(detail, sizeof detail, "deepest %.2f mm; map.csv pierced_queries", 1e3 * deepest);
      PrintWarnings("shoot map", {PierceWarning(which, detail, true, cfg.contact.frequency)});
    }
  }
  bool plotted = false;
  if (!WriteStaged("shoot map", out, [&](const std::string& dir) {
        WriteShootMap(dir, cfg, ToYaml(cfg), p, r);
        if (!a.no_plots) plotted = RunPlotScript("plot_map.py", dir, "map_*.png", true);
      }))
    return 2;
  if (!a.quiet) {
    const std::string twins = p.perturb > 0 ? " x (1 + " + std::to_string(p.perturb) + " twins)" : "";
    std::printf("  grid: %zu ranges x %d offsets x %d heights = %zu points%s; %ld shots, each to its verdict\n",
                r.ranges.size(), p.offset.n, p.height.n, r.cells.size(), twins.c_str(), r.shots);
    std::printf("  %8s %9s %10s %9s %8s %7s %7s %6s %10s %12s\n", "range_m", "arrive_s", "lateral_m", "drop_m",
                "captured", "grazed", "missed", "flips", "radius_m", "uncaught_m");
    for (const MapRange& m : r.ranges) {
      char radius[32], uncaught[32];
      if (!m.any_within) std::snprintf(radius, sizeof radius, "none");
      else std::snprintf(radius, sizeof radius, "%s%.3f", m.radius_is_lower_bound ? ">=" : "", m.captured_radius);
      if (m.nearest_uncaptured < 0) std::snprintf(uncaught, sizeof uncaught, "-");
      else std::snprintf(uncaught, sizeof uncaught, "%.3f", m.nearest_uncaptured);
      std::printf("  %8.2f %9.4f %10.4f %9.4f %8d %7d %7d %6d %10s %12s\n", m.range, m.aim.t, m.aim.lateral(),
                  m.aim.drop(), m.captured, m.grazed, m.missed, m.flips, radius, uncaught);
    }
    std::printf("  (captured radius: every grid point within it of the aim point is captured; uncaught: the "
                "nearest point that is not)\n");
    const double one = r.free_flight_cpu_seconds;
    std::printf("  wall %.2f s with %d jobs (load %.2f); CPU %.2f s, %.3f s per shot; one free shot %.3f s CPU: the "
                "map cost %.0fx one free shot\n",
                r.wall_seconds, p.jobs, LoadAverages()[0], r.cpu_seconds,
                r.shots > 0 ? r.cpu_seconds / r.shots : 0.0, one, one > 0 ? r.cpu_seconds / one : 0.0);
    std::printf("  outputs: %s/{config.resolved.yaml, map.csv, ranges.csv, map.json, timing.json%s}\n", out.c_str(),
                plotted ? ", map_<range>m.png" : "");
    if (!a.no_plots && !plotted)
      std::printf("  pictures: none (python3 with numpy + matplotlib not available or apps/plot_map.py failed)\n");
  }
  return 0;
}

}  // namespace netcatch::apps
