// The envelope build and validation in pieces (issue 12, deliverable 5): netcatch.envelope_build /
// envelope_validate shoot the grid nodes and the validation draws on Dask workers and put the
// results together in the client. These tests run the same C++ pieces the bindings call
// (EnvelopeTable::BuildNode / Assemble; PrepareValidation / ShootValidationDraw / ScoreValidation)
// the way the engine does -- out of order, each from its own copy, the outcomes carried back into
// a result prepared apart -- so that they run in the sanitizer tree (label unit; the Python tests
// do not run there), and check:
//   - the pieces give the bytes of EnvelopeTable::Build and the rows of ValidateEnvelope (state
//     carried from one piece to the next, or an order dependence, shows as a difference);
//   - a node's data is its own launch's shot, computed here independently (SimulateNet at the
//     conditions this test decodes from the row-major index), and Assemble puts it where the
//     table's lookups find it (the track and t_open / t_close at the node's conditions);
//   - Assemble and BuildNode refuse a wrong node count, wrong sizes, a node outside the grid.
// Cost: 10 net shots of the grid, 4 for the validation's table and 8 truth shots (2 draws and their
// twins), all on the drag-free net: ~2 s release, ~15 s under ASan.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "netcatch/core/config.h"
#include "netcatch/net/envelope_table.h"
#include "netcatch/net/envelope_validation.h"
#include "netcatch/net/net_shot.h"
#include "netcatch/net/shoot.h"
#include "drag_free_table.h"
#include "scratch.h"

