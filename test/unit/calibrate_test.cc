// `netcatch net calibrate` (net/calibrate.h, issue 9 D5), the cheap part (label unit, also under
// ASan): the MEASURED.yaml checks (every bad file names its key), the model figures of a shot
// against the opening summary of a 10x finer-sampled shot (the parabolic refinement), and the
// calibrated file read back to the fitted config. The recovery of known parameters is
// calibrate_validation_test.cc.
#include "netcatch/net/calibrate.h"

#include <gtest/gtest.h>

#include <string>

#include "netcatch/net/net_shot.h"
#include "netcatch/net/opening.h"

namespace netcatch {
namespace {

const char* kGood = R"(
measured:
  time_to_max_opening: 0.21
  distance_to_max_opening: 4.2
  max_mouth_area: 3.6
  corner_separation_times: [0.05, 0.10, 0.15]
  corner_separation: [1.2, 2.0, 2.6]
sigma:
  time_to_max_opening: 0.002
  distance_to_max_opening: 0.05
  max_mouth_area: 0.05
  corner_separation: 0.02
fit:
  free: [launch.spread_angle_deg, launch.corner_speed, launch.speed, net.drag_coefficient]
)";

MeasuredShot Read(const std::string& text, const std::vector<std::string>& overrides = {}) {
  YAML::Node root = YAML::Load(text);
  ApplyOverrides(root, overrides);
  return ReadConfig<MeasuredShot>(root);
}

// The key a bad measurement is refused with ("" = accepted).
std::string RefusedKey(const std::vector<std::string>& overrides, const std::string& text = kGood) {
  try {
    Read(text, overrides);
  } catch (const ConfigError& e) {
    return e.key();
  }
  return "";
}

std::string WithoutLine(const std::string& key) {
  std::string t = kGood;
  const auto at = t.find("  " + key + ":");
  EXPECT_NE(at, std::string::npos) << key;
  return t.erase(at, t.find('\n', at) - at + 1);
}

NetShotConfig DefaultShot() { return LoadConfig<NetShotConfig>(DataDir() + "/scenarios/net_default.yaml", {}); }

TEST(MeasuredShot, GoodFileLoads) {
  const MeasuredShot m = Read(kGood);
  EXPECT_EQ(m.num_values(), 6);
  EXPECT_EQ(m.fit.free.size(), 4u);
  EXPECT_NO_THROW(CheckMeasurementAgainstNet(m, DefaultShot()));
}

TEST(MeasuredShot, AcceptedFileLoadsBackToItself) {
  // The resolved form of an accepted measurement, with and without corner readings (then without
  // their sigma too), reads back to the same values: the config fuzzer's fixed-point property.
  YAML::Node bare = YAML::Load(kGood);
  ApplyOverrides(bare, {"measured.corner_separation_times=[]", "measured.corner_separation=[]",
                        "fit.free=[launch.spread_angle_deg]"});
  bare["sigma"].remove("corner_separation");
  for (const MeasuredShot& m : {Read(kGood), ReadConfig<MeasuredShot>(bare)})
    EXPECT_EQ(ToYaml(ReadConfig<MeasuredShot>(YAML::Load(ToYaml(m)))), ToYaml(m));
  EXPECT_EQ(RefusedKey({"sigma.corner_separation=0"}), "sigma.corner_separation");
}

TEST(MeasuredShot, NonPhysicalValuesNameTheirKey) {
  EXPECT_EQ(RefusedKey({"measured.max_mouth_area=-1"}), "measured.max_mouth_area");
  EXPECT_EQ(RefusedKey({"measured.time_to_max_opening=0"}), "measured.time_to_max_opening");
  EXPECT_EQ(RefusedKey({"measured.distance_to_max_opening=-4"}), "measured.distance_to_max_opening");
  EXPECT_EQ(RefusedKey({"measured.time_to_max_opening=.nan"}), "measured.time_to_max_opening");
  EXPECT_EQ(RefusedKey({"measured.corner_separation=[1.2, -2.0, 2.6]"}), "measured.corner_separation[1]");
  EXPECT_EQ(RefusedKey({"measured.corner_separation_times=[0.05, 0.15, 0.10]"}), "measured.corner_separation_times");
  EXPECT_EQ(RefusedKey({"measured.corner_separation=[1.2, 2.0]"}), "measured.corner_separation");
  EXPECT_EQ(RefusedKey({"sigma.max_mouth_area=0"}), "sigma.max_mouth_area");
  EXPECT_EQ(RefusedKey({"sigma.corner_separation=-0.01"}), "sigma.corner_separation");
  EXPECT_EQ(RefusedKey({"measured.mouth=3"}), "measured.mouth");  // unknown key
  EXPECT_EQ(RefusedKey({"fit.free=[launch.fold_scale]"}), "fit.free[0]");
  EXPECT_EQ(RefusedKey({"fit.free=[]"}), "fit.free");
  EXPECT_EQ(RefusedKey({"fit.free=[launch.speed, launch.speed]"}), "fit.free");
  // Four free parameters from three figures: refused; three from three: accepted.
  const std::string no_corners = "measured.corner_separation_times=[]";
  EXPECT_EQ(RefusedKey({no_corners, "measured.corner_separation=[]"}), "fit.free");
  EXPECT_EQ(RefusedKey({no_corners, "measured.corner_separation=[]",
                        "fit.free=[launch.spread_angle_deg, launch.corner_speed, launch.speed]"}),
            "");
}

// The netting centre's readings (optional): one distance per time, times increasing, a sigma with
// them; they count as figures (so they can make a fourth free parameter identifiable).
TEST(MeasuredShot, CentreDistanceReadings) {
  const std::vector<std::string> centre{"measured.centre_distance_times=[0.05, 0.10]",
                                        "measured.centre_distance=[0.95, 1.9]", "sigma.centre_distance=0.01"};
  EXPECT_EQ(RefusedKey(centre), "");
  EXPECT_EQ(Read(kGood, centre).num_values(), 8);
  EXPECT_EQ(Read(kGood).num_values(), 6);
  auto with = [&](const std::string& extra) {
    std::vector<std::string> o = centre;
    o.push_back(extra);
    return RefusedKey(o);
  };
  EXPECT_EQ(with("measured.centre_distance=[0.95]"), "measured.centre_distance");
  EXPECT_EQ(with("measured.centre_distance_times=[0.10, 0.05]"), "measured.centre_distance_times");
  EXPECT_EQ(with("measured.centre_distance=[0.95, -1.9]"), "measured.centre_distance[1]");
  EXPECT_EQ(with("sigma.centre_distance=0"), "sigma.centre_distance");
  EXPECT_EQ(with("sigma.centre_distance=-0.01"), "sigma.centre_distance");
  // Without corners, three figures cannot fit four parameters; two centre readings make it five.
  const std::vector<std::string> no_corners{"measured.corner_separation_times=[]", "measured.corner_separation=[]"};
  EXPECT_EQ(RefusedKey(no_corners), "fit.free");
  std::vector<std::string> o = no_corners;
  o.insert(o.end(), centre.begin(), centre.end());
  EXPECT_EQ(RefusedKey(o), "");
}

TEST(MeasuredShot, MissingValuesNameTheirKey) {
  for (const char* key : {"time_to_max_opening", "distance_to_max_opening", "max_mouth_area", "corner_separation"}) {
    // The measured value (its first line; readings without times disagree in length) ...
    EXPECT_EQ(RefusedKey({}, WithoutLine(key)), std::string("measured.") + key);
    // ... and its sigma (the second line of that name) are both required.
    std::string s = kGood;
    const auto first = s.find(std::string("  ") + key + ":");
    const auto second = s.find(std::string("  ") + key + ":", first + 1);
    ASSERT_NE(second, std::string::npos) << key;
    s.erase(second, s.find('\n', second) - second + 1);
    EXPECT_EQ(RefusedKey({}, s), std::string("sigma.") + key);
  }
  // Readings without their times.
  EXPECT_EQ(RefusedKey({}, WithoutLine("corner_separation_times")), "measured.corner_separation");
}

TEST(MeasuredShot, ImpossibleForThisNetNamesTheKey) {
  const NetShotConfig net = DefaultShot();
  const double side = net.net.side_length;
  auto refused = [&](const std::vector<std::string>& o, const NetShotConfig& c) -> std::string {
    try {
      CheckMeasurementAgainstNet(Read(kGood, o), c);
    } catch (const ConfigError& e) {
      return e.key();
    }
    return "";
  };
  // Wider than the net: 1.2 x its nominal area; just under the nominal area is fine.
  EXPECT_EQ(refused({"measured.max_mouth_area=" + FormatValue(1.2 * side * side)}, net), "measured.max_mouth_area");
  EXPECT_EQ(refused({"measured.max_mouth_area=" + FormatValue(0.99 * side * side)}, net), "");
  // Corners farther apart than the stretched diagonal.
  const double diag = std::sqrt(2.0) * side + 2 * net.net.corner_thread_length;
  EXPECT_EQ(refused({"measured.corner_separation=[1.2, " + FormatValue(1.2 * diag) + ", 2.6]"}, net),
            "measured.corner_separation[1]");
  NetShotConfig no_drag = net;
  no_drag.net.drag_model = "none";
  EXPECT_EQ(refused({}, no_drag), "fit.free");
  NetShotConfig packed = net;
  packed.launch.model = "packed";
  EXPECT_EQ(refused({}, packed), "fit.free");
  EXPECT_EQ(refused({"fit.free=[launch.spread_angle_deg, launch.corner_speed]"}, packed), "");
}

// The fit's figures from 1 kHz samples (parabolic peak, interpolated corners) against the opening
// summary of the same trajectory at 10 kHz (opening.h SummariseOpening: the widest sample). One
// shot recorded at 10 kHz and every 10th sample kept: a second shot at 1 kHz would be another
// draw of the net's jitter (calibrate.h; a different output rate rounds the steps differently).
TEST(ObserveShot, RefinedPeakAgreesWithTheSameShotSampledTenTimesFiner) {
  NetShotConfig fine = DefaultShot();
  fine.duration = 0.4;
  fine.output.rate_hz = 10000;
  const NetShotResult r = SimulateNet(fine);
  ASSERT_TRUE(r.status.ok());
  NetTrajectory coarse;
  coarse.num_nodes = r.trajectory.num_nodes;
  for (std::size_t k = 0; k < r.trajectory.t.size(); k += 10) coarse.Append(r.trajectory.t[k], r.trajectory.at(k));
  const std::vector<double> times{0.0455, 0.1, 0.1505};
  const ShotObservables o = ObserveTrajectory(r.model, coarse, fine.launch, times);
  ASSERT_TRUE(o.peak_inside);
  const auto h = OpeningHistory(r.model, r.trajectory, fine.launch.direction);
  const OpeningSummary s = SummariseOpening(h, OpeningMeter(r.model).nominal_area(), kDefaultPocketDepth);
  const auto kmax = static_cast<std::size_t>(std::lround(s.t_at_max * 10000));
  const double mouth_at_max = MouthDistance(EdgeLoop(r.model), r.trajectory.at(kmax), fine.launch);
  // 10 kHz: the widest sample is within 0.05 ms of the true peak; the parabola through 1 ms
  // samples must be about as close (without refinement the error is up to 0.5 ms, 1 cm).
  EXPECT_NEAR(o.time_to_max_opening, s.t_at_max, 1.5e-4);
  EXPECT_NEAR(o.distance_to_max_opening, mouth_at_max, 3e-3);
  EXPECT_NEAR(o.max_mouth_area, s.max_mouth_area, 2e-4 * s.max_mouth_area);
  // The mouth's distance is the edge centroid's: at t = 0 the folded net sits at the muzzle.
  EXPECT_NEAR(MouthDistance(EdgeLoop(r.model), r.trajectory.at(0), fine.launch), 0.0, 1e-9);
  for (std::size_t j = 0; j < times.size(); ++j) {
    const auto k = static_cast<std::size_t>(std::lround(times[j] * 10000));
    ASSERT_NEAR(h[k].t, times[j], 1e-9);
    // Linear interpolation over 1 ms of a diagonal opening at ~10 m/s, curving with the tension.
    EXPECT_NEAR(o.corner_separation[j], h[k].corner_diagonal, 2e-3) << times[j];
  }
  // The netting centre: the middle knot of the odd default grid, interpolated from the 1 ms
  // samples against the 10 kHz sample at the same time; early on it flies at the launch speed
  // along the axis (the folded launch gives every knot the axis speed; gravity's pull along the
  // axis over 10 ms is below 0.5 mm), an independent check of the axis and the muzzle origin.
  const std::vector<int> centre = CentreKnots(r.model);
  ASSERT_EQ(centre.size(), 1u);
  EXPECT_EQ(centre[0], r.model.knot(r.model.ns / 2, r.model.ns / 2));
  const ShotObservables oc = ObserveTrajectory(r.model, coarse, fine.launch, {}, times);
  ASSERT_EQ(oc.centre_distance.size(), times.size());
  EXPECT_TRUE(oc.corner_separation.empty());
  for (std::size_t j = 0; j < times.size(); ++j) {
    const auto k = static_cast<std::size_t>(std::lround(times[j] * 10000));
    EXPECT_NEAR(oc.centre_distance[j], MouthDistance(centre, r.trajectory.at(k), fine.launch), 2e-3) << times[j];
  }
  // That check needs a net without air drag (the default net's drag slows its light netting by
  // ~0.7 % in 10 ms): the same launch with the drag-free set (net_drag_free.yaml), 20 ms of it.
  NetShotConfig vacuum = LoadConfig<NetShotConfig>(DataDir() + "/scenarios/net_drag_free.yaml", {});
  vacuum.duration = 0.02;
  vacuum.output.rate_hz = 10000;
  const NetShotResult rv = SimulateNet(vacuum);
  ASSERT_TRUE(rv.status.ok());
  const ShotObservables early = ObserveTrajectory(rv.model, rv.trajectory, vacuum.launch, {}, {0.01});
  EXPECT_NEAR(early.centre_distance[0], vacuum.launch.speed * 0.01, 5e-4);
  // An even grid: the four middle knots.
  NetShotConfig even = DefaultShot();
  even.net.nodes_per_side = 8;
  const NetModel m8 = BuildNetModel(even.net, even.gravity);
  const std::vector<int> c8 = CentreKnots(m8);
  EXPECT_EQ(c8, (std::vector<int>{m8.knot(3, 3), m8.knot(3, 4), m8.knot(4, 3), m8.knot(4, 4)}));
}

TEST(CalibratedConfig, FileReadsBackToTheFittedConfigWithEveryKey) {
  CalibrationResult r;
  r.config = DefaultShot();
  r.config.launch.spread_angle_deg = 27.123456789;
  r.config.launch.corner_speed = 23.4567;
  r.config.net.wind = {1.5, -0.25, 0};
  r.params.push_back({"launch.spread_angle_deg", "deg", 25, 27.123456789, 0.31, 0.2, false});
  r.params.push_back({"launch.corner_speed", "m/s", 22, 23.4567, 0.05, 0.04, false});
  const std::string text = CalibratedConfigYaml(r, "m.yaml");
  const NetShotConfig back = ReadConfig<NetShotConfig>(YAML::Load(text));
  EXPECT_EQ(ToYaml(back), ToYaml(r.config));
  // Every key of the schema is written (not only those that differ from a default).
  std::vector<FlatField> flat;
  Flattener fl(flat);
  r.config.Visit(fl);
  for (const auto& f : flat) {
    const std::string leaf = f.key.substr(f.key.rfind('.') + 1);
    EXPECT_NE(text.find(leaf + ":"), std::string::npos) << f.key;
  }
  EXPECT_NE(text.find("spread_angle_deg: 27.123456789"), std::string::npos) << text;
  EXPECT_NE(text.find("fitted: 27.1235 +- 0.31 deg"), std::string::npos) << text;
  EXPECT_NE(text.find("fitted: 23.4567 +- 0.05 m/s"), std::string::npos) << text;
}

}  // namespace
}  // namespace netcatch
