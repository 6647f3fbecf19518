// netcatch/pursuit/sim.h — the closed pursuit loop as a stepping simulation object.
//
// PursuitSim is the one implementation of a pursuit trial: `netcatch run`, `netcatch batch`
// (RunPursuit / RunBatch in runner.h), Python's netcatch.PursuitSim and the Dask sweeps all step
// this object. One Step() is one control step (the story of a step is in runner.h):
//
//   t = step_index() / control_hz
//   cancel? -> status timeout;  separation bookkeeping;  shots whose window is over are scored
//   (a shot whose scorer simulation failed gives the trial that status and ends it);
//   a trial that is over (captured, or fire.after_miss: end) with no shot pending ends here;
//   ground-station commands due at t (scripted modes.commands, then injected Command()s);
//   every estimation step: bearings, every estimation network steps  -> observers' OnEstimation;
//   control of every pursuer (modes, formation + MPC + safety, gimbal, envelope test, fire)
//                                                                      -> observers' OnControl;
//   t == duration -> the run ends; else wind gust, physics (k_pc substeps of RK4 + attitude loop,
//   the target moves) to t + 1/control_hz; a non-finite state ends the run (status non_finite).
//
// During the observer callbacks every accessor shows the state at t (vehicles, target, estimates,
// the pursuers' control outputs of this step). Between steps they show the state at time(), the
// start of the next step. Finish() scores the shots still in flight (on what was recorded) and
// fills the result's totals; it is called by RunUntil() when the run ends and is idempotent.
//
// Observers (PursuitObserver) are how a run is logged or inspected: TableLogger (below) fills the
// CSV/NPZ tables of `netcatch run`; other engineers add their own (decision-state logging, ...).
// Rules: observers are called on the simulation's thread, in the order they were added; they read
// the simulation through its const accessors and never change it; they must outlive the run. An
// observer that throws aborts the run (the exception propagates out of Step()).
//
// Same config + seed => identical steps: observers and accessors draw no random numbers. Injected
// commands (Command, SetTargetWaypoint) are part of the run's inputs: a run with injections is
// reproducible only with the same injections at the same steps.
#pragma once

#include <chrono>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "netcatch/core/rng.h"
#include "netcatch/pursuit/estimators.h"
#include "netcatch/pursuit/formation.h"
#include "netcatch/pursuit/gimbal.h"
#include "netcatch/pursuit/modes.h"
#include "netcatch/pursuit/mpc.h"
#include "netcatch/pursuit/quadrotor.h"
#include "netcatch/pursuit/runner.h"
#include "netcatch/pursuit/so3_controller.h"

namespace netcatch::pursuit {

class PursuitSim;

/// Hooks into a running PursuitSim. Every hook has an empty default; see the header comment for
/// when each is called and the rules observers keep.
class PursuitObserver {
 public:
  virtual ~PursuitObserver() = default;
  /// After an estimation step: bearings measured, every estimation network stepped (time() = t).
  virtual void OnEstimation(const PursuitSim&) {}
  /// After the control step of every pursuer (modes, guidance, gimbal, fire decision), before
  /// physics: every accessor shows the state at t = time().
  virtual void OnControl(const PursuitSim&) {}
  /// An event was appended to result().events (command, mode, fire, verdict, separation).
  virtual void OnEvent(const PursuitSim&, const RunEvent&) {}
  /// A shot was scored (appended to result().shot_list).
  virtual void OnShot(const PursuitSim&, const ShotOutcome&) {}
  /// The run has ended and Finish() filled the result's totals.
  virtual void OnFinish(const PursuitSim&) {}
};

/// One pursuer as the loop carries it between control steps. After a control step the fields
/// marked "control" hold that step's outputs.
struct PursuerState {
  QuadState s;                       // true vehicle state (world; m, m/s, body rates rad/s, thrust N)
  ModeMachine modes;                 // active / commanded mode
  FireDecision fire;                 // dwell timer of the envelope test
  Vec3 hold_p = Vec3::Zero();        // m, hover point of hold / search / takeoff
  double hold_yaw = 0;               // rad, heading held there
  Vec3 a_des = Vec3::Zero();         // control: m/s^2, desired acceleration (MPC + safety, limited)
  double yaw_des = 0;                // control: rad, desired heading
  Vec3 slot_p = Vec3::Zero();        // control: m, expected position x_exp(0) (formation slot or hold point)
  double gimbal_error = 0;           // control: rad, optical axis vs true bearing
  bool capturable_est = false;       // control: envelope test on the pursuer's estimate
  bool capturable_true = false;      // control: envelope test on the true target
  bool armed = false;                // control: capture mode, net on board, trial not over
  double capt_since;                 // s, since when the decision state has been capturable (kNever: not)
  double last_detection;             // s, time of the last valid own bearing (kNever: none)
  Vec3 last_g = Vec3::UnitX();       // unit bearing of that detection, world
  double initialised_since;          // s, first step the primary estimate was initialised (kNever: not yet)
  bool fired = false;                // fired this control step (mode event at the next one)
  bool has_net = true;               // the gun still holds its net
  QuadCommand last_cmd;              // attitude loop's last command (thrust N, moments N m)
  double err_sum = 0;                // m, sum of primary-estimate position errors (for the summary)
  long err_n = 0;

