// apps/cli_util.h — small pieces every `netcatch` subcommand shares: the "what differs from the
// defaults" listing and the progress bar on stderr.
#pragma once

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>

#include "netcatch/core/config.h"

namespace netcatch::apps {

/// Prints the keys whose values differ from the defaults (or that every key is at its default).
template <class C>
void PrintDiffFromDefaults(const C& cfg) {
  const auto diff = DiffFromDefaults(cfg);
  if (diff.empty()) std::cout << "  (every key at its default)\n";
  for (const auto& [f, def] : diff)
    std::cout << "  " << f.key << ": " << f.value << (f.unit.empty() || f.unit == "-" ? "" : " " + f.unit)
              << "   (default " << def << ")\n";
  std::cout << std::flush;
}

/// A progress bar on stderr, drawn only when stderr is a terminal and not quiet.
class ProgressBar {
 public:
  ProgressBar(std::string label, bool quiet) : label_(std::move(label)), tty_(isatty(STDERR_FILENO) && !quiet) {}
  ~ProgressBar() { Done(); }
  /// fraction in [0, 1]; `detail` is printed after the percentage.
  void Update(double fraction, const std::string& detail = "") {
    const int pct = static_cast<int>(std::floor(fraction * 100));
    if (!tty_ || pct == last_) return;
    std::fprintf(stderr, "\r  %s [%-50s] %3d%% %s", label_.c_str(), std::string(pct / 2, '#').c_str(), pct,
                 detail.c_str());
    last_ = pct;
    drawn_ = true;
  }
  void Done() {
    if (drawn_) std::fprintf(stderr, "\n");
    drawn_ = false;
  }

 private:
  std::string label_;
  bool tty_;
  int last_ = -1;
  bool drawn_ = false;
};

}  // namespace netcatch::apps
