// PursuitSim (pursuit/sim.h), the stepping pursuit loop: stepping with observers equals
// RunPursuit bit for bit, observers see every step and event, injected commands act at the next
// step, a commanded target waypoint is reached, an estimator plug-in behind the C++ interface gives
// the built-in estimator's estimates exactly, and a failing plug-in ends the run with a status; a
// finitely diverging vehicle ends it non_finite (QuadState::Bounded, core/state_bound.h).
// The size guard's cost model (trial_cost.h): its parts timed apart and combined as it says.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <stdexcept>

#include <gtest/gtest.h>

#include "netcatch/core/state_bound.h"
#include "netcatch/pursuit/quadrotor.h"
#include "netcatch/pursuit/sim.h"
#include "netcatch/pursuit/trial_cost.h"

namespace netcatch::pursuit {
namespace {

PursuitScenario Short(const std::vector<std::string>& extra = {}) {
  std::vector<std::string> ov = {"duration=5", "modes.commands=[\"0 search\", \"1 surround\", \"3 capture\"]",
                                 "scorer.kind=envelope"};
  ov.insert(ov.end(), extra.begin(), extra.end());
  return LoadPursuitScenario("paper_sim", ov).cfg;
}

// Counts what an observer is told.
struct Counter final : PursuitObserver {
  long estimation = 0, control = 0, events = 0, shots = 0, finish = 0;
  double last_t = -1;
  bool monotone = true;
  void OnEstimation(const PursuitSim&) override { ++estimation; }
  void OnControl(const PursuitSim& s) override {
    ++control;
    monotone = monotone && s.time() > last_t;
    last_t = s.time();
  }
  void OnEvent(const PursuitSim&, const RunEvent&) override { ++events; }
  void OnShot(const PursuitSim&, const ShotOutcome&) override { ++shots; }
  void OnFinish(const PursuitSim&) override { ++finish; }
};

TEST(PursuitSim, SteppingWithTheTableLoggerEqualsRunPursuit) {
  const PursuitScenario cfg = Short();
  const PursuitResult ref = RunPursuit(cfg);
  PursuitSim sim(cfg);
  TableLogger log;
  Counter count;
  sim.AddObserver(&log);
  sim.AddObserver(&count);
  long steps = 0;
  while (sim.Step()) ++steps;
  const PursuitResult& r = sim.Finish();
  EXPECT_EQ(steps, sim.total_steps());
  EXPECT_EQ(count.control, sim.total_steps() + 1);  // steps 0 .. duration * control_hz
  EXPECT_EQ(count.estimation, sim.total_steps() / 5 + 1);
  EXPECT_EQ(count.events, static_cast<long>(r.events.size()));
  EXPECT_EQ(count.shots, static_cast<long>(r.shot_list.size()));
  EXPECT_EQ(count.finish, 1);
  EXPECT_TRUE(count.monotone);
  sim.Finish();  // idempotent
  EXPECT_EQ(count.finish, 1);
  EXPECT_EQ(log.pursuers.data, ref.pursuers.data);
  EXPECT_EQ(log.estimates.data, ref.estimates.data);
  EXPECT_EQ(log.inputs.data, ref.inputs.data);
  EXPECT_EQ(log.messages.data, ref.messages.data);
  EXPECT_EQ(log.target.data, ref.target.data);
  EXPECT_EQ(SummaryJson(r), SummaryJson(ref));
  EXPECT_FALSE(sim.Step());
}

TEST(PursuitSim, RunUntilStopsAtTheRequestedTime) {
  PursuitSim sim(Short());
  EXPECT_TRUE(sim.RunUntil(1.0));
  EXPECT_NEAR(sim.time(), 1.0, 1e-12);
  EXPECT_EQ(sim.step_index(), 50);
  sim.Run();
  EXPECT_TRUE(sim.finished());
  EXPECT_NEAR(sim.result().status.t_reached, 5.0, 1e-12);
}

TEST(PursuitSim, InjectedCommandActsAtTheNextStep) {
  PursuitSim sim(Short({"modes.commands=[\"0 hold\"]"}));
  sim.RunUntil(0.2);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(sim.pursuer(i).modes.active(), Mode::kHold);
  sim.Command(Mode::kTakeoff, {2});
  EXPECT_EQ(sim.pursuer(2).modes.active(), Mode::kHold);  // queued, not applied yet
  sim.Step();
  EXPECT_EQ(sim.pursuer(2).modes.active(), Mode::kTakeoff);
  EXPECT_EQ(sim.pursuer(1).modes.active(), Mode::kHold);
  EXPECT_THROW(sim.Command(Mode::kHold, {7}), std::out_of_range);
  // Take-off climbs pursuer 2 only.
  const double z0 = sim.pursuer(2).s.p.z(), z1 = sim.pursuer(1).s.p.z();
  sim.RunUntil(3.0);
  EXPECT_GT(sim.pursuer(2).s.p.z(), z0 + 2.0);
  EXPECT_NEAR(sim.pursuer(1).s.p.z(), z1, 0.5);
}

TEST(PursuitSim, CommandedTargetWaypointIsReachedWithinTheLimits) {
  PursuitSim sim(Short({"duration=30", "modes.commands=[\"0 hold\"]"}));
  const Vec3 goal(4, -6, 14);
  sim.SetTargetWaypoint(goal, 2.5);
  // The target starts on its 3 m/s circle: it brakes to the commanded speed (a_max 1 m/s^2, a 0.5 s
  // response), then never exceeds it.
  double vmax = 0, amax = 0;
  while (sim.Step()) {
    if (sim.time() > 3.0) vmax = std::max(vmax, sim.target().v.norm());
    amax = std::max(amax, sim.target().a.norm());
  }
  EXPECT_LT((sim.target().p - goal).norm(), 0.05);
  EXPECT_LT(sim.target().v.norm(), 0.05);
  EXPECT_LE(vmax, 2.5 + 1e-9);
  EXPECT_LE(amax, sim.config().target.motion.a_max + 1e-12);
  EXPECT_THROW(sim.SetTargetWaypoint(goal, 0.0), std::invalid_argument);
}

// A plug-in that wraps the built-in Kalman estimator: method python must then equal method plkf.
std::shared_ptr<EstimatorPlugin> KalmanPlugin(const EstimationParams& p) {
  auto plugin = std::make_shared<EstimatorPlugin>();
  plugin->make = [p](int) { return MakeKalmanEstimator(p, 0.0); };
  return plugin;
}

TEST(PursuitSim, EstimatorPluginBehindTheInterfaceEqualsTheBuiltIn) {
  const PursuitResult ref = RunPursuit(Short({"estimation.method=plkf"}));
  const PursuitScenario cfg = Short({"estimation.method=python"});
  RunOptions o;
  o.estimator_plugin = KalmanPlugin(cfg.estimation);
  const PursuitResult r = RunPursuit(cfg, o);
  EXPECT_EQ(r.estimates.data, ref.estimates.data);
  EXPECT_EQ(r.pursuers.data, ref.pursuers.data);
  // Without a plug-in, method python is a config error naming the key.
  try {
    RunPursuit(cfg);
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "estimation.method");
  }
}

class Failing final : public PursuerEstimator {
 public:
  void Initialise(const Vec6& x0, const Mat6&) override { x_ = x0; }
  void Predict(double) override { throw EstimatorError("planted: predict failed"); }
  void Update(const std::vector<PseudoLinearInput>&, const std::vector<Vec6>&) override {}
  const Vec6& State() const override { return x_; }
  Mat6 Covariance() const override { return Mat6::Identity(); }