  static constexpr double kNever = -1e300;
  PursuerState() : capt_since(kNever), last_detection(kNever), initialised_since(kNever) {}
  /// Seconds capturable so far (0 when not capturable) at time t.
  double Dwell(double t) const { return capt_since == kNever ? 0.0 : t - capt_since; }
};

/// The closed loop of one trial, stepped from outside. Not copyable; one thread at a time.
class PursuitSim {
 public:
  /// Builds every module (envelope unless opt.envelope is given, scorer, vehicles, sensors,
  /// estimation networks, target motion) at t = 0. Throws ConfigError for settings that only fail
  /// when built (missing files, unavailable scorer, estimation.method python without a plug-in).
  explicit PursuitSim(const PursuitScenario& cfg, const RunOptions& opt = {});
  ~PursuitSim();
  PursuitSim(const PursuitSim&) = delete;
  PursuitSim& operator=(const PursuitSim&) = delete;

  /// Observers are not owned; add them before the first Step().
  void AddObserver(PursuitObserver* o) { observers_.push_back(o); }

  /// One control step (see the header comment). Returns false once the run has ended (then Step()
  /// does nothing more). Exceptions of a plug-in estimator (EstimatorError) end the run with status
  /// estimator_error; other exceptions propagate.
  bool Step();
  /// Steps while the run goes on and time() < t_end (s; a step that starts before t_end is taken).
  /// Calls Finish() when the run has ended. Returns true while the run goes on.
  bool RunUntil(double t_end);
  /// Runs to the end and finishes: RunUntil(infinity).
  void Run();
  /// Scores the shots still in flight, fills status.t_reached, sim/wall seconds, estimate errors,
  /// comms counters; tells the observers. Idempotent; ends the run if it was still going.
  const PursuitResult& Finish();

  // --- Commands from outside (Python stepping, tools). Applied at the next control step.
  /// A ground-station mode command for the listed pursuers (empty = all), processed after the
  /// scripted commands due at that step (same event log and rules: capture without a net -> surround).
  void Command(Mode mode, const std::vector<int>& pursuers = {});
  /// From the next physics step on the target flies to p_W (m, world) and hovers there: a point mass
  /// accelerating at most target.a_max, its speed limited to `speed` (m/s), braking to arrive.
  void SetTargetWaypoint(const Vec3& p_W, double speed);

