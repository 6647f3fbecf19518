// Envelope lookup tables (envelope_table.h): exact at the grid nodes (against EnvelopeModel built
// from the node's own full-net shot), multilinear between them, the 26-DOP contains the exact
// hull, byte-reproducible builds (including the shipped data/envelope/default.json), and tables
// built for other net parameters are refused with the differing key named.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>
#include <tuple>

#include <nlohmann/json.hpp>

#include "netcatch/core/config.h"
#include "netcatch/net/envelope_table.h"
#include "netcatch/net/net_shot.h"
#include "drag_free_table.h"
#include "scratch.h"

namespace netcatch {
namespace {

using Eigen::Vector3d;

using test::DragFreeTableConfig;  // drag_free_table.h

EnvelopeBuildConfig SmallSpec() {
  EnvelopeBuildConfig cfg = DragFreeTableConfig();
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

// The default build config reduced to a hovering shooter and two axis pitches (45, 65 deg), with
// the rim and sheet on 16 rays: a one-axis table that builds in seconds.
EnvelopeBuildConfig LevelPitchRimConfig() {
  EnvelopeBuildConfig cfg = DragFreeTableConfig();
  cfg.table.shooter_vx = {0.0};
  cfg.table.shooter_vy = {0.0};
  cfg.table.shooter_vz = {0.0};
  cfg.table.axis_pitch_deg = {45.0, 65.0};
  cfg.table.rim_angles = 16;
  return cfg;
}

// The rim test (envelope_table.h) on a one-node table with a pitch axis: the rim's rays are the
// knot sheet's extent — inside the corner quad, never beyond its corners — a hovering target at
// the net's centre is caught, one at the centre with a margin wider than the sheet is not, and
// where the sheet's edges have collapsed inward (0.40 s, along an edge midpoint) the rim holds
// while the corner quad (tof, fraction 1) fires. A tilted launch (axis pitch 65 deg) is another
// shot: its stored corners differ from the level one's.
TEST(EnvelopeTable, RimIsTheKnotSheetNotTheCornerQuad) {
  EnvelopeBuildConfig cfg = LevelPitchRimConfig();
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
  EnvelopeBuildConfig cfg = DragFreeTableConfig();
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

namespace netcatch {

// The rim / sheet crossing as it was first written (main 84b03d8): one loop over the cell's nodes
// per interpolated value, a plain bisection over [t_open, end of flight], norm() / normalized() in
// the frame. The fast EnvelopeTable::Crossing must give the same bits (envelope_table.cc).
struct EnvelopeTableProbe {
  static EnvelopeTable::Weights Weights(const EnvelopeTable& t, const LaunchConditions& c) {
    const std::array<double, EnvelopeTable::kAxes> x = {c.shooter_vx, c.shooter_vy, c.shooter_vz, c.wind_x,
                                                         c.axis_pitch_deg};
    std::array<int, EnvelopeTable::kAxes> lo{}, stride{}, vary{};
    std::array<double, EnvelopeTable::kAxes> fr{};
    int s = 1;
    for (int a = EnvelopeTable::kAxes - 1; a >= 0; --a) {
      stride[a] = s;
      s *= static_cast<int>(t.axes_[a].size());
    }
    int varying = 0;
    for (int a = 0; a < EnvelopeTable::kAxes; ++a) {
      const auto& ax = t.axes_[a];
      const int n = static_cast<int>(ax.size());
      if (n == 1 || x[a] <= ax.front()) {
        lo[a] = 0;
        fr[a] = 0;
      } else if (x[a] >= ax.back()) {
        lo[a] = n - 2;
        fr[a] = 1;
      } else {
        lo[a] = static_cast<int>(std::upper_bound(ax.begin(), ax.end(), x[a]) - ax.begin()) - 1;
        fr[a] = (x[a] - ax[lo[a]]) / (ax[lo[a] + 1] - ax[lo[a]]);
      }
      if (n > 1) vary[varying++] = a;
    }
    EnvelopeTable::Weights w;
    int base = 0;
    for (int a = 0; a < EnvelopeTable::kAxes; ++a) base += lo[a] * stride[a];
    w.n = 1 << varying;
    for (int m = 0; m < w.n; ++m) {
      int node = base;
      double wt = 1;
      for (int b = 0; b < varying; ++b) {
        const bool up = (m >> b) & 1;
        node += up ? stride[vary[b]] : 0;
        wt *= up ? fr[vary[b]] : 1 - fr[vary[b]];
      }
      w.node[m] = node;
      w.w[m] = wt;
    }
    return w;
  }

  static RimCrossing Reference(const EnvelopeTable& t, const LaunchConditions& c, const Vector3d& p0,
                               const Vector3d& v) {
    RimCrossing out;
    const auto w = Weights(t, c);
    double to = 0;
    for (int m = 0; m < w.n; ++m) to += w.w[m] * t.t_open_[w.node[m]];
    const auto& times = t.times_;
    const double dt = times[1] - times[0];
    const std::size_t ns = times.size();
    const std::size_t ko = std::min(ns - 1, static_cast<std::size_t>(std::lround(to / dt))), ke = ns - 1;
    if (ke <= ko) return out;
    auto dist = [&](std::size_t k) {
      const Vector3d x = p0 + v * times[k];
      double s = 0;
      for (int m = 0; m < w.n; ++m) {
        const double* pl = t.plane_.data() + (w.node[m] * ns + k) * 4;
        s += w.w[m] * (pl[0] * x.x() + pl[1] * x.y() + pl[2] * x.z() - pl[3]);
      }
      return s;
    };
    double da = dist(ko);
    if (da <= 0 || dist(ke) > 0) return out;
    std::size_t a = ko, b = ke;
    while (b - a > 1) {
      const std::size_t mid = (a + b) / 2;
      const double dm = dist(mid);
      if (dm > 0) {
        a = mid;
        da = dm;
      } else {
        b = mid;
      }
    }
    const double db = dist(b), f = da / (da - db), time = times[a] + f * (times[b] - times[a]);
    auto corners = [&](std::size_t k) {
      std::array<Vector3d, 4> q;
      for (auto& e : q) e.setZero();
      for (int m = 0; m < w.n; ++m) {
        const double* cc = t.corners_.data() + w.node[m] * ns * 12 + k * 12;
        for (int i = 0; i < 4; ++i) q[i] += w.w[m] * Vector3d(cc[3 * i], cc[3 * i + 1], cc[3 * i + 2]);
      }
      return q;
    };
    const auto qa = corners(a), qb = corners(b);
    std::array<Vector3d, 4> q;
    for (int i = 0; i < 4; ++i) q[i] = (1 - f) * qa[i] + f * qb[i];
    const Vector3d cen = 0.25 * (q[0] + q[1] + q[2] + q[3]);
    Vector3d n = (q[2] - q[0]).cross(q[3] - q[1]);
    if (n.x() < 0) n = -n;
    n = n.norm() > 0 ? Vector3d(n.normalized()) : Vector3d::UnitX();
    Vector3d e = q[0] - cen;
    e -= e.dot(n) * n;
    if (e.norm() < 1e-12) e = n.unitOrthogonal();
    const Vector3d e0 = e.normalized(), e1 = n.cross(e0);
    const Vector3d off = p0 + v * time - cen;
    const double u = off.dot(e0), s = off.dot(e1), rho = std::hypot(u, s);
    double th = std::atan2(s, u);
    if (th < 0) th += 2 * std::numbers::pi;
    const int rays = t.rim_angles_;
    const double x = th / (2 * std::numbers::pi) * rays;
    const int j0 = std::min(rays - 1, static_cast<int>(x)), j1 = (j0 + 1) % rays;
    const double g = x - j0;
    auto radius = [&](const std::vector<double>& radii) {
      double r = 0;
      for (int m = 0; m < w.n; ++m) {
        const double* ra = radii.data() + (w.node[m] * ns + a) * rays;
        const double* rb = radii.data() + (w.node[m] * ns + b) * rays;
        r += w.w[m] * ((1 - f) * ((1 - g) * ra[j0] + g * ra[j1]) + f * ((1 - g) * rb[j0] + g * rb[j1]));
      }
      return r;
    };
    out.time = time;
    out.rho = rho;
    out.rim = radius(t.rim_);
    if (t.has_sheet_) out.sheet = radius(t.sheet_);
    return out;
  }
};

namespace {

// Within rounding of the reference: a value's error is ~1e-16 of the sums' scale, far below
// kTol; a wrong bracket moves the time by a sample's fraction (~1e-3 s), a wrong ray or node the
// radius by ~1e-3-1e-1 m.
constexpr double kTol = 1e-12;
bool Near(double got, double want, double scale = 1) {
  if (std::isnan(want)) return std::isnan(got);
  return std::abs(got - want) <= kTol * (scale + std::abs(want));
}

struct Comparison {
  int found = 0, late = 0;  // crossings found, of them after half the flight
  int ambiguous = 0;        // decisions left to rounding: |rho + margin - r| within 1e-9 m
  double err_time = 0, err_rho = 0, err_radius = 0;  // the largest differences (s, m, m)
};

// Random queries in and beyond a table's grid: targets ahead of, beside and behind the net's path,
// hovering or moving up to 8 m/s; crossings early (the search's secant path) and late (its
// bisection: after the first halving of the flight). Every value within kTol (relative) of the
// reference's, every decision the reference's (where rho + margin - r is not within 1e-9 m of 0).
Comparison CompareWithReference(const EnvelopeTable& t, int queries, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0), ahead(-1.0, 16.0);
  Comparison out;
  const auto& ax = t.axes();
  auto axis = [&](int a) {
    const double lo = ax[a].front(), hi = ax[a].back(), span = std::max(hi - lo, 1.0);
    return 0.5 * (lo + hi) + 0.6 * span * u(rng);  // (a tenth beyond each end: clamped)
  };
  for (int i = 0; i < queries; ++i) {
    LaunchConditions c{axis(0), axis(1), axis(2), axis(3), axis(4)};
    const Vector3d p0(ahead(rng), 2.5 * u(rng), 2.5 * u(rng));
    const Vector3d v = (i % 5 == 0) ? Vector3d::Zero() : Vector3d(8 * u(rng), 8 * u(rng), 8 * u(rng));
    const RimCrossing want = EnvelopeTableProbe::Reference(t, c, p0, v), got = t.RimCrossingAt(c, p0, v);
    EXPECT_EQ(got.time >= 0, want.time >= 0) << i << ": " << got.time << " vs " << want.time;
    if ((got.time >= 0) != (want.time >= 0)) continue;
    if (want.time < 0) {
      EXPECT_TRUE(std::isnan(got.rho) && std::isnan(got.rim) && std::isnan(got.sheet)) << i;
    } else {
      EXPECT_TRUE(Near(got.time, want.time)) << i << ": " << got.time << " vs " << want.time;
      EXPECT_TRUE(Near(got.rho, want.rho)) << i << ": " << got.rho << " vs " << want.rho;
      EXPECT_TRUE(Near(got.rim, want.rim)) << i << ": " << got.rim << " vs " << want.rim;
      EXPECT_TRUE(Near(got.sheet, want.sheet)) << i << ": " << got.sheet << " vs " << want.sheet;
      out.err_time = std::max(out.err_time, std::abs(got.time - want.time));
      out.err_rho = std::max(out.err_rho, std::abs(got.rho - want.rho));
      out.err_radius = std::max(out.err_radius, std::abs(got.rim - want.rim));
      if (!std::isnan(want.sheet)) out.err_radius = std::max(out.err_radius, std::abs(got.sheet - want.sheet));
    }
    for (double margin : {0.0, 0.05, 0.2}) {
      const double rim_t = t.CaptureRim(c, p0, v, margin), sheet_t = t.CaptureSheet(c, p0, v, margin);
      for (const auto& [fired, radius, what] : {std::tuple{rim_t, want.rim, "rim"}, std::tuple{sheet_t, want.sheet, "sheet"}}) {
        if (want.time < 0) {
          EXPECT_LT(fired, 0) << i << " " << what << " " << margin;
          continue;
        }
        if (std::abs(want.rho + margin - radius) <= 1e-9) {
          ++out.ambiguous;
          continue;
        }
        const bool fire = want.rho + margin <= radius;
        EXPECT_EQ(fired >= 0, fire) << i << " " << what << " " << margin << ": rho " << want.rho << " r " << radius;
        if (fire) {
          EXPECT_TRUE(Near(fired, want.time)) << i << " " << what << ": " << fired << " vs " << want.time;
        } else {
          EXPECT_EQ(fired, -1.0) << i << " " << what;
        }
      }
    }
    if (want.time >= 0) {
      ++out.found;
      out.late += want.time > 0.5 * t.times().back();
    }
  }
  return out;
}

}  // namespace

// The fast crossing (envelope_table.cc: compile-time node count, the secant where the distance
// provably falls every step, the interpolated plane and radii in four-lane sums, bounds and the
// ray sector before atan2) against the reference: the shipped loop table (16 nodes a query) and
// a 2-node rim table. (Until 2026-12-25 bit for bit, RimCrossingIsTheReferenceBitForBit; the sums
// now run in another order.) Planted and failed (2026-12-25): the bracket one sample late, the
// sector's second ray = its first (decisions), the exact radius's likewise, the last node's weight on
// the first node's plane.
TEST(EnvelopeTable, RimCrossingIsTheReferenceToRounding) {
  // (both lane widths of the sums: ctest also runs this with NETCATCH_NO_AVX set)
  if (std::getenv("NETCATCH_NO_AVX") != nullptr) {
    EXPECT_FALSE(EnvelopeTable::CornerSumsUseAvx());
  }
  std::printf("sums in %s lanes\n", EnvelopeTable::CornerSumsUseAvx() ? "AVX" : "SSE2");
  const EnvelopeTable loop = EnvelopeTable::Load(DataDir() + "/envelope/loop.json");
  const Comparison a = CompareWithReference(loop, 20000, 11);
  EXPECT_GT(a.found, 4000);  // both of the search's paths taken
  EXPECT_GT(a.late, 200);
  std::printf("loop table: %d crossings, %d after half the flight, %d decisions within rounding; largest "
              "differences: time %.3g s, rho %.3g m, radius %.3g m\n",
              a.found, a.late, a.ambiguous, a.err_time, a.err_rho, a.err_radius);
  EnvelopeBuildConfig cfg = LevelPitchRimConfig();
  const Comparison b = CompareWithReference(EnvelopeTable::Build(cfg), 5000, 12);
  EXPECT_GT(b.found, 1000);
  std::printf("2-node table: %d crossings, %d after half the flight, %d decisions within rounding; largest "
              "differences: time %.3g s, rho %.3g m, radius %.3g m\n",
              b.found, b.late, b.ambiguous, b.err_time, b.err_rho, b.err_radius);
}

}  // namespace netcatch
