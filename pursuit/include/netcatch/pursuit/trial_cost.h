// netcatch/pursuit/trial_cost.h — what one trial of a scenario costs: the size guard of `netcatch
// run` / `netcatch batch` (issue 13 D2) and anyone else who wants an estimate before a long run.
//
// A trial's cost is modelled as three measured parts (one thread, wall ~ CPU):
//   set-up        building the trial (PursuitSim: vehicles, estimators, the scorer's model);
//   loop          the closed loop per simulated second (control, estimation, physics);
//   shots         a scored shot (scorer full_net: the full net + contact to the verdict, ~0.1-2 s;
//                 the envelope scorer: microseconds), at most one per pursuer that is ever armed
//                 (each gun holds one net and fires only in mode capture, which only the
//                 ground station's script modes.commands sets): ArmablePursuers shots per trial.
//   trial(D) = setup + D x loop + max_shots x shot.
// Each part is timed on its own, on the scenario itself: set-up and loop on a probe trial of the
// scenario's first second (its whole duration when shorter), the shot on RepresentativeShot below.
// Set-up and loop must not be summed and then scaled by the duration (the set-up would count once
// per simulated second: 2-35x off, measured in issue 13's notes).
//
// The estimate is an upper bound: every trial runs its whole duration and fires every net, while
// most trials end at their first verdict.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "netcatch/pursuit/autofire.h"
#include "netcatch/pursuit/scenario.h"

namespace netcatch::pursuit {

struct TrialCost {
  double setup_seconds = 0;           // s to build one trial
  double seconds_per_sim_second = 0;  // s of the loop per simulated second
  double seconds_per_shot = 0;        // s for one scored shot of the scenario's scorer
  int max_shots = 0;                  // shots a trial can fire (ArmablePursuers)
  /// One trial of `duration` simulated seconds: setup + duration x loop + max_shots x shot.
  double Trial(double duration) const {
    return setup_seconds + duration * seconds_per_sim_second + max_shots * seconds_per_shot;
  }
};

/// A batch of `trials` trials of `duration` s on min(jobs, trials, cores) threads (at least 1).
struct BatchCost {
  double cpu_seconds = 0;
  double wall_seconds = 0;  // cpu / threads
  int threads = 1;
};
BatchCost EstimateBatch(const TrialCost& c, int trials, double duration, int jobs, int cores);

/// The pursuers that modes.commands puts in mode capture before `duration` (0 when the script
/// never commands capture): at most that many shots per trial. Throws ConfigError naming
/// modes.commands for a malformed script.
int ArmablePursuers(const PursuitScenario& cfg);

/// Runs `work` and returns the seconds it took; `what` names the part ("setup", "loop", "shot").
/// WallTimer uses the steady clock; tests inject their own (a cost model) to check the arithmetic.
using CostTimer = std::function<double(const char* what, const std::function<void()>& work)>;
double WallTimer(const char* what, const std::function<void()>& work);

/// The shot the cost model times: a level shooter at rest 20 m up at the origin, the target at rest
/// on the gun axis at the middle of the capturable stretch of the envelope's model
/// (CapturableSpanOnAxis; 5 m when nothing on the axis is capturable), its true path recorded over
/// `window` s — a shot the fire decision would take.
ShotRecord RepresentativeShot(const PursuitScenario& cfg, const Envelope& env, double window);

/// Measures the three parts on the scenario (a probe trial of min(duration, 1) s after an untimed
/// warm-up trial that pays the process's one-time costs, then, when a trial can fire at all, one
/// RepresentativeShot scored by the scenario's scorer). Throws ConfigError for settings that fail when built, as RunPursuit does.
TrialCost MeasureTrialCost(const PursuitScenario& cfg, std::shared_ptr<const Envelope> env, const std::string& dir,
                           const CostTimer& timer = WallTimer);

}  // namespace netcatch::pursuit
