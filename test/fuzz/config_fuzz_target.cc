#include "config_fuzz_target.h"

#include <exception>
#include <fstream>
#include <functional>
#include <sstream>

#include "netcatch/core/config.h"
#include "netcatch/net/calibrate.h"
#include "netcatch/net/envelope_table.h"
#include "netcatch/net/envelope_validation.h"
#include "netcatch/net/net_config.h"
#include "netcatch/net/shoot.h"
#include "netcatch/pursuit/scenario.h"
#include "netcatch/render/vision_scenes.h"

namespace netcatch::fuzz {
namespace {

// Loads path + overrides as C; kBug for anything but a config or a ConfigError naming a key.
template <class C>
Outcome LoadAs(const std::string& path, const std::vector<std::string>& overrides, std::string& bug,
               const std::string& name) {
  std::string yaml;
  try {
    const C c = LoadConfig<C>(path, overrides);
    yaml = ToYaml(c);
  } catch (const ConfigError& e) {
    if (e.key().empty() || std::string(e.what()).empty()) {
      bug = name + ": a ConfigError without a key: '" + e.what() + "'";
      return Outcome::kBug;
    }
    return Outcome::kConfigError;
  } catch (const std::exception& e) {
    bug = name + ": an exception that is not a ConfigError: '" + e.what() + "'";
    return Outcome::kBug;
  } catch (...) {
    bug = name + ": a non-std exception";
    return Outcome::kBug;
  }
  // An accepted config's resolved YAML is a fixed point: it loads back to itself.
  try {
    const C again = ReadConfig<C>(YAML::Load(yaml));
    if (ToYaml(again) != yaml) {
      bug = name + ": the resolved config does not load back to itself";
      return Outcome::kBug;
    }
  } catch (const std::exception& e) {
    bug = name + ": the resolved config of an accepted input is refused: '" + e.what() + "'";
    return Outcome::kBug;
  }
  return Outcome::kAccepted;
}

}  // namespace

const std::vector<std::string>& ConfigTypeNames() {
  static const std::vector<std::string> names = {"net", "shoot", "envelope_build", "envelope_validate",
                                                 "pursuit", "vision", "measured_shot"};
  return names;
}

CaseResult FuzzConfigOnce(const std::uint8_t* data, std::size_t size, const std::string& scratch_dir) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  const std::size_t nul = bytes.find('\0');
  const std::string file = bytes.substr(0, nul);
  std::vector<std::string> overrides;
  if (nul != std::string::npos) {
    std::istringstream ss(bytes.substr(nul + 1));
    for (std::string line; std::getline(ss, line);)
      if (!line.empty()) overrides.push_back(line);
  }
  const std::string path = scratch_dir + "/case.yaml";
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << file;
  }
  CaseResult r;
  std::string bug;
  auto add = [&](Outcome o) {
    r.outcomes.push_back(o);
    if (o == Outcome::kBug && r.bug.empty()) r.bug = bug;
  };
  add(LoadAs<NetShotConfig>(path, overrides, bug, "net"));
  add(LoadAs<ShootConfig>(path, overrides, bug, "shoot"));
  add(LoadAs<EnvelopeBuildConfig>(path, overrides, bug, "envelope_build"));
  add(LoadAs<ValidationConfig>(path, overrides, bug, "envelope_validate"));
  add(LoadAs<pursuit::PursuitScenario>(path, overrides, bug, "pursuit"));
  add(LoadAs<render::VisionRunConfig>(path, overrides, bug, "vision"));
  add(LoadAs<MeasuredShot>(path, overrides, bug, "measured_shot"));  // net calibrate's MEASURED.yaml
  return r;
}

}  // namespace netcatch::fuzz
