// The loop's decision-state log (pursuit/decision_log.h) and its reader (net/envelope_validation.h
// LoadLoopStates): one row per armed pursuer per control step with consistent frames, the target's
// path at every control step, a round trip through the files, and bad input named.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>

#include <gtest/gtest.h>

#include "netcatch/net/envelope_validation.h"
#include "netcatch/pursuit/decision_log.h"
#include "scratch.h"

namespace netcatch::pursuit {
namespace {

PursuitScenario Short() {
  return LoadPursuitScenario("paper_sim", {"duration=6", "modes.commands=[\"0 search\", \"1 surround\", \"3 capture\"]",
                                           "scorer.kind=envelope", "fire.test=time_of_flight",
                                           "output.decision_states=true"})
      .cfg;
}

std::size_t Col(const Table& t, const std::string& n) {
  return static_cast<std::size_t>(std::find(t.columns.begin(), t.columns.end(), n) - t.columns.begin());
}

TEST(DecisionLog, OneRowPerArmedPursuerWithConsistentFrames) {
  const PursuitScenario cfg = Short();
  const PursuitResult r = RunPursuit(cfg);
  const Table& d = r.decisions;
  ASSERT_GT(d.rows(), 50u);
  // Armed pursuer-steps in the pursuers table (logged for everyone) = the decision rows.
  std::set<std::pair<long, int>> armed;
  const std::size_t pc = r.pursuers.columns.size();
  for (std::size_t k = 0; k < r.pursuers.rows(); ++k) {
    const double* row = r.pursuers.data.data() + k * pc;
    if (row[Col(r.pursuers, "armed")] != 0) armed.insert({std::lround(row[0] * 1e6), static_cast<int>(row[1])});
  }
  EXPECT_EQ(armed.size(), d.rows());
  const std::size_t nc = d.columns.size();
  for (std::size_t k = 0; k < d.rows(); ++k) {
    const double* row = d.data.data() + k * nc;
    auto v3 = [&](const char* n) { const std::size_t c = Col(d, n); return Vec3(row[c], row[c + 1], row[c + 2]); };
    EXPECT_TRUE(armed.count({std::lround(row[Col(d, "t")] * 1e6), static_cast<int>(row[Col(d, "pursuer")])}));
    // S from the logged axis: y_S horizontal; the target's position and velocity expressed in it.
    const Vec3 x = v3("axis_x");
    const Vec3 y = Vec3::UnitZ().cross(x).normalized(), z = x.cross(y);
    const Vec3 dp = v3("target_px") - v3("muzzle_x");
    const Vec3 p_S = v3("x_S"), v_S = v3("vx_S"), tv = v3("target_vx");
    EXPECT_NEAR(p_S.x(), x.dot(dp), 1e-9);
    EXPECT_NEAR(p_S.y(), y.dot(dp), 1e-9);
    EXPECT_NEAR(p_S.z(), z.dot(dp), 1e-9);
    EXPECT_NEAR(v_S.x(), x.dot(tv), 1e-9);
    EXPECT_NEAR(v_S.z(), z.dot(tv), 1e-9);
    // The heading frame's velocity has the world's vertical and the horizontal speed.
    const Vec3 lv = v3("level_vx"), sv = v3("shooter_vx");
    EXPECT_NEAR(lv.z(), sv.z(), 1e-12);
    EXPECT_NEAR(lv.head<2>().norm(), sv.head<2>().norm(), 1e-9);
    EXPECT_NEAR(row[Col(d, "axis_pitch_deg")], std::asin(-x.z()) * 180 / M_PI, 1e-9);
  }
  // The path: one sample per control step from the first armed step to the end of the run.
  const std::vector<double> pt = r.decision_paths.Column("t");
  const double t0 = d.data[Col(d, "t")];
  EXPECT_NEAR(pt.front(), t0, 1e-12);
  for (std::size_t k = 1; k < pt.size(); ++k) EXPECT_NEAR(pt[k] - pt[k - 1], 1.0 / cfg.rates.control_hz, 1e-9);
}

TEST(DecisionLog, FilesRoundTripAndBadInputIsNamed) {
  namespace fs = std::filesystem;
  const PursuitScenario cfg = Short();
  const PursuitResult r = RunPursuit(cfg);
  const fs::path dir = test::ScratchPath("decision_log_test");
  fs::remove_all(dir);
  WriteDecisionLog(dir.string(), r.decision_header, r.decisions, r.decision_paths);
  const std::string hash = r.decision_header["table_hash"].get<std::string>();
  ASSERT_FALSE(hash.empty());
  const auto states = LoadLoopStates({dir.string()}, hash, 1.0);
  ASSERT_EQ(states.size(), r.decisions.rows());
  const std::size_t nc = r.decisions.columns.size();
  for (std::size_t k = 0; k < states.size(); ++k) {
    const auto& s = states[k];
    const double* row = r.decisions.data.data() + k * nc;
    ASSERT_FALSE(s.path.empty());
    EXPECT_EQ(s.path.front().t, 0.0);
    EXPECT_EQ(s.path.front().p.x(), row[Col(r.decisions, "target_px")]);
    EXPECT_LE(s.path_end, 1.0 + 1e-9);
    EXPECT_NEAR(s.path_end, std::min(1.0, r.decision_paths.Column("t").back() - s.t), 1e-9);
  }
  // Another table's hash: refused, naming the key.
  try {
    LoadLoopStates({dir.string()}, "0123456789abcdef", 1.0);
    ADD_FAILURE() << "a mismatched hash was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("table_hash"), std::string::npos) << e.what();
  }
  // A folder without decision logs: refused, naming the file.
  const fs::path empty = dir / "empty";
  fs::create_directories(empty);
  try {
    LoadLoopStates({empty.string()}, hash, 1.0);
    ADD_FAILURE() << "a folder without logs was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("decisions.json"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

TEST(DecisionLog, BatchRowsCarryTheTrial) {
  PursuitScenario cfg = Short();
  cfg.duration = 4.5;
  const BatchResult b = RunBatch(cfg, 2, 2, ".");
  std::set<int> trials;
  for (double t : b.decisions.Column("trial")) trials.insert(static_cast<int>(t));
  EXPECT_EQ(trials, (std::set<int>{0, 1}));
  EXPECT_EQ(b.decision_header["format"], kDecisionFormat);
  EXPECT_EQ(b.decision_header["trials"], 2);
}

// fire.test: rim (and sheet) need a table with a rim / sheet (named error otherwise);
// fire.rim_margin reaches both decisions: a hovering target at the net's centre 0.3 s into the flight of a level shooter at rest
// is capturable with the table's margin and not with a 3 m one.
TEST(DecisionLog, RimTestNeedsARimAndTakesTheLoopsMargin) {
  FireParams fire;
  GunParams gun;
  // A table without the test's data is refused, the error naming fire.test.
  const auto expect_refused = [&gun](const FireParams& f) {
    try {
      BuildEnvelope(f, gun);
      ADD_FAILURE() << f.table << " (no " << f.test << ") was accepted for fire.test " << f.test;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("fire.test"), std::string::npos) << e.what();
    }
  };
  fire.test = "rim";
  expect_refused(fire);
  fire.table = "envelope/loop.json";
  const Envelope env = BuildEnvelope(fire, gun);
  VehicleSnapshot snap;
  snap.p_W = Vec3(0, 0, 20);
  const ShooterFrameW f = ShooterAt(snap, gun);
  const LaunchConditions c = TableConditions(f, snap.R_WB);
  EXPECT_NEAR(c.axis_pitch_deg, gun.pitch_deg, 1e-9);
  const CornerTrack tr = env.table->TrackAt(c);
  const auto& q = tr.c[30];  // 0.30 s at 100 Hz
  const Vec3 centre_S = 0.25 * (q[0] + q[1] + q[2] + q[3]);
  const Vec3 p_W = f.muzzle_W + f.R_WS * centre_S;
  EXPECT_TRUE(Capturable(env, "rim", f, snap.R_WB, p_W, Vec3::Zero()));
  EXPECT_TRUE(Capturable(env, "sheet", f, snap.R_WB, p_W, Vec3::Zero()));
  fire.rim_margin = 3.0;
  const Envelope wide = BuildEnvelope(fire, gun);
  EXPECT_FALSE(Capturable(wide, "rim", f, snap.R_WB, p_W, Vec3::Zero()));
  EXPECT_FALSE(Capturable(wide, "sheet", f, snap.R_WB, p_W, Vec3::Zero()));
  // fire.test: sheet likewise needs a table (with the sheet: the loop table has it).
  fire.test = "sheet";
  fire.table = "envelope/default.json";
  expect_refused(fire);
  fire.table = "envelope/loop.json";
  EXPECT_NO_THROW(BuildEnvelope(fire, gun));
}

}  // namespace
}  // namespace netcatch::pursuit
