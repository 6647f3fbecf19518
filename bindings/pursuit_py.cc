// netcatch.run / netcatch.batch: the closed pursuit loop (pursuit/runner.h) from Python.
//
// The scenario is resolved on the Python thread (a data/scenarios name such as "paper_sim", a path,
// a dict of keys, or None for pursuit_default; overrides as for net_shot); the run or the batch then
// runs with the GIL released. Results: run -> {"summary": dict, "tables": {name: {column: ndarray}},
// "events": [dict]}; batch -> the dict of summary.json (trials, captures, capture_rate, ci_low,
// ci_high, failed_trials, per_trial...). A bad key raises netcatch.ConfigError.
#include <filesystem>
#include <memory>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "netcatch/pursuit/runner.h"
#include "py_config.h"

namespace netcatch::py_bindings {
namespace {
using namespace netcatch::pursuit;
namespace fs = std::filesystem;

struct Resolved {
  PursuitScenario cfg;
  std::string dir = ".";
};

Resolved Resolve(const py::object& scenario, const py::object& overrides, const py::object& seed, const py::kwargs& kw) {
  Resolved r;
  py::object config = scenario;
  if (py::isinstance<py::str>(scenario) || py::hasattr(scenario, "__fspath__")) {
    const std::string s = py::str(py::module_::import("os").attr("fspath")(scenario));
    const std::string path = ResolveScenarioPath(s);
    config = py::str(path);
    r.dir = fs::path(path).parent_path().string();
    if (r.dir.empty()) r.dir = ".";
  }
  YAML::Node root = LoadConfigRoot(config, "scenarios/pursuit_default.yaml");
  if (scenario.is_none()) r.dir = (fs::path(DataDir()) / "scenarios").string();
  ApplyPythonOverrides(root, overrides, kw);
  if (!seed.is_none()) root["seed"] = std::to_string(seed.cast<std::uint64_t>());
  r.cfg = ReadConfig<PursuitScenario>(root);
  return r;
}

py::dict TableToDict(const Table& t) {
  py::dict d;
  for (const auto& c : t.columns) {
    std::vector<double> col = t.Column(c);
    py::array_t<double> a(static_cast<py::ssize_t>(col.size()));
    std::copy(col.begin(), col.end(), a.mutable_data());
    d[py::str(c)] = a;
  }
  return d;
}

py::dict Run(const py::object& scenario, const py::object& overrides, const py::object& seed, const py::kwargs& kw) {
  const Resolved r = Resolve(scenario, overrides, seed, kw);
  PursuitResult res;
  {
    py::gil_scoped_release nogil;
    RunOptions o;
    o.scenario_dir = r.dir;
    res = RunPursuit(r.cfg, o);
  }
  py::dict out;
  out["summary"] = JsonToPython(SummaryJson(res));
  py::dict tables;
  tables["pursuers"] = TableToDict(res.pursuers);
  tables["target"] = TableToDict(res.target);
  tables["estimates"] = TableToDict(res.estimates);
  tables["inputs"] = TableToDict(res.inputs);
  tables["messages"] = TableToDict(res.messages);
  out["tables"] = tables;
  py::list events;
  for (const auto& e : res.events) {
    py::dict ev;
    ev["t"] = e.t;
    ev["pursuer"] = e.pursuer;
    ev["kind"] = e.kind;
    ev["detail"] = e.detail;
    events.append(ev);
  }
  out["events"] = events;
  out["wall_seconds"] = res.wall_seconds;
  return out;
}

py::dict Batch(const py::object& scenario, const py::object& overrides, int trials, int jobs, const py::object& seed,
               const py::kwargs& kw) {
  if (trials < 1) throw ConfigError("trials", std::to_string(trials), "must be an integer >= 1");
  if (jobs < 1) throw ConfigError("jobs", std::to_string(jobs), "must be an integer >= 1");
  const Resolved r = Resolve(scenario, overrides, seed, kw);
  BatchResult b;
  {
    py::gil_scoped_release nogil;
    b = RunBatch(r.cfg, trials, jobs, r.dir);
  }
  py::dict d = JsonToPython(BatchJson(b));
  d["wall_seconds"] = b.wall_seconds;
  return d;
}

}  // namespace

void BindPursuit(py::module_& m) {
  m.def("run", &Run, py::arg("scenario") = py::none(), py::arg("overrides") = py::none(), py::arg("seed") = py::none(),
        "One closed-loop pursuit trial (the code of `netcatch run`).\n\n"
        "scenario: a data/scenarios name ('paper_sim'), a path, a dict of keys, or None (pursuit_default).\n"
        "overrides: {dotted key: value} or ['key=value', ...]; seed: the run seed (default: the scenario's).\n"
        "Returns {'summary': dict, 'tables': {'pursuers'|'target'|'estimates'|'inputs'|'messages': {column:\n"
        "ndarray}}, 'events': [dict], 'wall_seconds': float}. Verdicts of scorer 'envelope' are the envelope\n"
        "model's opinion, not the full-net physics. Raises ConfigError for bad input.");
  m.def("batch", &Batch, py::arg("scenario") = py::none(), py::arg("overrides") = py::none(), py::arg("trials") = 100,
        py::arg("jobs") = 1, py::arg("seed") = py::none(),
        "Seeded Monte Carlo trials in parallel threads (the code of `netcatch batch`); trial i uses seed + i.\n"
        "Returns the summary dict: trials, captures, capture_rate, ci_low, ci_high (Wilson 95 %),\n"
        "failed_trials, mean_time_to_capture, mean_shots_fired, per_trial [dict], wall_seconds.");
}

}  // namespace netcatch::py_bindings
