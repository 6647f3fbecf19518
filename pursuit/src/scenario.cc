// Scenario checks and loading; see scenario.h.
#include "netcatch/pursuit/scenario.h"

#include <cmath>
#include <filesystem>

#include "netcatch/core/scenarios.h"

namespace netcatch::pursuit {
namespace fs = std::filesystem;

namespace {
// n if ratio a / b is an integer n >= 1 (within 1e-9 relative), else 0.
int IntegerRatio(double a, double b) {
  const double r = a / b;
  const double n = std::round(r);
  return (n >= 1 && std::fabs(r - n) <= 1e-9 * n) ? static_cast<int>(n) : 0;
}
}  // namespace

void PursuitScenario::Validate() const {
  if (!IntegerRatio(rates.physics_hz, rates.control_hz))
    throw ConfigError("rates.physics_hz", FormatValue(rates.physics_hz),
                      "must be an integer multiple of rates.control_hz (" + FormatValue(rates.control_hz) + " Hz)");
  if (!IntegerRatio(rates.control_hz, rates.estimation_hz))
    throw ConfigError("rates.control_hz", FormatValue(rates.control_hz),
                      "must be an integer multiple of rates.estimation_hz (" + FormatValue(rates.estimation_hz) + " Hz)");
  pursuers.vehicle.Check("pursuers.vehicle");
  target.vehicle.Check("target.vehicle");
  if (pursuers.vehicle.max_thrust <= pursuers.vehicle.mass * gravity)
    throw ConfigError("pursuers.vehicle.max_thrust", FormatValue(pursuers.vehicle.max_thrust),
                      "must exceed the weight pursuers.vehicle.mass x gravity = " + FormatValue(pursuers.vehicle.mass) +
                          " kg x " + FormatValue(gravity) + " m/s^2 = " + FormatValue(pursuers.vehicle.mass * gravity) +
                          " N");
  mpc.Check("mpc");
  formation.Check("formation");
  gimbal.Check("gimbal");
  ParseCommands(modes.commands, pursuers.count, "modes.commands");
  sensing.Validate();
  estimation.Validate();
  comms.Validate();
  comms.ValidateFor(pursuers.count);
  if (pursuers.count > 1 && pursuers.start_radius * 2 * std::sin(M_PI / pursuers.count) < formation.min_separation &&
      pursuers.start_radius > 0)
    throw ConfigError("pursuers.start_radius", FormatValue(pursuers.start_radius),
                      "puts neighbouring pursuers of pursuers.count = " + std::to_string(pursuers.count) +
                          " closer than formation.min_separation (" + FormatValue(formation.min_separation) +
                          " m) at the start: raise it or lower pursuers.count");
}

int PursuitScenario::PhysicsPerControl() const { return IntegerRatio(rates.physics_hz, rates.control_hz); }
int PursuitScenario::ControlPerEstimation() const { return IntegerRatio(rates.control_hz, rates.estimation_hz); }

std::vector<std::string> ScenarioWarnings(const PursuitScenario& cfg) {
  std::vector<std::string> w;
  bool armed = false;
  for (const ModeCommand& c : ParseCommands(cfg.modes.commands, cfg.pursuers.count, "modes.commands"))
    armed = armed || c.mode == Mode::kCapture;
  if (armed && cfg.fire.test == "static")
    w.push_back(
        "fire.test = static (the paper's envelope test: inside the corner hull A, outside B) fires at many "
        "targets the net then misses, so this capture rate is not comparable with the README's headline "
        "rates, which use fire.test = time_of_flight (README, \"The cooperative pursuit loop\"); "
        "--set fire.test=time_of_flight to compare");
  return w;
}

std::string ResolveScenarioPath(const std::string& s) {
  if (s.empty()) return (fs::path(DataDir()) / "scenarios" / "pursuit_default.yaml").string();
  return ResolveScenario(s, "scenario");  // a mistyped name lists the shipped scenarios
}

LoadedScenario LoadPursuitScenario(const std::string& s, const std::vector<std::string>& overrides) {
  LoadedScenario l;
  l.path = ResolveScenarioPath(s);
  l.cfg = LoadConfig<PursuitScenario>(l.path, overrides);
  l.dir = fs::path(l.path).parent_path().string();
  if (l.dir.empty()) l.dir = ".";
  return l;
}

}  // namespace netcatch::pursuit
