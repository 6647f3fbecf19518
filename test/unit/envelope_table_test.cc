// Envelope lookup tables (envelope_table.h): exact at the grid nodes (against EnvelopeModel built
// from the node's own full-net shot), multilinear between them, the 26-DOP contains the exact
// hull, byte-reproducible builds (including the shipped data/envelope/default.json), and tables
// built for other net parameters are refused with the differing key named.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>

#include <nlohmann/json.hpp>

#include "netcatch/core/config.h"
#include "netcatch/net/envelope_table.h"
#include "netcatch/net/net_shot.h"
#include "scratch.h"

namespace netcatch {
namespace {

using Eigen::Vector3d;

EnvelopeBuildConfig SmallSpec() {
  EnvelopeBuildConfig cfg = LoadConfig<EnvelopeBuildConfig>(DataDir() + "/scenarios/envelope_default.yaml", {});
  cfg.table.shooter_vx = {0.0, 4.0};
  cfg.table.shooter_vy = {0.0};
  cfg.table.shooter_vz = {-2.0, 2.0};
  return cfg;
}

const EnvelopeTable& Small() {
  static const EnvelopeTable t = EnvelopeTable::Build(SmallSpec());
  return t;
}

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The node's own shot, independently: SimulateNet at the node's launch.
CornerTrack NodeTrack(const EnvelopeBuildConfig& cfg, const LaunchConditions& c) {
  NetShotConfig shot = cfg;
  shot.launch = TableLaunch(cfg, c);
  const NetShotResult r = SimulateNet(shot);
  return CornerTrackFromShot(r, shot.launch);
}

TEST(EnvelopeTable, ExactAtNodesAgainstEnvelopeModel) {
  const EnvelopeTable& t = Small();
  ASSERT_EQ(t.num_nodes(), 4);
  const LaunchConditions c{4.0, 0.0, -2.0, 0.0};
  const CornerTrack ref = NodeTrack(SmallSpec(), c);
  const CornerTrack got = t.TrackAt(c);
  ASSERT_EQ(got.t.size(), ref.t.size());
  for (std::size_t k = 0; k < ref.t.size(); ++k)
    for (int i = 0; i < 4; ++i) EXPECT_EQ((got.c[k][i] - ref.c[k][i]).norm(), 0.0) << k << " " << i;
  // Decisions against the exact-hull EnvelopeModel of the same track.
  EnvelopeParams ep;
  ep.open_fraction = SmallSpec().table.open_fraction;
  ep.hull_samples = static_cast<int>(ref.t.size());  // every sample: the same point set as the DOP
  const EnvelopeModel model(ref, ep);
  const auto oc = t.OpenCloseAt(c);
  EXPECT_DOUBLE_EQ(oc.first, model.t_open());
  EXPECT_DOUBLE_EQ(oc.second, model.t_close());
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> ux(0.5, 16.0), uy(-2.0, 2.0), uv(-6.0, 6.0);
  int tof_agree = 0, tof_n = 0, in_hull = 0, in_hull_and_dop = 0, static_consistent = 0;
  for (int s = 0; s < 4000; ++s) {
    const Vector3d p(ux(rng), uy(rng), uy(rng)), v(uv(rng), uv(rng), uv(rng));
    const double a = model.CaptureTimeOfFlight(p, v), b = t.CaptureTimeOfFlight(c, p, v, 1.0);
    ++tof_n;
    tof_agree += (a >= 0) == (b >= 0) && (a < 0 || std::abs(a - b) < 1e-9);
    // The 26-DOPs contain the exact hulls, and the static test is "in A's DOP and not in B's".
    if (model.A().Contains(p)) {
      ++in_hull;
      in_hull_and_dop += t.InsideA(c, p);
    }
    if (model.B().Contains(p)) in_hull_and_dop += t.InsideB(c, p) ? 0 : -1000000;
    static_consistent += t.CapturableStatic(c, p) == (t.InsideA(c, p) && !t.InsideB(c, p));
  }
  EXPECT_EQ(tof_agree, tof_n);
  EXPECT_GT(in_hull, 100);
  EXPECT_EQ(in_hull_and_dop, in_hull);
  EXPECT_EQ(static_consistent, tof_n);
}

TEST(EnvelopeTable, MultilinearBetweenNodes) {
  const EnvelopeTable& t = Small();
  const CornerTrack a = t.TrackAt({0.0, 0.0, -2.0, 0.0}), b = t.TrackAt({4.0, 0.0, -2.0, 0.0});
  const CornerTrack c = t.TrackAt({4.0, 0.0, 2.0, 0.0}), d = t.TrackAt({0.0, 0.0, 2.0, 0.0});
  const CornerTrack mid = t.TrackAt({1.0, 0.0, 1.0, 0.0});  // 1/4 along vx, 3/4 along vz
  for (std::size_t k = 0; k < mid.t.size(); k += 7)
    for (int i = 0; i < 4; ++i) {
      const Vector3d want = 0.75 * 0.25 * a.c[k][i] + 0.25 * 0.25 * b.c[k][i] + 0.25 * 0.75 * c.c[k][i] +
                            0.75 * 0.75 * d.c[k][i];
      EXPECT_LT((mid.c[k][i] - want).norm(), 1e-12);
    }
  // Outside the grid the query is clamped and says so.
  EXPECT_TRUE(t.InGrid({2.0, 0.0, 0.0, 0.0}));
  EXPECT_FALSE(t.InGrid({9.0, 0.0, 0.0, 0.0}));
  const CornerTrack clamped = t.TrackAt({9.0, 0.0, -2.0, 0.0});
  EXPECT_EQ((clamped.c[50][2] - b.c[50][2]).norm(), 0.0);
}

TEST(EnvelopeTable, BuildsAreByteReproducibleAndShippedTableIsCurrent) {
  const std::string p1 = test::ScratchPath("table_a.json").string(), p2 = test::ScratchPath("table_b.json").string();
  Small().Write(p1);
  EnvelopeTable::Build(SmallSpec()).Write(p2);
  EXPECT_EQ(Slurp(p1), Slurp(p2));
  // The shipped table is what its config builds today (rebuild: netcatch envelope build).
  const EnvelopeBuildConfig shipped =
      LoadConfig<EnvelopeBuildConfig>(DataDir() + "/scenarios/envelope_default.yaml", {});
  const std::string p3 = test::ScratchPath("table_default.json").string();
  EnvelopeTable::Build(shipped).Write(p3);
  EXPECT_TRUE(Slurp(p3) == Slurp(DataDir() + "/envelope/default.json"))
      << "data/envelope/default.json is stale: run `netcatch envelope build`";
  // Round trip through the file: the same decisions.
  const EnvelopeBuildConfig spec = SmallSpec();
  const EnvelopeTable back = EnvelopeTable::Load(p1, &spec);
  EXPECT_EQ(back.hash(), Small().hash());
  const LaunchConditions c{1.3, 0.0, 0.4, 0.0};
  for (double x = 2; x < 12; x += 0.37) {
    const Vector3d p(x, 0.1, -0.2), v(-1.0, 0.5, 0.2);
    EXPECT_EQ(back.CapturableStatic(c, p), Small().CapturableStatic(c, p));
    EXPECT_EQ(back.CaptureTimeOfFlight(c, p, v), Small().CaptureTimeOfFlight(c, p, v));
  }
}

TEST(EnvelopeTable, RefusesOtherNetParametersAndBadFiles) {
  const std::string p = (test::ScratchPath("table_c.json")).string();
  Small().Write(p);
  EnvelopeBuildConfig other = SmallSpec();
  other.net.young_modulus *= 1.2;
  try {
    EnvelopeTable::Load(p, &other);
    FAIL() << "a table for another Young's modulus was accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "envelope.table");
    EXPECT_NE(std::string(e.what()).find("net.young_modulus"), std::string::npos) << e.what();
  }
  // Axes and per-run settings are not part of the hash.
  EnvelopeBuildConfig same = SmallSpec();
  same.table.shooter_vx = {-1.0, 0.0, 1.0};
  same.solver.timeout = 5;
  EXPECT_NO_THROW(EnvelopeTable::Load(p, &same));
  // Missing, not JSON, not a table.
  auto expect_error = [](const std::string& path) {
    try {
      EnvelopeTable::Load(path);
      ADD_FAILURE() << path << " loaded";
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.key(), "envelope.table");
    }
  };
  expect_error("/nonexistent/table.json");
  const std::string junk = (test::ScratchPath("table_junk.json")).string();
  std::ofstream(junk) << "{ not json";
  expect_error(junk);
  std::ofstream(junk, std::ios::trunc) << R"({"format": "something else", "version": 1})";
  expect_error(junk);
  // Non-increasing axes are a config error naming the axis.
  try {
    LoadConfig<EnvelopeBuildConfig>(DataDir() + "/scenarios/envelope_default.yaml", {"table.shooter_vz=[0, 0]"});
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "table.shooter_vz");
  }
}

}  // namespace
}  // namespace netcatch

