// apps/cli_util.h — small pieces every `netcatch` subcommand shares: the "what differs from the
// defaults" listing, the progress bar on stderr, the --out folder written whole or not at all, and
// the benchmarks' summary statistics (median, quantile) and machine load.
#pragma once

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "netcatch/core/config.h"
#include "netcatch/core/output.h"
#include "netcatch/net/contact.h"
#include "netcatch/net/shot_cost.h"

namespace netcatch::apps {

/// The median of v (the upper one of an even count); 0 for an empty v.
inline double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

/// The q-quantile of v (0 <= q <= 1), linear between order statistics; NaN for an empty v.
inline double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(std::floor(pos));
  const double f = pos - static_cast<double>(i);
  return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
}

/// The machine's 1, 5 and 15 min load averages (/proc/loadavg; zeros where it cannot be read): printed
/// beside every timing, since these machines are shared.
inline std::vector<double> LoadAverages() {
  std::ifstream f("/proc/loadavg");
  double a = 0, b = 0, c = 0;
  f >> a >> b >> c;
  return {a, b, c};
}

/// Prints the keys whose values differ from the code's built-in values (or that every key is at its
/// built-in value). "built-in", not "default": the built-in net is the drag-free one (data/nets/drag_free.yaml)
/// while the default net file, data/nets/default.yaml, is the physical net in air (README "Configuration"),
/// so a default run lists the physical net's keys.
template <class C>
void PrintDiffFromDefaults(const C& cfg) {
  const auto diff = DiffFromDefaults(cfg);
  if (diff.empty()) std::cout << "  (every key at its built-in value)\n";
  for (const auto& [f, def] : diff)
    std::cout << "  " << f.key << ": " << f.value << (f.unit.empty() || f.unit == "-" ? "" : " " + f.unit)
              << "   (built-in " << def << ")\n";
  std::cout << std::flush;
}

/// Prints suspicious-input warnings (net/warnings.h) on stderr, each once: "netcatch <cmd>: warning: ...".
inline void PrintWarnings(const char* cmd, const std::vector<std::string>& warnings) {
  for (const std::string& w : warnings) std::cerr << "netcatch " << cmd << ": warning: " << w << "\n";
}

/// The one wording of the pierce warning (net/contact.h "Limits"): where a thread or node of the net
/// reaches the target's surface the contact penalty pushes no harder and the net can pass through
/// the target, so a verdict there may be a contact artefact. `which` names the shots ("a thread or
/// node of the net reached the target's surface in 12 contact queries", "3 of 60 points' shots had a
/// thread or node reach the target's surface"), `detail` what to look at (the deepest penetration,
/// the per-shot column); `frequency` the shots' contact.frequency (rad/s; <= 0: not one value, the
/// key is then `frequency_key`'s). Used by shoot, shoot map, envelope validate and batch.
inline std::string PierceWarning(const std::string& which, const std::string& detail, bool several,
                                 double frequency, const std::string& frequency_key = "contact.frequency") {
  char now[64] = "", dflt[32];
  if (frequency > 0) std::snprintf(now, sizeof now, " (now %g rad/s)", frequency);
  std::snprintf(dflt, sizeof dflt, "%g", ContactParams{}.frequency);
  return which + " (" + detail + "): there the penalty pushes no harder and the net can pass through the target, so " +
         (several ? "those verdicts may be contact artefacts" : "the verdict may be a contact artefact") +
         "; compare with a larger " + frequency_key + now + " (net/contact.h \"Limits\"; at the default " + dflt +
         " rad/s none of the centred shots of README \"What it does to captures\" pierces)";
}

