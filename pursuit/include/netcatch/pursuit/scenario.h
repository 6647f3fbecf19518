// netcatch/pursuit/scenario.h — everything `netcatch run` reads: one closed-loop pursuit scenario
// (pursuers, target, rates, control, formation, gimbal, modes, sensing/estimation/comms, fire and
// scoring, outputs). A schema like every netcatch config (core/config.h): one Visit() drives YAML
// loading, --set overrides, the resolved config and the Python bindings.
//
// Rates: physics_hz (vehicle RK4 and the SO(3) attitude loop) must be an integer multiple of
// control_hz (MPC, formation, gimbal, modes, fire decision), which must be an integer multiple of
// estimation_hz (bearings, comms, estimators). Anything else is a ConfigError naming the key.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "netcatch/core/config.h"
#include "netcatch/pursuit/autofire.h"
#include "netcatch/pursuit/estimation_config.h"
#include "netcatch/pursuit/formation.h"
#include "netcatch/pursuit/gimbal.h"
#include "netcatch/pursuit/modes.h"
#include "netcatch/pursuit/mpc.h"
#include "netcatch/pursuit/quadrotor.h"
#include "netcatch/pursuit/so3_controller.h"
#include "netcatch/pursuit/target_motion.h"

namespace netcatch::pursuit {

struct RateParams {
  double physics_hz = 500;     // Hz, vehicle dynamics (RK4) and attitude loop
  double control_hz = 50;      // Hz, MPC / formation / gimbal / modes / fire decision
  double estimation_hz = 10;   // Hz, bearings, comms and estimators (paper: dt = 0.1 s)

  template <class V>
  void Visit(V& v) {
    // Upper bound (issue 13): fuzz_cli.py's 1e9 and 2^31 Hz ran for hours (silently under --quiet).
    v("physics_hz", physics_hz, Field{"Hz", "physics rate (integer multiple of control_hz)"}.Positive().AtMost(
        1e5, "10 us RK4 steps already resolve the vehicle's fastest dynamics (attitude loop, tens of ms) 1000x over"));
    v("control_hz", control_hz, Field{"Hz", "control rate (integer multiple of estimation_hz)"}.Positive());
    v("estimation_hz", estimation_hz, Field{"Hz", "estimation rate"}.Positive());
  }
};

struct PursuerGroupParams {
  int count = 4;                     // number of pursuers
  QuadParams vehicle;                // data/vehicles/m300.yaml
  Vec3d start_center{0, 0, 0};       // m, world: centre of the start circle
  double start_radius = 15.0;        // m
  double start_height = 0.0;         // m, above start_center (0 = on the ground)
  double start_phase_deg = 0.0;      // deg, angle of pursuer 0 on the start circle

  template <class V>
  void Visit(V& v) {
    v("count", count, Field{"-", "number of pursuers"}.AtLeast(1));
    v.Section("vehicle", vehicle);
    v("start_center", start_center, Field{"m", "centre of the start circle, world"});
    v("start_radius", start_radius, Field{"m", "radius of the start circle"}.NonNegative());
    v("start_height", start_height, Field{"m", "start height above start_center"});
    v("start_phase_deg", start_phase_deg, Field{"deg", "angle of pursuer 0 on the start circle"});
  }
};

struct TargetParams {
  TargetMotionParams motion;  // keys flattened into `target`
  QuadParams vehicle;         // data/vehicles/mavic.yaml (size and mass; the motion is kinematic)

  template <class V>
  void Visit(V& v) {
    motion.Visit(v);
    v.Section("vehicle", vehicle);
  }
};

struct WindParams {
  Vec3d mean{0, 0, 0};      // m/s, world
  double gust_sigma = 0.0;  // m/s, std of each component of a first-order (Ornstein-Uhlenbeck) gust
  double gust_time = 2.0;   // s, correlation time of the gust

