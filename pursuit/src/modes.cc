// Control modes and the ground-station script; see modes.h.
#include "netcatch/pursuit/modes.h"

#include <sstream>

namespace netcatch::pursuit {

namespace {
const char* kNames[] = {"takeoff", "hold", "search", "track", "surround", "capture"};
}

std::string ModeName(Mode m) { return kNames[static_cast<int>(m)]; }

Mode ParseMode(const std::string& w, const std::string& key) {
  for (int i = 0; i < 6; ++i)
    if (w == kNames[i]) return static_cast<Mode>(i);
  throw ConfigError(key, "'" + w + "'", "is not a mode; expected one of: takeoff | hold | search | track | surround | capture");
}

std::vector<ModeCommand> ParseCommands(const std::vector<std::string>& lines, int n, const std::string& key) {
  std::vector<ModeCommand> out;
  double last = -1e300;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const std::string k = key + "[" + std::to_string(i) + "]";
    std::istringstream ss(lines[i]);
    ModeCommand c;
    std::string word, who;
    if (!(ss >> c.t >> word)) throw ConfigError(k, "'" + lines[i] + "'", "must read 'T MODE [i,j,...]' (T in s)");
    if (c.t < 0 || c.t < last) throw ConfigError(k, "'" + lines[i] + "'", "must have a time >= 0 and not before the previous command's");
    last = c.t;
    c.mode = ParseMode(word, k);
    if (ss >> who) {
      std::stringstream ws(who);
      for (std::string item; std::getline(ws, item, ',');) {
        int id = -1;
        try {
          std::size_t used = 0;
          id = std::stoi(item, &used);
          if (used != item.size()) id = -1;
        } catch (const std::exception&) {
          id = -1;
        }
        if (id < 0 || id >= n)
          throw ConfigError(k, "'" + lines[i] + "'", "must list pursuer indices in [0, " + std::to_string(n - 1) + "]");
        c.pursuers.push_back(id);
      }
    }
    std::string extra;
    if (ss >> extra) throw ConfigError(k, "'" + lines[i] + "'", "must read 'T MODE [i,j,...]' (unexpected '" + extra + "')");
    out.push_back(c);
  }
  return out;
}

std::string ModeMachine::Command(Mode m, bool acquired) {
  commanded_ = m;
  entered_ = false;
  const Mode before = active_;
  Set(NeedsTarget(m) && !acquired ? Mode::kSearch : m);
  return active_ != before ? "command " + ModeName(m) + " -> " + ModeName(active_) : "command " + ModeName(m);
}

std::string ModeMachine::Update(bool acquired, bool fired) {
  entered_ = false;
  if (fired && active_ == Mode::kCapture) {
    commanded_ = Mode::kHold;
    Set(Mode::kHold);
    return "net fired -> hold";
  }
  if (NeedsTarget(active_) && !acquired) {
    Set(Mode::kSearch);
    return "target lost -> search";
  }
  if (active_ == Mode::kSearch && acquired) {
    Set(NeedsTarget(commanded_) ? commanded_ : Mode::kTrack);
    if (commanded_ == Mode::kSearch) commanded_ = Mode::kTrack;
    return "target acquired -> " + ModeName(active_);
  }
  return "";
}

}  // namespace netcatch::pursuit