  // --- State (see the header comment for which instant it shows).
  double time() const { return t_; }                   // s
  long step_index() const { return step_; }            // control steps taken
  long total_steps() const { return steps_; }          // the last step's index (duration * control_hz)
  bool finished() const { return ended_; }
  int num_pursuers() const { return n_; }
  const PursuerState& pursuer(int i) const { return pr_.at(i); }
  const Gimbal& gimbal(int i) const { return gimbals_.at(i); }
  const TargetState& target() const;                   // true target state
  /// Estimation network k (0 = the primary `estimation.method`, 1.. = output.compare_estimators).
  const CooperativeEstimationNetwork& network(std::size_t k = 0) const { return *nets_.at(k); }
  std::size_t num_networks() const { return nets_.size(); }
  /// Each pursuer's bearing of the last estimation step.
  const std::vector<Bearing>& bearings() const { return bearings_; }
  /// Summary so far: status, events, shots, verdict; totals after Finish().
  const PursuitResult& result() const { return res_; }
  const PursuitScenario& config() const { return cfg_; }
  const Envelope& envelope() const { return *env_; }
  double control_dt() const { return dt_c_; }          // s
  /// The wind of the last physics interval (m/s, world: wind.mean + the gust).
  Vec3 wind() const { return ToVec(cfg_.wind.mean) + gust_; }
  double estimation_dt() const { return dt_e_; }       // s

 private:
  struct PendingShot {
    ShotRecord rec;
    double t_end = 0;
    Vec3 p_S_est = Vec3::Zero();
  };
  void Event(double t, int who, const std::string& kind, const std::string& detail);
  void OnEnter(PursuerState& p);
  void ScoreShot(const PendingShot& sh, double t_now, const std::string& note);
  void ApplyCommand(const ModeCommand& mc, double t);
  void Estimate(double t);
  void Control(double t);
  void Physics(double t);
  void End() { ended_ = true; }

  PursuitScenario cfg_;
  RunOptions opt_;
  PursuitResult res_;
  std::vector<PursuitObserver*> observers_;
  int n_ = 0;
  double g_ = 9.81;
  std::chrono::steady_clock::time_point wall0_;

  std::shared_ptr<const Envelope> env_;
  std::unique_ptr<ShotScorer> scorer_;
  std::unique_ptr<Quadrotor> quad_;
  std::unique_ptr<So3Controller> ctrl_;
  std::unique_ptr<AnalyticMpc> mpc_;
  std::unique_ptr<Formation> form_;
  std::vector<ModeCommand> commands_;
  std::vector<ModeCommand> injected_;
  RngStreams streams_;
  std::mt19937_64 rng_sense_, rng_comms_, rng_wind_;
  std::unique_ptr<TargetMotion> target_;
  std::unique_ptr<TargetMotion> next_target_;  // SetTargetWaypoint: takes over at the next physics step
  std::vector<std::unique_ptr<BearingSensor>> sensors_;
  std::vector<std::unique_ptr<CooperativeEstimationNetwork>> nets_;
  std::vector<std::mt19937_64> net_rngs_;
  std::vector<PursuerState> pr_;
  std::vector<Gimbal> gimbals_;

  int k_pc_ = 1, k_ce_ = 1;
  double dt_c_ = 0, dt_p_ = 0, dt_e_ = 0;
  long steps_ = 0, step_ = 0;
  Vec3 gust_ = Vec3::Zero();
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::vector<PendingShot> pending_;
  std::vector<Bearing> bearings_;
  std::vector<Vec3> ps_, vs_;
  std::size_t next_cmd_ = 0;
  bool trial_over_ = false, ended_ = false, finished_ = false;
  long capturable_steps_ = 0, control_steps_ = 0;
  double t_ = 0;
  TargetState ts_;  // the target at the start of the current step
};

/// The observer that fills the log tables of `netcatch run` (pursuers, target, estimates, inputs,
/// messages; columns in runner.cc) — RunPursuit adds it when RunOptions::log is set.
class TableLogger final : public PursuitObserver {
 public:
  TableLogger();  // sets the tables' columns; every callback appends rows
  void OnEstimation(const PursuitSim& sim) override;
  void OnControl(const PursuitSim& sim) override;
  /// Moves the tables into r (r.pursuers, r.target, r.estimates, r.inputs, r.messages).
  void MoveInto(PursuitResult& r);

  Table pursuers, target, estimates, inputs, messages;
};

}  // namespace netcatch::pursuit
