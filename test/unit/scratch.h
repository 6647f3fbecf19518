// Scratch files of the unit tests: one name per process, so that two trees testing on one machine
// (worktrees, a fresh clone beside a checkout) or two ctest jobs never write the same file.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>

namespace netcatch::test {

/// temp_directory_path()/netcatch_<pid>_<name>: a file or folder name private to this process.
inline std::filesystem::path ScratchPath(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("netcatch_" + std::to_string(::getpid()) + "_" + name);
}

}  // namespace netcatch::test
