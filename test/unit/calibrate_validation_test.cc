// `netcatch net calibrate` recovers known launch parameters (issue 9 D5; label validation, run on
// the Release tree: each fit is 30-80 full net shots). The knot speed reaches the goal only with
// the netting centre's readings (RecoversTheWholeLaunchToTheGoalWithTheNettingCentre).
//
// The synthetic measurement is made with netcatch itself, independently of the fit's own figures:
// the true shot is run at 10 kHz output and read through the opening summary of `netcatch net`
// (opening.h SummariseOpening: the widest sample, its axial distance; corner_diagonal at sample
// times), while the fit models 1 kHz shots with the parabolic refinement of calibrate.h. The fit
// starts from the default scenario (data/scenarios/net_default.yaml, whatever the default net is)
// and the truth is that scenario with the launch moved by several of its scales.
//
// Tolerances: the goal, 2 % on speeds and 1 deg on the spread angle (and 5 % on the drag
// coefficient) for the parameters the measurement determines that well; and every error must lie
// within 3 of the reported 1-sigma uncertainties (stated sigmas of the size a film gives: 1 ms,
// 2 cm, 0.02 m^2, 1 cm), so a fit that lands elsewhere while claiming a small uncertainty fails.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "netcatch/net/calibrate.h"
#include "netcatch/net/net_shot.h"
#include "netcatch/net/opening.h"