namespace netcatch {
namespace {

std::string Slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

using test::DragFreeTableConfig;  // drag_free_table.h

// Two axes of two values: a decoding that swaps the axes or runs the first axis fastest puts
// nodes 1 and 2 in each other's place.
EnvelopeBuildConfig TinySpec() {
  EnvelopeBuildConfig cfg = DragFreeTableConfig();
  cfg.table.shooter_vx = {0.0, 4.0};
  cfg.table.shooter_vy = {0.0};
  cfg.table.shooter_vz = {-2.0, 2.0};
  cfg.table.wind_x = {0.0};
  return cfg;
}

TEST(EnvelopePieces, NodesShotApartAndAssembledAreTheBuild) {
  const EnvelopeBuildConfig cfg = TinySpec();
  ASSERT_EQ(EnvelopeTable::NumNodes(cfg), 4);
  // Shot out of order, each on its own (as on workers), assembled in node order.
  std::vector<EnvelopeTable::Node> nodes(4);
  for (int i : {2, 0, 3, 1}) nodes[i] = EnvelopeTable::BuildNode(cfg, i);
  const EnvelopeTable pieces = EnvelopeTable::Assemble(cfg, nodes);
  const auto pa = test::ScratchPath("pieces_a.json"), pb = test::ScratchPath("pieces_b.json");
  const EnvelopeTable built = EnvelopeTable::Build(cfg);
  pieces.Write(pa.string());
  built.Write(pb.string());
  EXPECT_TRUE(Slurp(pa) == Slurp(pb)) << "BuildNode + Assemble out of order differ from Build";
  EXPECT_FALSE(Slurp(pa).empty());
  // What the file does not hold (the planes Assemble derives) decides the same: the time-of-flight
  // and static tests along a line through the net's path, between the nodes.
  int fired = 0;
  for (double x = 1.0; x < 12.0; x += 0.25) {
    const LaunchConditions c{1.3, 0.0, 0.4, 0.0, pieces.axes()[4][0]};
    const Eigen::Vector3d p(x, 0.1, -0.2), v(-1.0, 0.3, 0.2);
    const double tof = pieces.CaptureTimeOfFlight(c, p, v);
    EXPECT_EQ(tof, built.CaptureTimeOfFlight(c, p, v)) << x;
    EXPECT_EQ(pieces.CapturableStatic(c, p), built.CapturableStatic(c, p)) << x;
    fired += tof >= 0;
  }
  EXPECT_GT(fired, 0);  // the line meets the envelope: the comparison above saw fires

  // Node i, decoded here (row-major, last axis fastest: vx is the slow axis, vz the fast one), is
  // the shot at its own conditions; and the assembled table returns it at those conditions.
  const auto& axes = pieces.axes();
  for (int i = 0; i < 4; ++i) {
    const LaunchConditions c{cfg.table.shooter_vx[i / 2], 0.0, cfg.table.shooter_vz[i % 2], 0.0, axes[4][0]};
    NetShotConfig shot = cfg;
    shot.launch = TableLaunch(cfg, c);
    shot.net.wind = {c.wind_x, 0.0, 0.0};
    shot.output.nodes = false;
    const NetShotResult r = SimulateNet(shot);
    ASSERT_TRUE(r.status.ok()) << r.status.message;
    const CornerTrack own = CornerTrackFromShot(r, shot.launch);
    ASSERT_EQ(nodes[i].corners.size(), own.c.size() * 12) << "node " << i;
    const CornerTrack looked_up = pieces.TrackAt(c);
    ASSERT_EQ(looked_up.c.size(), own.c.size());
    double worst_shot = 0, worst_table = 0;
    for (std::size_t k = 0; k < own.c.size(); ++k)
      for (int q = 0; q < 4; ++q)
        for (int d = 0; d < 3; ++d) {
          worst_shot = std::max(worst_shot, std::abs(nodes[i].corners[k * 12 + 3 * q + d] - own.c[k][q][d]));
          worst_table = std::max(worst_table, std::abs(looked_up.c[k][q][d] - own.c[k][q][d]));
        }
    EXPECT_EQ(worst_shot, 0.0) << "node " << i << " is not the shot at its own conditions";
    // At a node the multilinear weights are 1 and 0: the node's own numbers, to rounding.
    EXPECT_LT(worst_table, 1e-12) << "the table's track at node " << i << "'s conditions is another node's";
    const auto [t_open, t_close] = pieces.OpenCloseAt(c);
    EXPECT_NEAR(t_open, nodes[i].t_open, 1e-12) << "node " << i;
    EXPECT_NEAR(t_close, nodes[i].t_close, 1e-12) << "node " << i;
    EXPECT_LT(nodes[i].t_open, nodes[i].t_close) << "node " << i;
  }
  // The two off-diagonal nodes are different shots (else the checks above could not tell them apart).
  EXPECT_NE(nodes[1].corners, nodes[2].corners);

  // Refusals: a missing node, a node of the wrong size, a node outside the grid.
  std::vector<EnvelopeTable::Node> three(nodes.begin(), nodes.begin() + 3);
  EXPECT_THROW(EnvelopeTable::Assemble(cfg, three), std::invalid_argument);
  std::vector<EnvelopeTable::Node> cut = nodes;
  cut[3].corners.pop_back();
  EXPECT_THROW(EnvelopeTable::Assemble(cfg, cut), std::invalid_argument);
  EXPECT_THROW(EnvelopeTable::BuildNode(cfg, 4), std::out_of_range);
  EXPECT_THROW(EnvelopeTable::BuildNode(cfg, -1), std::out_of_range);
  std::filesystem::remove(pa);
  std::filesystem::remove(pb);
}

// What ShootValidationDraw fills (envelope_validation.h), copied from a worker's draw into the
// client's prepared one (the bindings' SetOutcome carries the same fields).
void CopyOutcome(const ValidationDraw& from, ValidationDraw& to) {
  to.status = from.status;
  to.truth = from.truth;
  to.first_contact_time = from.first_contact_time;
  to.has_twin = from.has_twin;
  to.twin_status = from.twin_status;
  to.twin_truth = from.twin_truth;
  to.fire_static = from.fire_static;
  to.tof = from.tof;
  to.tof_table = from.tof_table;
  to.rim = from.rim;
  to.late_cross_time = from.late_cross_time;
  to.late_gauge = from.late_gauge;
  to.max_penetration = from.max_penetration;
  to.pierced_queries = from.pierced_queries;
  to.sheet = from.sheet;
  to.rim_cross = from.rim_cross;
  to.t_open = from.t_open;
  to.t_close = from.t_close;
}

TEST(EnvelopePieces, DrawsShotApartAndScoredAreTheValidation) {
  ValidationConfig cfg = LoadConfig<ValidationConfig>(DataDir() + "/scenarios/envelope_validate.yaml", {});
  // The boundary draw (most draws meet the net: the contact code runs too), with its twins.
  cfg.validation.distribution = "boundary";
  cfg.validation.draws = 2;
  cfg.validation.twin = true;
  cfg.validation.twin_step_factor = 1.0;  // the twin at the same step: half the cost of the default's
  cfg.validation.jobs = 2;  // the whole path's threads, in the sanitizer tree too
  // The tiny drag-free table of the test above (4 nodes), not the shipped default: the truth shots
  // fly the table's net, and what this test checks (the pieces give the whole run's bytes) does not
  // depend on the net. On the default net in air its 8 truth shots cost 277 s under ASan (stop 29's
  // slow fresh clone). The default net's validation path (air drag, the split stage, contact, twins)
  // still runs under the sanitizers: EnvelopeValidation.SummaryCarriesSkillNoSkillRulesAndTheTruthFloor
  // (envelope_validation_test.sanitize, 6 draws with twins on data/envelope/default.json).
  const EnvelopeTable table = EnvelopeTable::Build(TinySpec());
  ValidationResult whole = ValidateEnvelope(cfg, table);

  // The client prepares; a "worker" prepares its own copy from the same config and seed, shoots the
  // draws in reverse order, each from a copy; the client scores the carried outcomes.
  ValidationResult client = PrepareValidation(cfg, table);
  const ValidationResult worker = PrepareValidation(cfg, table);
  const TriangleMesh mesh = LoadTargetMesh(cfg.target_mesh, "target_mesh");
  ASSERT_EQ(client.draws.size(), 2u);
  ASSERT_EQ(worker.draws.size(), 2u);
  for (int i = 1; i >= 0; --i) {
    ValidationDraw d = worker.draws[i];
    ShootValidationDraw(cfg, table, mesh, worker, d);
    CopyOutcome(d, client.draws[i]);
  }
  ScoreValidation(cfg, table, client);

  for (int i = 0; i < 2; ++i) {
    std::printf("[ pieces ] draw %d: truth %d, first contact %.4f s, twin truth %d (0 missed, 1 grazed, 2 captured)\n", i,
                static_cast<int>(client.draws[i].truth), client.draws[i].first_contact_time,
                static_cast<int>(client.draws[i].twin_truth));
    EXPECT_EQ(client.draws[i].status, "complete") << i;
    EXPECT_TRUE(client.draws[i].has_twin) << i;
    EXPECT_EQ(client.draws[i].tof.size(), client.fractions.size()) << i;
  }
  EXPECT_EQ(client.truth_captured + client.truth_grazed + client.truth_missed, 2);
  // Seed 1's first two boundary draws: a miss and one that meets the net (the contact code ran).
  EXPECT_TRUE(client.draws[0].first_contact_time > 0 || client.draws[1].first_contact_time > 0);
  // The files `envelope validate --out` writes, but the wall time: the same bytes.
  whole.wall_seconds = client.wall_seconds = 0.0;
  const auto da = test::ScratchPath("validate_whole"), db = test::ScratchPath("validate_pieces");
  for (const auto& d : {da, db}) std::filesystem::create_directories(d);
  WriteValidationFiles(da.string(), cfg, table, whole);
  WriteValidationFiles(db.string(), cfg, table, client);
  for (const char* f : {"draws.csv", "summary.json", "corners_S.csv", "config.resolved.yaml"}) {
    EXPECT_FALSE(Slurp(da / f).empty()) << f;
    EXPECT_TRUE(Slurp(da / f) == Slurp(db / f)) << f << " differs between ValidateEnvelope and its pieces";
  }
  std::filesystem::remove_all(da);
  std::filesystem::remove_all(db);
}

}  // namespace
}  // namespace netcatch