/// A progress bar on stderr, drawn only when stderr is a terminal and not quiet. Without a terminal
/// (logs, CI) a run that is still going after 10 s prints a line with its progress and the time it
/// will still take (extrapolated) every 10 % or 30 s, so a long run never looks like a hang.
class ProgressBar {
 public:
  ProgressBar(std::string label, bool quiet)
      : label_(std::move(label)), tty_(isatty(STDERR_FILENO) && !quiet), quiet_(quiet),
        start_(std::chrono::steady_clock::now()) {}
  ~ProgressBar() { Done(); }
  /// fraction in [0, 1]; `detail` is printed after the percentage.
  void Update(double fraction, const std::string& detail = "") {
    const int pct = static_cast<int>(std::floor(fraction * 100));
    if (!tty_) {
      if (quiet_) return;
      const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
      if (t < 10 || (pct < last_line_pct_ + 10 && t < last_line_t_ + 30) || fraction <= 0) return;
      std::fprintf(stderr, "  %s: %d %% after %.0f s, about %.0f s to go %s\n", label_.c_str(), pct, t,
                   t * (1 - fraction) / fraction, detail.c_str());
      last_line_pct_ = pct;
      last_line_t_ = t;
      return;
    }
    if (pct == last_) return;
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
  bool tty_, quiet_;
  std::chrono::steady_clock::time_point start_;
  int last_ = -1;
  bool drawn_ = false;
  int last_line_pct_ = -100;  // non-terminal progress lines
  double last_line_t_ = 0;
};

/// Size guard (issue 13): a command whose predicted cost is far above its usual says so on stderr
/// before it starts: "netcatch <cmd>: a large <what>: about <N> s of CPU<wall> (<usual>); progress is
/// reported as it runs (<limit> limits the wall time)". `wall` is appended as given (e.g. ", 40 s
/// wall on 2 threads"). Used by `net` (nodes x steps) and `run` / `batch` (trials x duration).
inline void WarnLargeCost(const char* cmd, const std::string& what, double cpu_seconds, const std::string& wall,
                          const std::string& usual, const std::string& limit) {
  std::fprintf(stderr,
               "netcatch %s: a large %s: about %.0f s of CPU%s (%s); progress is reported as it runs (%s limits "
               "the wall time)\n",
               cmd, what.c_str(), cpu_seconds, wall.c_str(), usual.c_str(), limit.c_str());
}

/// The net shot's size guard of a command that flies cfg (net/shot_cost.h): under --quiet a shot
/// estimated above kQuietShotLimit s of CPU is refused (the config error naming the key is printed;
/// false: exit 2, nothing written); otherwise one above 10 s is announced (WarnLargeCost).
inline bool GuardShotCost(const char* cmd, const NetShotConfig& cfg, bool quiet, const ShotCostKeys& keys = {}) {
  if (quiet) {
    try {
      CheckQuietShotCost(cfg, keys);
    } catch (const ConfigError& e) {
      std::cerr << "netcatch " << cmd << ": config error: " << e.what() << " (nothing written)\n";
      return false;
    }
    return true;
  }
  const ShotCost c = EstimateShotCost(cfg);
  if (c.predictable && c.cpu_seconds > 10)
    WarnLargeCost(cmd, c.what, c.cpu_seconds, "", "the default shot, 1 s in air, takes ~0.25 s", "solver.timeout");
  return true;
}

/// A wall-clock limit (`run` / `batch` --timeout S): `flag()` turns true S seconds after the
/// construction (never with S <= 0); handed to the run as RunOptions::cancel. The watchdog thread
/// ends with the object.
class WallLimit {
 public:
  explicit WallLimit(double seconds) : seconds_(seconds) {
    if (seconds_ > 0)
      watchdog_ = std::thread([this] {
        std::unique_lock<std::mutex> lock(mu_);
        if (!cv_.wait_for(lock, std::chrono::duration<double>(seconds_), [this] { return done_; })) expired_ = true;
      });
  }
  ~WallLimit() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      done_ = true;
    }
    cv_.notify_all();
    if (watchdog_.joinable()) watchdog_.join();
  }
  WallLimit(const WallLimit&) = delete;
  WallLimit& operator=(const WallLimit&) = delete;
  /// The flag the run polls; null without a limit.
  const std::atomic<bool>* flag() const { return seconds_ > 0 ? &expired_ : nullptr; }
  bool expired() const { return expired_.load(); }
  double seconds() const { return seconds_; }

 private:
  double seconds_;
  std::atomic<bool> expired_{false};
  std::mutex mu_;
  std::condition_variable cv_;
  bool done_ = false;
  std::thread watchdog_;
};

#ifndef NETCATCH_APPS_DIR
#define NETCATCH_APPS_DIR "apps"
#endif

/// Checks --out before the run starts (StagedDir::RefusalReason: absent, an empty folder or a netcatch
/// output folder); otherwise prints "netcatch <cmd>: config error: --out: ..." and returns false (exit 2).
inline bool CheckOutFolder(const char* cmd, const std::string& out) {
  const std::string why = StagedDir::RefusalReason(out);
  if (why.empty()) return true;
  std::cerr << "netcatch " << cmd << ": config error: --out: " << why << "\n";
  return false;
}

