// One trial run to the end (the loop is PursuitSim, sim.cc); see runner.h for the story of one run.
#include "netcatch/pursuit/runner.h"

#include <algorithm>
#include <memory>
#include <stdexcept>

#include "netcatch/pursuit/decision_log.h"
#include "netcatch/pursuit/sim.h"

namespace netcatch::pursuit {

std::vector<double> Table::Column(const std::string& name) const {
  const auto it = std::find(columns.begin(), columns.end(), name);
  if (it == columns.end()) throw std::out_of_range("no column " + name);
  const std::size_t c = it - columns.begin(), n = columns.size();
  std::vector<double> out;
  out.reserve(rows());
  for (std::size_t r = 0; r < rows(); ++r) out.push_back(data[r * n + c]);
  return out;
}

PursuitResult RunPursuit(const PursuitScenario& cfg, const RunOptions& opt) {
  PursuitSim sim(cfg, opt);
  std::unique_ptr<TableLogger> log;
  if (opt.log) {
    log = std::make_unique<TableLogger>();
    sim.AddObserver(log.get());
  }
  std::unique_ptr<DecisionStateLogger> dlog;
  if (cfg.output.decision_states) {
    dlog = std::make_unique<DecisionStateLogger>(opt.trial);
    sim.AddObserver(dlog.get());
  }
  if (opt.progress) {
    // In 200 slices of `duration` (at least a control step each), reporting after each.
    const double slice = std::max(cfg.duration / 200, 1.0 / cfg.rates.control_hz);
    for (int k = 1; sim.RunUntil(k * slice); ++k) opt.progress(std::min(1.0, sim.time() / cfg.duration));
    opt.progress(1.0);
  } else {
    sim.Run();
  }
  PursuitResult res = sim.Finish();
  if (log) log->MoveInto(res);
  if (dlog) {
    res.decisions = std::move(dlog->states);
    res.decision_paths = std::move(dlog->path);
    res.decision_header = DecisionLogHeader(cfg, sim.envelope(), 1);
  }
  return res;
}

}  // namespace netcatch::pursuit
