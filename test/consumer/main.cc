// A tiny program built against an installed netcatch: one small explicit net shot, checked.
#include <cmath>
#include <cstdio>

#include "netcatch/net/net_shot.h"

int main() {
  netcatch::NetShotConfig cfg;
  cfg.net.nodes_per_side = 5;
  cfg.duration = 0.01;
  cfg.solver.method = "explicit";
  cfg.output.nodes = false;
  cfg.Validate();

  const netcatch::NetShotResult r = netcatch::SimulateNet(cfg);
  if (!r.status.ok()) {
    std::fprintf(stderr, "netcatch_consumer: status %s: %s\n", r.status.name().c_str(), r.status.message.c_str());
    return 1;
  }
  const int expected_nodes = 5 * 5 + 4;
  if (r.model.num_nodes != expected_nodes || r.trajectory.t.size() != 11) {
    std::fprintf(stderr, "netcatch_consumer: %d nodes, %zu outputs (expected %d, 11)\n", r.model.num_nodes,
                 r.trajectory.t.size(), expected_nodes);
    return 1;
  }
  const auto c = netcatch::CornerRow(r, r.trajectory.t.size() - 1);
  for (double x : c) {
    if (!std::isfinite(x)) {
      std::fprintf(stderr, "netcatch_consumer: non-finite corner position\n");
      return 1;
    }
  }
  std::printf("netcatch_consumer: %d nodes, status %s at t = %.3f s, corner 0 at (%.4f, %.4f, %.4f) m\n",
              r.model.num_nodes, r.status.name().c_str(), r.status.t_reached, c[0], c[1], c[2]);
  return 0;
}
