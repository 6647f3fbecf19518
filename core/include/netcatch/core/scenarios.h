// netcatch/core/scenarios.h — scenarios by name or path (issue 14, D5): `paper_field` is
// data/scenarios/paper_field.yaml; a name that is neither a file nor a shipped scenario is bad input
// that lists the shipped ones.
#pragma once

#include <string>
#include <vector>

namespace netcatch {

/// The names of data/scenarios/*.yaml (without .yaml), sorted.
std::vector<std::string> ShippedScenarios();

/// name_or_path when it is an existing file; else data/scenarios/<name_or_path>.yaml when that
/// exists; else throws ConfigError(key, name_or_path, "is neither a file nor a shipped scenario:
/// expected a path or one of a, b, ..."). An empty string is returned as is (the caller's default).
std::string ResolveScenario(const std::string& name_or_path, const std::string& key = "scenario");

}  // namespace netcatch
