// netcatch/pursuit/runner.h — the closed pursuit loop (the `sim` layer shared by the CLI and Python):
// its results, RunPursuit (one trial), RunBatch (Monte Carlo trials) and the output writers. The
// loop itself is the stepping object PursuitSim of sim.h; RunPursuit runs it to the end with the
// TableLogger observer when logging.
//
// One run, in fixed steps (rates in scenario.h):
//   every estimation step: each pursuer's bearing sensor sees the true scene through its gimbal
//     camera (p_WCam = p_WB + R_WB dp_cam^B); the estimation network steps with all bearings;
//     the compare estimators (output.compare_estimators) step on the same bearings;
//   every control step: ground-station commands, mode events, the expected state (estimate +
//     formation slot, or a hover point), MPC u(0) + the separation safety term -> desired
//     acceleration and yaw; gimbal PID; envelope test in each shooter frame; armed pursuers fire
//     after the dwell; shots whose scoring window has passed are scored;
//   every physics step: SO(3) controller (attitude loop) and RK4 of every pursuer; the target moves.
// The run ends at `duration`, at the first verdict that ends the trial (fire.after_miss), or with a
// non-finite state (status non_finite), when a plug-in estimator fails (status estimator_error),
// or when a scorer's own shot fails (full_net: the shot's status, e.g. integrator_failure with
// CVODE's flag; the message names the shot; that verdict is not counted).
// The ground is z = 0 (pursuers cannot sink below it).
// Every random draw comes from a named stream of RngStreams(cfg.seed): same config + seed =>
// identical logs.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "netcatch/core/status.h"
#include "netcatch/pursuit/comms.h"
#include "netcatch/pursuit/estimators.h"
#include "netcatch/pursuit/scenario.h"