 private:
  Vec6 x_ = Vec6::Zero();
};

// A motor lag just under RK4's stability limit on the 2 ms physics step (h / tau = 2.80 > 2.785)
// diverges finitely: the thrust error grows ~1 % per step, then through the attitude loop far faster.
// A finiteness-only check let this 1.3 s run end "complete" with pursuers at 1.6e16 m/s (main
// ba67612); the bounded check (core/state_bound.h) ends it non_finite within the control step in
// which a rate or actuator first passes 1e6, and the logs it keeps are of the states before.
TEST(PursuitSim, FinitelyDivergingVehicleEndsNonFinite) {
  const PursuitScenario cfg = Short({"duration=1.3", "pursuers.vehicle.motor_time_constant=0.000715"});
  const PursuitResult r = RunPursuit(cfg);
  EXPECT_EQ(r.status.code, RunStatus::Code::kNonFinite) << r.status.message;
  EXPECT_EQ(r.status.message, kVehicleStateBoundFailure);
  EXPECT_LT(r.status.t_reached, 1.3);
  // Logged rates and thrusts: below the bound (the state that crossed it is not logged) or, at
  // most, the one control step past it (10 physics steps at the growth above).
  double worst = 0;
  for (const char* c : {"vx", "vy", "vz", "wx", "wy", "wz", "thrust"})
    for (double x : r.pursuers.Column(c)) worst = std::max(worst, std::fabs(x));
  EXPECT_GT(worst, 1e3) << "the run was meant to diverge";
  EXPECT_LT(worst, 1e8);
  // The same scenario with a stable lag (h / tau = 2.67) completes: the bound is not a limit on
  // what a sound vehicle does.
  const PursuitResult ok = RunPursuit(Short({"duration=1.3", "pursuers.vehicle.motor_time_constant=0.00075"}));
  EXPECT_EQ(ok.status.code, RunStatus::Code::kComplete) << ok.status.message;
}

TEST(QuadState, BoundedChecksRatesAndActuatorsButOnlyTheFinitenessOfThePosition) {
  QuadState s;
  s.p = Vec3(3e7, -2e7, 10);  // a scenario placed far from the origin is fine
  s.v = Vec3(10, 0, 0);
  s.f = 20;
  EXPECT_TRUE(s.Bounded());
  QuadState a = s;
  a.p.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(a.Bounded());
  QuadState b = s;
  b.v.y() = 2e6;
  EXPECT_FALSE(b.Bounded());
  QuadState c = s;
  c.w.z() = -2e6;
  EXPECT_FALSE(c.Bounded());
  QuadState d = s;
  d.f = 2e6;
  EXPECT_FALSE(d.Bounded());
  QuadState e = s;
  e.tau.x() = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(e.Bounded());
}

TEST(PursuitSim, FailingPluginEndsTheRunWithStatusEstimatorError) {
  const PursuitScenario cfg = Short({"estimation.method=python"});
  RunOptions o;
  o.estimator_plugin = std::make_shared<EstimatorPlugin>();
  o.estimator_plugin->make = [](int) { return std::make_unique<Failing>(); };
  const PursuitResult r = RunPursuit(cfg, o);
  EXPECT_EQ(r.status.name(), "estimator_error");
  EXPECT_EQ(r.status.message, "planted: predict failed");
  EXPECT_LT(r.status.t_reached, 5.0);
  EXPECT_GT(r.status.t_reached, 0.0);
  EXPECT_EQ(ToBatchRow(r).status, "estimator_error");
}

// The cost model's arithmetic (issue 13 D2), without a clock: the injected timer runs each part for
// real and charges it scripted seconds, so the test sees exactly how the parts are measured and
// combined. Fails when set-up and loop are summed and scaled by the duration (the flaw of the first
// guard: set-up counted once per simulated second), when the probe is not min(duration, 1) s long,
// when a part is timed twice or not at all, or when the shots are left out.
TEST(TrialCost, PartsAreTimedApartAndCombinedAsTheModelSays) {
  const std::map<std::string, double> charge = {{"setup", 0.25}, {"loop", 0.5}, {"shot", 2.0}};
  for (const double duration : {5.0, 0.4}) {
    SCOPED_TRACE(duration);
    const PursuitScenario cfg = Short({"duration=" + std::to_string(duration)});
    std::map<std::string, int> calls;
    const TrialCost c = MeasureTrialCost(cfg, nullptr, ".", [&](const char* what, const std::function<void()>& work) {
      work();
      ++calls[what];
      return charge.at(what);
    });
    // "3 capture" arms paper_sim's 4 pursuers (one net each) in a 5 s trial, none in a 0.4 s one,
    // which times no shot.
    const int shots = duration > 3 ? 4 : 0;
    EXPECT_EQ(c.max_shots, shots);
    EXPECT_EQ(calls["setup"], 1);
    EXPECT_EQ(calls["loop"], 1);
    EXPECT_EQ(calls["shot"], shots > 0 ? 1 : 0);
    EXPECT_EQ(calls.size(), 3u);  // no other part
    EXPECT_DOUBLE_EQ(c.setup_seconds, 0.25);
    // The probe flew min(duration, 1) s: 0.5 s charged for 1 s, or for 0.4 s.
    EXPECT_NEAR(c.seconds_per_sim_second, 0.5 / std::min(duration, 1.0), 1e-9);
    EXPECT_DOUBLE_EQ(c.seconds_per_shot, shots > 0 ? 2.0 : 0.0);
    // 10 more simulated seconds cost 10 x the loop only; the set-up and shots once per trial.
    EXPECT_NEAR(c.Trial(50) - c.Trial(40), 10 * c.seconds_per_sim_second, 1e-9);
    EXPECT_NEAR(c.Trial(0), 0.25 + shots * 2.0, 1e-12);
    // A batch: trials x trial(D) of CPU over min(jobs, trials, cores) threads.
    const BatchCost b = EstimateBatch(c, 10, 40, 4, 2);
    EXPECT_EQ(b.threads, 2);
    EXPECT_NEAR(b.cpu_seconds, 10 * (0.25 + 40 * c.seconds_per_sim_second + shots * 2.0), 1e-9);
    EXPECT_NEAR(b.wall_seconds, b.cpu_seconds / 2, 1e-12);
    EXPECT_EQ(EstimateBatch(c, 1, 40, 8, 2).threads, 1);
    EXPECT_EQ(EstimateBatch(c, 0, 40, 8, 2).cpu_seconds, 0);
  }
}

// Only a pursuer the script puts in mode capture can fire its one net.
TEST(TrialCost, ArmablePursuersAreThoseTheScriptCommandsToCapture) {
  EXPECT_EQ(ArmablePursuers(Short({"modes.commands=[\"0 surround\"]"})), 0);
  EXPECT_EQ(ArmablePursuers(Short({"modes.commands=[\"0 surround\", \"2 capture 0,2\", \"3 capture 2\"]"})), 2);
  EXPECT_EQ(ArmablePursuers(Short({"modes.commands=[\"1 capture 1\", \"4 capture\"]"})), 4);
  EXPECT_EQ(ArmablePursuers(Short({"modes.commands=[\"1 capture 1\", \"5 capture\"]"})), 1);  // at the end: too late
}

// The timed shot is one the decision would fire: the static test holds for it and the envelope
// scorer captures it.
TEST(TrialCost, RepresentativeShotIsCapturable) {
  const PursuitScenario cfg = Short();
  const Envelope env = BuildEnvelope(cfg.fire, cfg.gun);
  const ShotRecord rec = RepresentativeShot(cfg, env, 1.0);
  ASSERT_EQ(rec.target.size(), 2u);
  EXPECT_TRUE(Capturable(env, "static", rec.frame, rec.shooter_state.R_WB, rec.target.front().p, rec.target.front().v));
  ScorerParams p;
  p.kind = "envelope";
  EXPECT_EQ(MakeShotScorer(p, env)->Score(rec).kind, ShotVerdict::Kind::kCaptured);
}

}  // namespace
}  // namespace netcatch::pursuit
