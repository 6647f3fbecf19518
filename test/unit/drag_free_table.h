// The default table's build config with the drag-free net, for the tests of the envelope table's
// mechanics (envelope_table_test.cc, envelope_pieces_test.cc).
#pragma once

#include "netcatch/core/config.h"
#include "netcatch/net/envelope_table.h"
#include "netcatch/net/net_shot.h"

namespace netcatch::test {

/// data/scenarios/envelope_default.yaml with the drag-free net (net_drag_free.yaml: the default until
/// 2026-12-25, no wind axis). Those tests are of the table's mechanics (decoding, interpolation,
/// hashing, the rim and sheet), not of the default net; their figures (the recoiled rim) were measured
/// on this net, and it builds 3x fewer nodes at ~1/3 of the air net's cost per shot.
inline EnvelopeBuildConfig DragFreeTableConfig() {
  EnvelopeBuildConfig cfg = LoadConfig<EnvelopeBuildConfig>(DataDir() + "/scenarios/envelope_default.yaml", {});
  const NetShotConfig d = LoadConfig<NetShotConfig>(DataDir() + "/scenarios/net_drag_free.yaml", {});
  cfg.net = d.net;
  cfg.launch.spread_angle_deg = d.launch.spread_angle_deg;
  cfg.solver.damping = d.solver.damping;
  cfg.table.wind_x = {0.0};
  cfg.table.capture_fraction = 0.5;  // the drag-free net's calibration (2026-12-24)
  return cfg;
}

}  // namespace netcatch::test
