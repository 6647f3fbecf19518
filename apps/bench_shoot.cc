// `netcatch bench shoot`: the cost of contact. The default shot (data/scenarios/shoot_default.yaml)
// at a target placed so that the net misses it by far (culled: the free-flight cost), passes it
// closely (broad phase passes, no touch), grazes it with an edge, or captures it at its centre;
// each against the same net flying without a target (SimulateNet). Median of repeated runs;
// goal (issue 3): a shot with contact within 1.5x the wall time of the shot without a target.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include "commands.h"
#include "netcatch/core/config.h"
#include "netcatch/core/output.h"
#include "netcatch/net/shoot.h"

namespace netcatch::apps {

int RunBenchShoot(const BenchShootArgs& a) {
  ShootConfig base;
  TriangleMesh mesh;
  try {
    base = LoadConfig<ShootConfig>(DataDir() + "/scenarios/shoot_default.yaml", {});
    mesh = LoadTargetMesh(base.target.mesh);
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "netcatch bench shoot: config error: %s\n", e.what());
    return 2;
  }
  base.output.nodes = false;
  const int reps = a.quick ? 1 : 5;
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  auto time_net = [&] {
    std::vector<double> w;
    for (int r = 0; r < reps; ++r) w.push_back(SimulateNet(base).wall_seconds);
    return median(w);
  };
  const double free_flight = time_net();
  std::printf("net without a target (1 s of flight): %.4f s (median of %d)\n", free_flight, reps);
  struct Case {
    const char* name;
    Vec3d position;
  };
  const Case cases[] = {{"far (culled)", {8.0, 40.0, -0.75}},
                        {"near miss", {8.0, 1.2, -0.75}},
                        {"edge graze", {8.0, 0.65, -0.2}},
                        {"centre capture", {8.0, 0.05, -0.75}}};
  nlohmann::json out;
  out["free_flight_s"] = free_flight;
  out["repetitions"] = reps;
  nlohmann::json rows = nlohmann::json::array();
  for (const bool stop : {false, true}) {
    for (const Case& c : cases) {
      ShootConfig cfg = base;
      cfg.target.position = c.position;
      cfg.capture.stop_at_verdict = stop;
      std::vector<double> w, wc;
      ShotResult r;
      for (int k = 0; k < reps; ++k) {
        r = SimulateShot(cfg, mesh);
        w.push_back(r.net.wall_seconds);
        wc.push_back(r.contact_seconds);
      }
      const double wall = median(w), contact = median(wc);
      std::printf("%-15s %-16s wall %.4f s = %5.2fx free flight (contact query %.4f s, %ld queries, %ld culled); %s\n",
                  c.name, stop ? "(stop at verdict)" : "(1 s window)", wall, wall / free_flight, contact,
                  r.contact_queries, r.contact_skipped, OutcomeName(r.verdict.outcome));
      rows.push_back({{"case", c.name}, {"stop_at_verdict", stop}, {"wall_s", wall}, {"ratio", wall / free_flight},
                      {"contact_s", contact}, {"queries", r.contact_queries}, {"outcome", OutcomeName(r.verdict.outcome)}});
    }
  }
  out["cases"] = rows;
  if (!a.json.empty()) WriteJson(a.json, out);
  return 0;
}

}  // namespace netcatch::apps