namespace netcatch {
namespace {

NetShotConfig DefaultShot() { return LoadConfig<NetShotConfig>(DataDir() + "/scenarios/net_default.yaml", {}); }

// The synthetic measurement of `truth`: its opening read like a film at 10 kHz, corner
// separations (and, with `centre`, the netting centre's distance) every 20 ms up to about the
// widest mouth.
MeasuredShot Measure(const NetShotConfig& truth, const std::vector<std::string>& free, bool centre = false) {
  NetShotConfig fine = truth;
  fine.duration = 0.6;
  fine.output.rate_hz = 10000;
  const NetShotResult r = SimulateNet(fine);
  EXPECT_TRUE(r.status.ok()) << r.status.name();
  const auto h = OpeningHistory(r.model, r.trajectory, fine.launch.direction);
  const OpeningSummary s = SummariseOpening(h, OpeningMeter(r.model).nominal_area(), kDefaultPocketDepth);
  MeasuredShot m;
  m.measured.time_to_max_opening = s.t_at_max;
  const auto k_max = static_cast<std::size_t>(std::lround(s.t_at_max * fine.output.rate_hz));
  m.measured.distance_to_max_opening = MouthDistance(EdgeLoop(r.model), r.trajectory.at(k_max), fine.launch);
  m.measured.max_mouth_area = s.max_mouth_area;
  for (int k = 200; k <= std::lround(s.t_at_max * 10000); k += 200) {
    m.measured.corner_separation_times.push_back(h[k].t);
    m.measured.corner_separation.push_back(h[k].corner_diagonal);
    if (centre) {
      m.measured.centre_distance_times.push_back(h[k].t);
      m.measured.centre_distance.push_back(MouthDistance(CentreKnots(r.model), r.trajectory.at(k), fine.launch));
    }
  }
  m.sigma.time_to_max_opening = 1e-3;
  m.sigma.distance_to_max_opening = 0.02;
  m.sigma.max_mouth_area = 0.02;
  m.sigma.corner_separation = 0.01;
  if (centre) m.sigma.centre_distance = 0.01;
  m.fit.free = free;
  m.Validate();
  return m;
}

// goal: the keys held to the goal (the others only to their reported uncertainty).
void ExpectRecovered(const CalibrationResult& r, const NetShotConfig& truth, const std::vector<std::string>& goal) {
  EXPECT_TRUE(r.converged) << r.stop;
  EXPECT_TRUE(r.identified);
  for (const auto& p : r.params) {
    NetShotConfig t = truth;
    const double want = p.key == "launch.spread_angle_deg" ? t.launch.spread_angle_deg
                        : p.key == "launch.corner_speed"   ? t.launch.corner_speed
                        : p.key == "launch.speed"          ? t.launch.speed
                                                           : t.net.drag_coefficient;
    const double err = p.value - want;
    std::printf("  %-24s true %9.5g start %9.5g fitted %9.5g  error %+.3g (%+.3g %%)  sigma %.3g\n", p.key.c_str(),
                want, p.start, p.value, err, 100 * err / want, p.sigma);
    const bool held = std::find(goal.begin(), goal.end(), p.key) != goal.end();
    if (held) {
      const double tol = p.key == "launch.spread_angle_deg" ? 1.0
                         : p.key == "net.drag_coefficient"  ? 0.05 * want
                                                            : 0.02 * want;
      EXPECT_LT(std::abs(err), tol) << p.key;
    }
    EXPECT_LT(std::abs(err), 3 * p.sigma) << p.key << ": the error is not covered by the reported uncertainty";
    EXPECT_FALSE(p.at_bound) << p.key;
  }
  std::printf("  chi^2 %.3g -> %.3g, %d shots, %d iterations, %.2f s of shots: %s\n", r.chi2_start, r.chi2, r.shots,
              r.iterations, r.seconds, r.stop.c_str());
  // The measured shot is one draw of the model's jitter (a 10 kHz shot integrates with another
  // step, so it is another draw): chi^2 is about dof when the sigmas are right; far above says
  // the fit did not reach the truth's valley or the jitter is underestimated.
  EXPECT_LT(r.chi2, 3.0 * r.dof + 3.0);
}

NetShotConfig Moved(const NetShotConfig& start) {
  NetShotConfig truth = start;
  truth.launch.spread_angle_deg = start.launch.spread_angle_deg + 3.0;
  truth.launch.corner_speed = start.launch.corner_speed * 1.06;
  truth.launch.speed = start.launch.speed * 0.95;
  return truth;
}

TEST(Calibrate, RecoversSpreadAndCornerSpeedOfTheDefaultNet) {
  // The knot speed known (a chronograph at the muzzle), the corner launch fitted.
  const NetShotConfig start = DefaultShot();
  NetShotConfig truth = Moved(start);
  truth.launch.speed = start.launch.speed;
  const std::vector<std::string> free{"launch.spread_angle_deg", "launch.corner_speed"};
  const CalibrationResult r = CalibrateLaunch(start, Measure(truth, free));
  ExpectRecovered(r, truth, free);
  // Started elsewhere, the fit must have moved: the start is far outside the sigmas.
  EXPECT_GT(r.chi2_start, 100.0);
}

TEST(Calibrate, RecoversTheWholeLaunchWithinItsUncertainty) {
  // All three launch parameters free: the spread and the corner speed to the goal; the knot speed
  // (seen mainly through the mouth's distance, ~2.5 % 1-sigma with these sigmas) to its
  // reported uncertainty only.
  const NetShotConfig start = DefaultShot();
  const NetShotConfig truth = Moved(start);
  const CalibrationResult r =
      CalibrateLaunch(start, Measure(truth, {"launch.spread_angle_deg", "launch.corner_speed", "launch.speed"}));
  ExpectRecovered(r, truth, {"launch.spread_angle_deg", "launch.corner_speed"});
}

TEST(Calibrate, RecoversTheWholeLaunchToTheGoalWithTheNettingCentre) {
  // The same truth with the netting centre's distance read at the corner times (1 cm, as the
  // corners): the knot speed moves that figure ~t metres per m/s, so it is held to the goal too.
  const NetShotConfig start = DefaultShot();
  const NetShotConfig truth = Moved(start);
  const std::vector<std::string> free{"launch.spread_angle_deg", "launch.corner_speed", "launch.speed"};
  const CalibrationResult r = CalibrateLaunch(start, Measure(truth, free, /*centre=*/true));
  ExpectRecovered(r, truth, free);
}

TEST(Calibrate, RecoversTheDragCoefficientWithTheLaunch) {
  // Air drag on (whatever the default net's drag is): fit the drag coefficient with the spread
  // and the corner speed; the knot speed is known.
  NetShotConfig start = DefaultShot();
  start.net.drag_model = "air";
  start.net.drag_coefficient = 1.2;
  NetShotConfig truth = start;
  truth.net.drag_coefficient = 0.9;
  truth.launch.spread_angle_deg = start.launch.spread_angle_deg - 2.0;
  truth.launch.corner_speed = start.launch.corner_speed * 1.04;
  const std::vector<std::string> free{"launch.spread_angle_deg", "launch.corner_speed", "net.drag_coefficient"};
  const CalibrationResult r = CalibrateLaunch(start, Measure(truth, free));
  ExpectRecovered(r, truth, free);
}

}  // namespace
}  // namespace netcatch
