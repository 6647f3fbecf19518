// netcatch/net/shot_cost.h — what one explicit net shot will cost before it runs (issue 13 D2), and
// the --quiet size limit every command that flies a net from a user config applies (net, shoot,
// shoot map, envelope build, envelope validate, envelope replay): one concept, one place.
//
// The explicit shot's cost is predictable: nodes x steps at ~11 ns per node-step (symplectic Euler,
// README integrator table: 0.059 s for 365 nodes x 15,000 steps; RK4 4x), 24 ns beyond the caches
// (measured: 1,000,004 nodes x 5,148 steps took 124 s of CPU). The step is the explicit step
// (solver.fixed_step or its stability limit, fixed_step.h) shortened to divide the output interval
// (DriveFixedSteps), so output.rate_hz above the step's own rate adds steps. Contact (shoot) and
// output recording come on top: for a shot at a target the figure is the net's part, a lower bound.
// CVODE's and Bullet's step counts are not known in advance: not predicted (their progress lines
// extrapolate instead).
//
// Under --quiet nobody sees an estimate or progress, so a shot estimated above kQuietShotLimit
// is bad input (exit 2) naming the factor that makes it large against the default shot (duration,
// net.nodes_per_side, the step, output.rate_hz), unless solver.timeout bounds its wall time.
// The fuzz run found these hanging silently: net.nodes_per_side = 1000 in `envelope build`
// (1e6 nodes, 124 s for 0.01 s of flight), a damping ratio of 50000 in `shoot` (before the step floor).
// Only the shot's size is judged: a command's count of shots (grid nodes, draws) is the user's
// explicit choice and shows in its progress.
#pragma once

#include <string>
#include <vector>

#include "netcatch/net/net_config.h"
#include "netcatch/net/split_damping.h"

namespace netcatch {

/// s of CPU for one shot, ~1 min: 1000x the drag-free net's 1 s shot (0.06 s), ~240x the default net's in air
/// (0.25 s, 2026-12-25).
inline constexpr double kQuietShotLimit = 60;

/// Upper bound (Hz) of a scored shot's output rate (validation.output_rate_hz, the loop's
/// scorer.rate_hz): their samples feed the hold test and the crossing gauges, which need ~200 Hz
/// (the defaults). 1e4 Hz is just below the rate of the default net's explicit step (6.7e-5 s, 1.5e4 Hz;
/// 15 steps per 1000 Hz sample): above it the samples soon come closer than a step and force it
/// down to the output interval (DriveFixedSteps), and a replay's nodes.npz grows with the rate:
/// 1e6 Hz made `envelope replay` of a 0.3 s truth shot record 2.6 GB of node samples (a fuzz hang;
/// measured 1e5 Hz: 4.6 s wall and 0.9 GB, 1e4 Hz: 0.9 s and 0.16 GB, 200 Hz: 0.8 s).
inline constexpr double kMaxScoredShotRateHz = 1e4;
inline constexpr const char* kMaxScoredShotRateWhy =
    "a scored shot's samples need ~200 Hz; above 1e4 Hz they come closer than the net's explicit step";

/// One application of the split damping stage's C (split_damping.h: the velocities of the impulses
/// and the thread stretch rates, ~5.5 ns per node) in symplectic Euler steps of the same net (the
/// kick's forces without the dashpot and the fused kick-drift, ~11 ns per node). Measured 2026-12-25
/// (NetDynamics::ForcesSoA against ForcesSoA + SplitDamping::AddStageForces, 20,000 calls each, the
/// physical default net, data/nets/default.yaml, 365 nodes, release, load ~5, three rounds): 0.33-0.73,
/// 1.9-2.9 us per application against 4.0-5.7 us per force evaluation, at 6 and at 60 applications per step.
inline constexpr double kSplitStageApplicationCost = 0.5;

struct ShotCost {
  bool predictable = false;  // solver.method explicit
  int nodes = 0;
  double steps = 0;          // fixed steps over `duration`
  double step = 0;           // s, the step taken (divides the output interval)
  double cpu_seconds = 0;    // predicted CPU of the net's integration
  // solver.damping split (split_damping.h): C applications per step of the damping stage (0
  // otherwise); each step then costs 1 + kSplitStageApplicationCost x this plain steps.
  double stage_applications = 0;
  std::string what;          // "shot: N nodes x S steps of H s"
  // The factor that makes the shot large against the default shot (NetShotConfig{}): one of
  // "duration", "net.nodes_per_side", "solver.fixed_step", "net" (the auto step: its stability
  // limit, set by the net's parameters), "solver.damping" (the split stage's work per step, set by
  // the net's damping and stiffness), "output.rate_hz"; and its value as given.
  std::string factor, value;
};

/// The predicted cost of cfg's net shot (explicit methods; otherwise predictable = false).
ShotCost EstimateShotCost(const NetShotConfig& cfg);

/// The keys that set the explicit step's stability limit (fixed_step.h AutoFixedStep) of cfg's net,
/// each with its value and default, those changed from their default (the likely fault) first, and
/// why in words. Damping or stiffness: zeta = beta w / 2 grows with both, so the cause is the factor
/// further from the default net's: damping (net.damping_ratio, net.first_natural_frequency) or the
/// stiffest thread at the fastest node (a corner thread's or a grid thread's lengths, masses,
/// densities, E, r). Used by the step's floor (NetShotConfig::Validate) and the --quiet limit.
struct StepKey {
  std::string name, value, default_value;
};
struct StepCause {
  std::vector<StepKey> keys;
  std::string why;
};
/// split_stage: the cause of the split damping stage's work (split_damping.h CountSplitStages:
/// X = h lambda_max = 4 zeta_max at the auto step) rather than of the step: the damping counts as
/// it does for the force law's step, though the split's step itself ignores it.
StepCause ExplicitStepCause(const NetShotConfig& cfg, bool split_stage = false);

/// The split damping stage's work at the step the shot takes (solver.fixed_step or the auto step,
/// divided into the output interval as DriveFixedSteps does); zero count unless
/// UsesSplitDamping(cfg.solver). *h receives that step.
SplitStageCount SplitStageWork(const NetShotConfig& cfg, double* h = nullptr);

/// The keys a command's user set each factor with, when they are not the net shot's own keys
/// (e.g. envelope validate: the shot's duration is validation.window, its net the table's).
struct ShotCostKeys {
  std::string duration = "duration";
  std::string net;        // empty: net.nodes_per_side / solver.fixed_step / the net's parameters
  std::string net_value;  // what `net` was set to (e.g. the table's path)
  std::string output_rate = "output.rate_hz";
};

/// The --quiet limit: throws ConfigError naming the largest factor (as `keys` name it) when cfg's
/// shot is estimated above kQuietShotLimit s of CPU and solver.timeout is not set.
void CheckQuietShotCost(const NetShotConfig& cfg, const ShotCostKeys& keys = {});

}  // namespace netcatch