namespace netcatch {
namespace {

// The rim test (envelope_table.h) on a one-node table with a pitch axis: the rim's rays are the
// knot sheet's extent — inside the corner quad, never beyond its corners — a hovering target at
// the net's centre is caught, one at the centre with a margin wider than the sheet is not, and
// where the sheet's edges have collapsed inward (0.40 s, along an edge midpoint) the rim holds
// while the corner quad (tof, fraction 1) fires. A tilted launch (axis pitch 65 deg) is another
// shot: its stored corners differ from the level one's.
TEST(EnvelopeTable, RimIsTheKnotSheetNotTheCornerQuad) {
  EnvelopeBuildConfig cfg = LoadConfig<EnvelopeBuildConfig>(DataDir() + "/scenarios/envelope_default.yaml", {});
  cfg.table.shooter_vx = {0.0};
  cfg.table.shooter_vy = {0.0};
  cfg.table.shooter_vz = {0.0};
  cfg.table.axis_pitch_deg = {45.0, 65.0};
  cfg.table.rim_angles = 16;
  const EnvelopeTable t = EnvelopeTable::Build(cfg);
  ASSERT_TRUE(t.has_rim());
  LaunchConditions c;
  c.axis_pitch_deg = 45;
  const CornerTrack tr = t.TrackAt(c);
  auto at = [&](double time) {
    const std::size_t k = static_cast<std::size_t>(std::lround(time / (tr.t[1] - tr.t[0])));
    return tr.c[k];
  };
  const Vector3d still = Vector3d::Zero();
  for (double time : {0.25, 0.30, 0.40}) {
    const auto q = at(time);
    const Vector3d centre = 0.25 * (q[0] + q[1] + q[2] + q[3]);
    EXPECT_NEAR(t.CaptureRim(c, centre, still, 0.0), time, 1e-9) << time;
    EXPECT_LT(t.CaptureRim(c, centre, still, 3.0), 0) << time;
    // Beyond a corner (1.1 x its distance from the centre): outside the sheet.
    EXPECT_LT(t.CaptureRim(c, Vector3d(centre + 1.1 * (q[0] - centre)), still, 0.0), 0) << time;
  }
  // 0.40 s: half-way to the middle of the edge c0-c1 is inside the corner quad but outside the
  // collapsed sheet.
  const auto q = at(0.40);
  const Vector3d centre = 0.25 * (q[0] + q[1] + q[2] + q[3]);
  const Vector3d p = centre + 0.5 * (0.5 * (q[0] + q[1]) - centre);
  EXPECT_GE(t.CaptureTimeOfFlight(c, p, still, 1.0), 0);
  EXPECT_LT(t.CaptureRim(c, p, still, 0.0), 0);
  // The pitch axis: the 65 deg node is its own shot (gravity acts across S differently).
  LaunchConditions steep = c;
  steep.axis_pitch_deg = 65;
  const CornerTrack tr65 = t.TrackAt(steep);
  EXPECT_GT((tr65.c.back()[0] - tr.c.back()[0]).norm(), 0.05);
  EXPECT_TRUE(t.InGrid(steep));
  steep.axis_pitch_deg = 70;
  EXPECT_FALSE(t.InGrid(steep));
}

// The sheet test (envelope_table.h): while the net is flat and open (0.20-0.30 s) the sheet's
// reach is the edge loop's radius (within 0.07 m on every ray: a 16-ray fan of hovering targets
// round the centre); at 0.40 s the loop has recoiled into the centre (every ray under 0.15 m; 0.08-
// 0.14 m measured at the 45 deg launch) while the sheet still reaches >= 0.19 m all round (0.20-
// 0.63 m), so a target at the centre with a 0.15 m margin is caught by the sheet, held by the rim. Nothing beyond a corner is in the sheet.
// The sheet survives Write / Load; a table file without it loads with has_sheet() false and the
// sheet test holding.
TEST(EnvelopeTable, SheetReachesWhereTheRecoiledRimDoesNot) {
  EnvelopeBuildConfig cfg = LoadConfig<EnvelopeBuildConfig>(DataDir() + "/scenarios/envelope_default.yaml", {});
  cfg.table.shooter_vx = {0.0};
  cfg.table.shooter_vy = {0.0};
  cfg.table.shooter_vz = {0.0};
  cfg.table.rim_angles = 16;
  const EnvelopeTable t = EnvelopeTable::Build(cfg);
  ASSERT_TRUE(t.has_sheet());
  const LaunchConditions c;
  const CornerTrack tr = t.TrackAt(c);
  const Vector3d still = Vector3d::Zero();
  auto frame = [&](double time, Vector3d& centre, Vector3d& e0, Vector3d& e1) {
    const auto& q = tr.c[static_cast<std::size_t>(std::lround(time / (tr.t[1] - tr.t[0])))];
    centre = 0.25 * (q[0] + q[1] + q[2] + q[3]);
    const Vector3d n = (q[2] - q[0]).cross(q[3] - q[1]).normalized();
    e0 = (q[0] - centre - (q[0] - centre).dot(n) * n).normalized();
    e1 = n.cross(e0);
    return q;
  };
  Vector3d centre, e0, e1;
  for (double time : {0.20, 0.25, 0.30}) {
    frame(time, centre, e0, e1);
    for (int j = 0; j < 16; ++j) {
      const double th = 2 * std::numbers::pi * (j + 0.5) / 16;
      const RimCrossing x = t.RimCrossingAt(c, Vector3d(centre + 0.05 * (std::cos(th) * e0 + std::sin(th) * e1)), still);
      ASSERT_GE(x.time, 0) << time;
      EXPECT_NEAR(x.sheet, x.rim, 0.07) << time << " ray " << j;
    }
  }
  const auto q = frame(0.40, centre, e0, e1);
  for (int j = 0; j < 16; ++j) {
    const double th = 2 * std::numbers::pi * (j + 0.5) / 16;
    const RimCrossing x = t.RimCrossingAt(c, Vector3d(centre + 0.02 * (std::cos(th) * e0 + std::sin(th) * e1)), still);
    EXPECT_LT(x.rim, 0.15) << "ray " << j;
    EXPECT_GT(x.sheet, 0.19) << "ray " << j;
    EXPECT_GT(x.sheet, x.rim + 0.05) << "ray " << j;
  }
  EXPECT_NEAR(t.CaptureSheet(c, centre, still, 0.15), 0.40, 0.006);
  EXPECT_LT(t.CaptureRim(c, centre, still, 0.15), 0);
  EXPECT_LT(t.CaptureSheet(c, Vector3d(centre + 1.1 * (q[0] - centre)), still, 0.0), 0);
  // Round trip, and a table without the sheet.
  const std::string path = ::testing::TempDir() + "sheet_table.json";
  t.Write(path);
  const EnvelopeTable back = EnvelopeTable::Load(path);
  ASSERT_TRUE(back.has_sheet());
  EXPECT_EQ(back.CaptureSheet(c, centre, still, 0.1), t.CaptureSheet(c, centre, still, 0.1));
  nlohmann::json j = nlohmann::json::parse(std::ifstream(path));
  for (auto& nd : j["nodes"]) nd.erase("sheet");
  std::ofstream(path, std::ios::trunc) << j.dump();
  const EnvelopeTable old = EnvelopeTable::Load(path);
  EXPECT_TRUE(old.has_rim());
  EXPECT_FALSE(old.has_sheet());
  EXPECT_LT(old.CaptureSheet(c, centre, still, 0.1), 0);
  EXPECT_EQ(old.CaptureRim(c, centre, still, 0.0), t.CaptureRim(c, centre, still, 0.0));
}

}  // namespace
}  // namespace netcatch