  template <class V>
  void Visit(V& v) {
    v("mean", mean, Field{"m/s", "mean wind, world"});
    v("gust_sigma", gust_sigma, Field{"m/s", "gust std per component"}.NonNegative());
    v("gust_time", gust_time, Field{"s", "gust correlation time"}.Positive());
  }
};

struct RunOutputParams {
  bool csv = true;                             // write the logs as CSV
  bool npz = true;                             // write log.npz too
  bool plots = true;                           // run apps/plot_pursuit.py if python3 + matplotlib exist
  std::vector<std::string> compare_estimators; // extra estimators fed the same bearings, logged only
  bool decision_states = false;                // log the armed pursuers' decision states (decision_log.h)

  template <class V>
  void Visit(V& v) {
    v("csv", csv, Field{"-", "write CSV logs"});
    v("npz", npz, Field{"-", "write log.npz"});
    v("plots", plots, Field{"-", "make PNG plots (python3 + matplotlib)"});
    v("compare_estimators", compare_estimators,
      Field{"-", "estimators run on the same bearings for comparison"}.OneOf({"stt", "plkf", "ckf", "cmkf"}));
    v("decision_states", decision_states,
      Field{"-", "log every armed pursuer's launch conditions and the true target (decisions.csv, decision_paths.csv)"});
  }
};

struct PursuitScenario {
  std::string name = "pursuit";
  double duration = 30.0;         // s
  std::uint64_t seed = 0;         // run seed (trial i of a batch uses seed + i)
  double gravity = 9.81;          // m/s^2
  RateParams rates;
  PursuerGroupParams pursuers;
  TargetParams target;
  WindParams wind;
  So3Gains controller;
  MpcParams mpc;
  FormationParams formation;
  GimbalParams gimbal;
  GunParams gun;
  ModeParams modes;
  SensingParams sensing;
  EstimationParams estimation;
  CommsParams comms;
  FireParams fire;
  ScorerParams scorer;
  RunOutputParams output;

  template <class V>
  void Visit(V& v) {
    v("name", name, Field{"-", "scenario name"});
    v("duration", duration, Field{"s", "simulated time"}.Positive());
    v("seed", seed, Field{"-", "run seed"});
    v("gravity", gravity, Field{"m/s^2", "gravity magnitude (world -z)"}.Positive());
    v.Section("rates", rates);
    v.Section("pursuers", pursuers);
    v.Section("target", target);
    v.Section("wind", wind);
    v.Section("controller", controller);
    v.Section("mpc", mpc);
    v.Section("formation", formation);
    v.Section("gimbal", gimbal);
    v.Section("gun", gun);
    v.Section("modes", modes);
    v.Section("sensing", sensing);
    v.Section("estimation", estimation);
    v.Section("comms", comms);
    v.Section("fire", fire);
    v.Section("scorer", scorer);
    v.Section("output", output);
  }
  /// Cross-field checks: rates, vehicles, formation, gimbal, commands, comms graph.
  void Validate() const;
  /// Steps per control step and per estimation step (valid after Validate()).
  int PhysicsPerControl() const;
  int ControlPerEstimation() const;
};

/// The scenario with its folder (for relative waypoint files), from a path or the default scenario.
struct LoadedScenario {
  PursuitScenario cfg;
  std::string path;  // resolved scenario file
  std::string dir;   // its folder
};
/// Loads data/scenarios/<name>.yaml, a path, or (empty) data/scenarios/pursuit_default.yaml.
LoadedScenario LoadPursuitScenario(const std::string& name_or_path, const std::vector<std::string>& overrides);
/// Suspicious but legal input (issue 14, D6; the net's own are net/warnings.h): one line per finding,
/// naming the keys, printed once by `run` / `batch` and raised as a Python UserWarning; never fatal.
/// Today: auto-fire armed (a `capture` command in modes.commands) with fire.test = static, the
/// paper's test, while the README's headline capture rates use time_of_flight.
std::vector<std::string> ScenarioWarnings(const PursuitScenario& cfg);

/// Resolves a scenario name (paper_sim) or path to a file path; a name that is neither throws
/// ConfigError("scenario", ...) listing the shipped scenarios (core/scenarios.h).
std::string ResolveScenarioPath(const std::string& name_or_path);

}  // namespace netcatch::pursuit
