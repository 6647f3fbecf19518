// Scenarios by name or path (scenarios.h).
#include "netcatch/core/scenarios.h"

#include <algorithm>
#include <filesystem>

#include "netcatch/core/config.h"

namespace netcatch {
namespace fs = std::filesystem;

std::vector<std::string> ShippedScenarios() {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(fs::path(DataDir()) / "scenarios", ec))
    if (e.path().extension() == ".yaml") names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

std::string ResolveScenario(const std::string& s, const std::string& key) {
  if (s.empty() || fs::exists(s)) return s;
  const fs::path named = fs::path(DataDir()) / "scenarios" / (s + ".yaml");
  if (fs::exists(named)) return named.string();
  std::string list;
  for (const std::string& n : ShippedScenarios()) {
    if (!list.empty()) list += ", ";
    list += n;
  }
  throw ConfigError(key, "'" + s + "'", "is neither a file nor a shipped scenario: expected a path or one of " + list);
}

}  // namespace netcatch