namespace netcatch {
namespace {

// The shipped loop table (data/envelope/loop.json) belongs to its config: same hash (and so the
// same net as the default table's), the config's axes and rim (rebuilding it is 150 shots: not
// a unit test; `netcatch envelope build data/scenarios/envelope_loop.yaml`).
TEST(EnvelopeTable, ShippedLoopTableMatchesItsConfig) {
  const EnvelopeBuildConfig cfg = LoadConfig<EnvelopeBuildConfig>(DataDir() + "/scenarios/envelope_loop.yaml", {});
  const EnvelopeTable t = EnvelopeTable::Load(DataDir() + "/envelope/loop.json", &cfg);
  const EnvelopeTable d = EnvelopeTable::Load(DataDir() + "/envelope/default.json");
  EXPECT_EQ(t.hash(), d.hash());
  EXPECT_EQ(t.axes()[1], cfg.table.shooter_vy);
  EXPECT_EQ(t.axes()[4], cfg.table.axis_pitch_deg);
  EXPECT_EQ(t.rim_angles(), cfg.table.rim_angles);
  EXPECT_TRUE(t.has_sheet());  // (built since the sheet test: issue 10)
  EXPECT_EQ(t.times().size(), static_cast<std::size_t>(std::lround(cfg.duration * cfg.output.rate_hz)) + 1);
}

}  // namespace
}  // namespace netcatch
