// netcatch/pursuit/trial_cost.h: the measured cost model of a trial (issue 13 D2's size guard).
#include "netcatch/pursuit/trial_cost.h"

#include <algorithm>
#include <chrono>

#include "netcatch/pursuit/modes.h"
#include "netcatch/pursuit/sim.h"

namespace netcatch::pursuit {

BatchCost EstimateBatch(const TrialCost& c, int trials, double duration, int jobs, int cores) {
  BatchCost b;
  b.threads = std::max(1, std::min({jobs, trials, cores}));
  b.cpu_seconds = std::max(0, trials) * c.Trial(duration);
  b.wall_seconds = b.cpu_seconds / b.threads;
  return b;
}

double WallTimer(const char*, const std::function<void()>& work) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  work();
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

int ArmablePursuers(const PursuitScenario& cfg) {
  std::vector<bool> armable(cfg.pursuers.count, false);
  for (const ModeCommand& c : ParseCommands(cfg.modes.commands, cfg.pursuers.count, "modes.commands")) {
    if (c.mode != Mode::kCapture || c.t >= cfg.duration) continue;
    if (c.pursuers.empty()) std::fill(armable.begin(), armable.end(), true);
    for (int i : c.pursuers) armable[i] = true;
  }
  return int(std::count(armable.begin(), armable.end(), true));
}

ShotRecord RepresentativeShot(const PursuitScenario& cfg, const Envelope& env, double window) {
  VehicleSnapshot s;
  s.p_W = Vec3(0, 0, 20);
  ShotRecord rec;
  rec.shooter_state = s;
  rec.frame = ShooterAt(s, cfg.gun);
  double lo = -1, hi = -1;
  if (env.model) CapturableSpanOnAxis(*env.model, lo, hi);
  const double range = lo >= 0 ? 0.5 * (lo + hi) : 5.0;
  TargetState ts;
  ts.p = rec.frame.muzzle_W + range * rec.frame.R_WS.col(0);
  for (double tau : {0.0, window}) {  // at rest: its path is the two ends of the window
    rec.t.push_back(rec.t_fire + tau);
    rec.target.push_back(ts);
  }
  return rec;
}

TrialCost MeasureTrialCost(const PursuitScenario& cfg, std::shared_ptr<const Envelope> env, const std::string& dir,
                           const CostTimer& timer) {
  PursuitScenario probe = cfg;
  probe.duration = std::min(cfg.duration, 1.0);
  RunOptions o;
  o.log = false;
  o.scenario_dir = dir;
  o.envelope = env ? std::move(env) : std::make_shared<const Envelope>(BuildEnvelope(cfg.fire, cfg.gun));
  { PursuitSim warm_up(probe, o); }  // the process's one-time costs (mesh, caches), not every trial's
  TrialCost c;
  std::unique_ptr<PursuitSim> sim;
  c.setup_seconds = timer("setup", [&] { sim = std::make_unique<PursuitSim>(probe, o); });
  const double loop = timer("loop", [&] { sim->Run(); });
  const double simulated = sim->Finish().sim_seconds;
  c.seconds_per_sim_second = simulated > 0 ? loop / simulated : 0;
  c.max_shots = ArmablePursuers(cfg);
  if (c.max_shots > 0) {  // (a full-net shot costs ~1 s: not timed when no trial can fire)
    const std::unique_ptr<ShotScorer> scorer = MakeShotScorer(cfg.scorer, *o.envelope);
    const ShotRecord shot = RepresentativeShot(cfg, *o.envelope, scorer->window());
    c.seconds_per_shot = timer("shot", [&] { scorer->Score(shot); });
  }
  return c;
}

}  // namespace netcatch::pursuit