/// Writes a command's outputs into a temporary folder beside `out` (write(dir) writes into dir) and
/// moves it to `out` whole (StagedDir, issue 13): a run killed while it writes leaves no folder under
/// the final name that looks complete. A folder that cannot be written (read-only parent, no space,
/// a file in the way) prints "netcatch <cmd>: config error: --out: <why>" and returns false (exit 2,
/// nothing under the final name, the temporary folder removed).
template <class F>
bool WriteStaged(const char* cmd, const std::string& out, F&& write) {
  try {
    StagedDir staged(out);
    write(staged.path());
    staged.Commit();
    return true;
  } catch (const std::runtime_error& e) {  // std::filesystem_error is one too
    std::cerr << "netcatch " << cmd << ": config error: --out: '" << out << "' cannot be written: " << e.what()
              << " (nothing written)\n";
    return false;
  }
}

/// Checks a single-file output (envelope build --out FILE, the benchmarks' --json FILE) before the
/// work starts: it is not a folder, and its nearest existing ancestor is a folder (the missing ones
/// are created when it is written). Otherwise prints "netcatch <cmd>: config error: <opt>: ..." and
/// returns false (exit 2, nothing written).
inline bool CheckOutFile(const char* cmd, const char* opt, const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    std::cerr << "netcatch " << cmd << ": config error: " << opt << ": '" << path
              << "' is a folder; expected a file name\n";
    return false;
  }
  fs::path up = fs::path(path).parent_path();
  while (!up.empty() && !fs::exists(up, ec)) up = up.parent_path();
  if (up.empty() || fs::is_directory(up, ec)) return true;
  std::cerr << "netcatch " << cmd << ": config error: " << opt << ": '" << path << "': " << up << " is not a folder\n";
  return false;
}

/// Writes a single-file output: the missing parent folders, then write(path), which writes through
/// WriteText / WriteJson (a temporary file beside it, renamed into place: a failure leaves no cut
/// file under the name). A failure (read-only, no space) prints "netcatch <cmd>: config error: <opt>:
/// '<path>' cannot be written: <why> (nothing written)" and returns false (exit 2).
template <class F>
bool WriteOutFile(const char* cmd, const char* opt, const std::string& path, F&& write) {
  try {
    const std::filesystem::path parent = std::filesystem::path(path).parent_path();
    if (!parent.empty()) std::filesystem::create_directories(parent);
    write(path);
    return true;
  } catch (const std::runtime_error& e) {  // std::filesystem_error is one too
    std::cerr << "netcatch " << cmd << ": config error: " << opt << ": '" << path << "' cannot be written: " << e.what()
              << " (nothing written)\n";
    return false;
  }
}

/// Runs apps/<script> <out_dir> when python3 with numpy + matplotlib is available (the picture
/// is optional: says so and carries on otherwise). Returns the line to print, "  <label>: ...":
/// the picture under shown_dir (the final --out folder while out_dir is its temporary stand-in) or
/// why there is none; *ok is set when the script succeeded.
inline std::string PlotScriptLine(const std::string& script, const std::string& out_dir, const std::string& picture,
                                  const std::string& shown_dir, const std::string& label, bool* ok) {
  *ok = false;
  const std::filesystem::path path = std::filesystem::path(NETCATCH_APPS_DIR) / script;
  if (!std::filesystem::exists(path)) return "  " + label + ": skipped (" + path.string() + " not found)\n";
  if (std::system("python3 -c 'import matplotlib, numpy' >/dev/null 2>&1") != 0)
    return "  " + label + ": skipped (python3 with numpy + matplotlib not available)\n";
  const std::string cmd = "python3 '" + path.string() + "' '" + out_dir + "' >/dev/null";
  *ok = std::system(cmd.c_str()) == 0;
  const std::string shown = shown_dir.empty() ? out_dir : shown_dir;
  return *ok ? "  " + label + ": " + shown + "/" + picture + "\n" : "  " + label + ": " + script + " failed\n";
}

/// PlotScriptLine printed at once as "  picture: ..." (unless quiet); true when the script succeeded.
inline bool RunPlotScript(const std::string& script, const std::string& out_dir, const std::string& picture,
                          bool quiet, const std::string& shown_dir = "") {
  bool ok = false;
  const std::string line = PlotScriptLine(script, out_dir, picture, shown_dir, "picture", &ok);
  if (!quiet) std::cout << line;
  return ok;
}

}  // namespace netcatch::apps