namespace netcatch::pursuit {

/// A log table: named columns, row-major doubles.
struct Table {
  std::vector<std::string> columns;
  std::vector<double> data;
  std::size_t rows() const { return columns.empty() ? 0 : data.size() / columns.size(); }
  void Row(std::initializer_list<double> v) { data.insert(data.end(), v.begin(), v.end()); }
  void Row(const std::vector<double>& v) { data.insert(data.end(), v.begin(), v.end()); }
  std::vector<double> Column(const std::string& name) const;  // throws std::out_of_range
};

struct RunEvent {
  double t = 0;
  int pursuer = -1;   // -1 = not a pursuer's
  std::string kind;   // command | mode | fire | verdict | separation
  std::string detail;
};

struct ShotOutcome {
  int shooter = 0;
  double t_fire = 0;         // s
  double t_verdict = 0;      // s, when the scorer's window ended
  ShotVerdict verdict;
  Vec3 p_S_estimate = Vec3::Zero();  // m, the estimate the decision used, in S at fire time
  Vec3 p_S_true = Vec3::Zero();      // m, the true target in S at fire time
};

struct PursuitResult {
  RunStatus status;
  std::uint64_t seed = 0;
  std::string verdict = "none";   // the best shot's: captured > grazed > missed; none (no shot scored)
  std::string scorer;             // which scorer gave the verdicts ("envelope": the envelope's opinion)
  double t_capture = -1;          // s, time of first contact of the capturing shot (-1 = none)
  double t_first_fire = -1;       // s
  int shots = 0;
  std::vector<ShotOutcome> shot_list;
  std::vector<RunEvent> events;
  std::vector<std::string> estimator_names;  // estimates.estimator index -> method
  Table pursuers, target, estimates, inputs, messages;
  Table decisions, decision_paths;  // output.decision_states (decision_log.h); empty otherwise
  nlohmann::json decision_header;   // its decisions.json
  double min_separation = 1e300;  // m, over all pursuer pairs and control steps
  std::vector<double> mean_position_error;  // m, per pursuer, primary estimator, once initialised
  double capturable_fraction = 0;  // -, control steps where at least one pursuer had the true target capturable
  CommsStats comms;
  double sim_seconds = 0, wall_seconds = 0, envelope_build_seconds = 0;
};

struct RunOptions {
  std::shared_ptr<const Envelope> envelope;  // built from cfg.fire when null
  bool log = true;                           // fill the tables (batches switch it off)
  std::string scenario_dir = ".";            // for relative waypoint files
  const std::atomic<bool>* cancel = nullptr; // stops the run (status timeout, message "cancelled") when set
  /// Called by RunPursuit with the fraction of `duration` simulated, every 1/200 of it (and at the
  /// end): a progress bar (`netcatch run`). It must not touch the run.
  std::function<void(double fraction)> progress;
  std::shared_ptr<EstimatorPlugin> estimator_plugin;  // estimation.method: python (estimators.h)
  int trial = 0;                             // the trial index the decision log records
};

/// Runs one trial: PursuitSim(cfg, opt) to the end, with a TableLogger when opt.log. Throws
/// ConfigError for settings that only fail when built (missing files, unavailable scorer); run
/// failures become the status.
PursuitResult RunPursuit(const PursuitScenario& cfg, const RunOptions& opt = {});

/// The run's summary as JSON (status, verdict, scorer, shots, times, errors, comms).
nlohmann::json SummaryJson(const PursuitResult& r);

/// Writes config.resolved.yaml, seed.txt, pursuers/target/estimates/inputs/messages.csv, events.csv,
/// log.npz and summary.json into dir (created).
void WritePursuitRun(const std::string& dir, const PursuitScenario& cfg, const PursuitResult& r);

/// Monte Carlo batch: trial i runs with seed cfg.seed + i, the envelope built once and shared.
struct BatchRow {
  int trial = 0;
  std::uint64_t seed = 0;
  std::string status;   // RunStatus::name() (complete | integrator_failure | non_finite | timeout |
                        // estimator_error), or error: the trial threw (message: what())
  std::string verdict;  // captured | grazed | missed | none
  std::string message;
  double t_capture = -1, t_first_fire = -1, min_separation = 0, mean_position_error = 0, wall_seconds = 0;
  int shots = 0;
};
struct BatchResult {
  std::vector<BatchRow> rows;
  int trials = 0, captures = 0, failed = 0, valid = 0;  // failed: rows whose status is not complete
  int grazed = 0, missed = 0, not_scored = 0;  // the completed trials' verdicts (captures above; none: no shot scored)
  double capture_rate = 0, ci_low = 0, ci_high = 0;  // Wilson 95 % over the valid (non-failed) trials
  double mean_time_to_capture = -1, mean_shots = 0;
  double wall_seconds = 0, envelope_build_seconds = 0;
  std::string scorer;
  int shots_captured = 0, shots_scored = 0;  // fired shots and those the scorer said captured
  int shots_pierced = 0;  // full_net: scored shots in which a thread reached the target's surface
  Table decisions, decision_paths;           // output.decision_states: every trial's (trial column)
  nlohmann::json decision_header;            // decisions.json (decision_log.h)
};
/// The batch row of one trial's result (status, verdict, times, shots, mean estimate error over the
/// pursuers with one); trial and seed are the caller's.
BatchRow ToBatchRow(const PursuitResult& r);
/// envelope: the one BuildEnvelope(cfg.fire, cfg.gun) gives, built once by the caller and shared by
/// several batches (netcatch.sweep keeps one per worker process); null: built here.
/// cancel (a wall limit, `netcatch batch --timeout`): once set, the running trials end with status
/// timeout ("cancelled") and the trials not started yet are rows with status timeout ("not started").
BatchResult RunBatch(const PursuitScenario& cfg, int trials, int jobs, const std::string& scenario_dir,
                     const std::function<void(int done, int total)>& progress = {},
                     std::shared_ptr<const Envelope> envelope = nullptr, const std::atomic<bool>* cancel = nullptr);
nlohmann::json BatchJson(const BatchResult& b);

}  // namespace netcatch::pursuit
