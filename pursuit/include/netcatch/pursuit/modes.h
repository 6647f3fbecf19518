// netcatch/pursuit/modes.h — the six control modes of a pursuer (paper section III: "six distinct
// control modes selected from the ground station") as a per-pursuer state machine.
//
//   takeoff   climb vertically to `modes.takeoff_height` above the start point, heading held
//   hold      hover where the mode was entered, yaw towards the target estimate if there is one
//   search    hover; the gimbal scans in yaw until the target is acquired -> track
//   track     follow the estimated target on a wide ring (formation.track_radius_factor x radius)
//   surround  the uniform circular formation around the estimated target (section VI-A)
//   capture   surround + auto-fire armed (envelope test and dwell); after firing -> hold
//
// The ground station's script (`modes.commands`) sets each pursuer's *commanded* mode:
//   "T MODE"            at time T (s) for every pursuer, or
//   "T MODE i,j,..."    for the listed pursuers (0-based).
// Events change the *active* mode:
//   target lost      (track/surround/capture: no own detection for modes.lost_timeout s, or the
//                     estimator not initialised) -> search, remembering the commanded mode;
//   target acquired  (search: estimator initialised and a detection within lost_timeout) ->
//                     the commanded mode, or track when search itself was commanded;
//   net fired        (capture) -> hold (the gun holds one net).
#pragma once

#include <string>
#include <vector>

#include "netcatch/core/config.h"

namespace netcatch::pursuit {

enum class Mode { kTakeoff = 0, kHold = 1, kSearch = 2, kTrack = 3, kSurround = 4, kCapture = 5 };
std::string ModeName(Mode m);
/// Throws ConfigError(key, ...) for an unknown word.
Mode ParseMode(const std::string& word, const std::string& key);

struct ModeCommand {
  double t = 0;               // s
  Mode mode = Mode::kHold;
  std::vector<int> pursuers;  // empty = all
};
/// Parses the scripted commands; throws ConfigError naming key[i] for a malformed entry.
std::vector<ModeCommand> ParseCommands(const std::vector<std::string>& lines, int num_pursuers, const std::string& key);

struct ModeParams {
  std::vector<std::string> commands{"0 takeoff", "4 search", "6 surround", "10 capture"};
  double takeoff_height = 10.0;   // m above the start point
  double lost_timeout = 2.0;      // s without an own detection before the target counts as lost
  std::string reference = "estimate";  // estimate | truth (oracle reference for controller studies)

  template <class V>
  void Visit(V& v) {
    v("commands", commands, Field{"-", "ground-station script: 'T MODE [i,j,...]' (takeoff hold search track surround capture)"});
    v("takeoff_height", takeoff_height, Field{"m", "climb of mode takeoff"}.Positive());
    v("lost_timeout", lost_timeout, Field{"s", "no detection this long = target lost"}.Positive());
    v("reference", reference, Field{"-", "target state the formation follows"}.OneOf({"estimate", "truth"}));
  }
};

/// One pursuer's mode machine. Events it reports are returned as strings for the event log.
class ModeMachine {
 public:
  explicit ModeMachine(Mode initial = Mode::kHold) : commanded_(initial), active_(initial) {}
  Mode active() const { return active_; }
  Mode commanded() const { return commanded_; }
  bool entered() const { return entered_; }  // active mode changed in the last call
  /// A ground-station command. Returns the event text ("" = none).
  std::string Command(Mode m, bool acquired);
  /// Per control step: target acquired?; net just fired? Returns the event text ("" = none).
  std::string Update(bool acquired, bool fired);

 private:
  static bool NeedsTarget(Mode m) { return m == Mode::kTrack || m == Mode::kSurround || m == Mode::kCapture; }
  void Set(Mode m) { entered_ = entered_ || m != active_; active_ = m; }
  Mode commanded_, active_;
  bool entered_ = true;
};

}  // namespace netcatch::pursuit
