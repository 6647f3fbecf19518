// netcatch.run / netcatch.batch: the closed pursuit loop (pursuit/runner.h) from Python.
//
// The scenario is resolved on the Python thread (a data/scenarios name such as "paper_sim", a path,
// a dict of keys, or None for pursuit_default; overrides as for net_shot); the run or the batch then
// runs with the GIL released. Results: run -> {"summary": dict, "tables": {name: {column: ndarray}},
// "events": [dict]}; batch -> the dict of summary.json (trials, captures, capture_rate, ci_low,
// ci_high, failed_trials, per_trial...). A bad key raises netcatch.ConfigError.
//
// netcatch.PursuitSim: the same trial stepped from Python (pursuit/sim.h PursuitSim, the object
// `netcatch run` and `batch` step), its state read as numpy arrays, commands injected, and a Python
// estimator plugged in behind the C++ interface (estimation.method: python, estimator_py.h).
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "estimator_py.h"
#include "netcatch/pursuit/runner.h"
#include "netcatch/pursuit/sim.h"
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
  WarnAll(ScenarioWarnings(r.cfg));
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

// The envelope of a scenario (BuildEnvelope(fire, gun): one full-net shot + model), built once and
// handed to several batches: netcatch.sweep keeps one per worker process and fire/gun settings.
struct PyEnvelope {
  std::shared_ptr<const Envelope> env;
  std::string key;  // the fire and gun sections it was built from (YAML), checked by batch()
};

std::string EnvelopeKey(const PursuitScenario& cfg) { return "fire:\n" + ToYaml(cfg.fire) + "gun:\n" + ToYaml(cfg.gun); }

PyEnvelope BuildPyEnvelope(const py::object& scenario, const py::object& overrides, const py::kwargs& kw) {
  const Resolved r = Resolve(scenario, overrides, py::none(), kw);
  PyEnvelope out;
  out.key = EnvelopeKey(r.cfg);
  py::gil_scoped_release nogil;
  out.env = std::make_shared<const Envelope>(BuildEnvelope(r.cfg.fire, r.cfg.gun));
  return out;
}

py::dict ResolveScenario(const py::object& scenario, const py::object& overrides, const py::object& seed,
                         const py::kwargs& kw) {
  Resolved r = Resolve(scenario, overrides, seed, kw);
  py::dict d;
  PyDictWriter w(d);
  r.cfg.Visit(w);
  return d;
}

py::list ScenarioWarningsPy(const py::object& scenario, const py::object& overrides) {
  py::list out;
  for (const std::string& w : ScenarioWarnings(Resolve(scenario, overrides, py::none(), py::kwargs()).cfg))
    out.append(py::str(w));
  return out;
}

py::dict Batch(const py::object& scenario, const py::object& overrides, int trials, int jobs, const py::object& seed,
               const py::object& envelope, const py::kwargs& kw) {
  if (trials < 1) throw ConfigError("trials", std::to_string(trials), "must be an integer >= 1");
  if (jobs < 1) throw ConfigError("jobs", std::to_string(jobs), "must be an integer >= 1");
  const Resolved r = Resolve(scenario, overrides, seed, kw);
  WarnAll(ScenarioWarnings(r.cfg));
  std::shared_ptr<const Envelope> env;
  if (!envelope.is_none()) {
    const auto& e = envelope.cast<const PyEnvelope&>();
    if (e.key != EnvelopeKey(r.cfg))
      throw ConfigError("envelope", "a PursuitEnvelope of other fire/gun settings",
                        "the envelope pursuit_envelope() built for this scenario's fire and gun sections");
    env = e.env;
  }
  BatchResult b;
  {
    py::gil_scoped_release nogil;
    b = RunBatch(r.cfg, trials, jobs, r.dir, {}, env);
  }
  py::dict d = JsonToPython(BatchJson(b));
  d["wall_seconds"] = b.wall_seconds;
  return d;
}

// netcatch.PursuitSim. Members are destroyed in reverse order: the simulation (which holds the
// Python estimators) before the plug-in and the logger it points to.
class PySim {
 public:
  PySim(const py::object& scenario, const py::object& overrides, const py::object& seed, const py::object& estimator,
        bool uses_comms, bool log, const py::kwargs& kw)
      : stats_(std::make_shared<EstimatorCallStats>()) {
    Resolved r = Resolve(scenario, overrides, seed, kw);
    WarnAll(ScenarioWarnings(r.cfg));
    RunOptions o;
    o.scenario_dir = r.dir;
    o.log = log;
    if (!estimator.is_none()) {
      // estimator= makes the primary estimator the Python one (estimation.method: python).
      r.cfg.estimation.method = "python";
      o.estimator_plugin = MakePythonEstimatorPlugin(estimator, uses_comms, stats_);
    }
    plugin_ = o.estimator_plugin;
    if (log) logger_ = std::make_unique<TableLogger>();
    {
      py::gil_scoped_release nogil;  // the envelope build; the estimator factory takes the GIL back
      sim_ = std::make_unique<PursuitSim>(r.cfg, o);
    }
    if (logger_) sim_->AddObserver(logger_.get());
  }

  bool Step() {
    py::gil_scoped_release nogil;
    return sim_->Step();
  }
  bool RunUntil(double t) {
    py::gil_scoped_release nogil;
    return sim_->RunUntil(t);
  }
  py::dict Run() {
    {
      py::gil_scoped_release nogil;
      sim_->Run();
    }
    return Summary();
  }
  py::dict Finish() {
    {
      py::gil_scoped_release nogil;
      sim_->Finish();
    }
    return Summary();
  }
  py::dict Summary() const { return JsonToPython(SummaryJson(sim_->result())); }

  void Command(const py::object& mode, const py::object& pursuers) {
    Mode md;
    if (py::isinstance<py::str>(mode)) md = ParseMode(mode.cast<std::string>(), "mode");
    else {
      const int k = mode.cast<int>();
      if (k < 0 || k > static_cast<int>(Mode::kCapture))
        throw ConfigError("mode", std::to_string(k), "a mode name (takeoff | hold | search | track | surround | "
                                                     "capture) or its index 0-5");
      md = static_cast<Mode>(k);
    }
    std::vector<int> who;
    if (!pursuers.is_none()) {
      if (py::isinstance<py::int_>(pursuers)) who.push_back(pursuers.cast<int>());
      else
        for (const auto& h : pursuers) who.push_back(h.cast<int>());
    }
    for (int i : who)
      if (i < 0 || i >= sim_->num_pursuers())
        throw ConfigError("pursuers", std::to_string(i),
                          "pursuer indices 0-" + std::to_string(sim_->num_pursuers() - 1));
    sim_->Command(md, who);
  }
  void SetTargetWaypoint(const py::object& p, double speed) {
    const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(p);
    if (!a || a.size() != 3)
      throw ConfigError("p", std::string(py::repr(p)), "a target waypoint [x, y, z] in m (world)");
    const Vec3 w(a.data()[0], a.data()[1], a.data()[2]);
    if (!w.allFinite()) throw ConfigError("p", std::string(py::repr(p)), "finite coordinates");
    if (!(speed > 0) || !std::isfinite(speed)) throw ConfigError("speed", std::to_string(speed), "a speed > 0 in m/s");
    sim_->SetTargetWaypoint(w, speed);
  }

  // The vehicles at time() (see sim.h for the instant): arrays over the pursuers.
  py::dict Pursuers() const {
    const int n = sim_->num_pursuers();
    py::array_t<double> p({n, 3}), v({n, 3}), q({n, 4}), w({n, 3}), a_des({n, 3}), slot({n, 3});
    py::array_t<double> thrust(n), dwell(n), gimbal_error(n);
    py::array_t<int> mode(n), commanded(n);
    py::array_t<bool> armed(n), cap_est(n), cap_true(n), has_net(n);
    for (int i = 0; i < n; ++i) {
      const PursuerState& s = sim_->pursuer(i);
      for (int k = 0; k < 3; ++k) {
        p.mutable_at(i, k) = s.s.p(k);
        v.mutable_at(i, k) = s.s.v(k);
        w.mutable_at(i, k) = s.s.w(k);
        a_des.mutable_at(i, k) = s.a_des(k);
        slot.mutable_at(i, k) = s.slot_p(k);
      }
      q.mutable_at(i, 0) = s.s.q.w();
      q.mutable_at(i, 1) = s.s.q.x();
      q.mutable_at(i, 2) = s.s.q.y();
      q.mutable_at(i, 3) = s.s.q.z();
      thrust.mutable_at(i) = s.s.f;
      dwell.mutable_at(i) = s.Dwell(sim_->time());
      gimbal_error.mutable_at(i) = s.gimbal_error;
      mode.mutable_at(i) = static_cast<int>(s.modes.active());
      commanded.mutable_at(i) = static_cast<int>(s.modes.commanded());
      armed.mutable_at(i) = s.armed;
      cap_est.mutable_at(i) = s.capturable_est;
      cap_true.mutable_at(i) = s.capturable_true;
      has_net.mutable_at(i) = s.has_net;
    }
    py::dict d;
    d["p"] = p;
    d["v"] = v;
    d["q"] = q;
    d["w"] = w;
    d["thrust"] = thrust;
    d["mode"] = mode;
    d["commanded"] = commanded;
    d["a_des"] = a_des;
    d["slot"] = slot;
    d["gimbal_error"] = gimbal_error;
    d["capturable_est"] = cap_est;
    d["capturable_true"] = cap_true;
    d["armed"] = armed;
    d["dwell"] = dwell;
    d["has_net"] = has_net;
    return d;
  }
  py::dict Target() const {
    const TargetState& t = sim_->target();
    py::dict d;
    d["p"] = py::array_t<double>(3, t.p.data());
    d["v"] = py::array_t<double>(3, t.v.data());
    d["a"] = py::array_t<double>(3, t.a.data());
    return d;
  }
  py::dict Estimates(int k) const {
    if (k < 0 || k >= static_cast<int>(sim_->num_networks()))
      throw ConfigError("network", std::to_string(k),
                        "an estimator index 0-" + std::to_string(sim_->num_networks() - 1) +
                            " (0: estimation.method, 1..: output.compare_estimators)");
    const CooperativeEstimationNetwork& net = sim_->network(static_cast<std::size_t>(k));
    const int n = sim_->num_pursuers();
    py::array_t<double> x({n, 6}), cov({n, 6, 6});
    py::array_t<bool> init(n);
    for (int i = 0; i < n; ++i) {
      const bool ok = net.Initialised(i);
      init.mutable_at(i) = ok;
      const Vec6 xi = net.Estimate(i);
      const Mat6 Pi = net.Covariance(i);
      for (int a = 0; a < 6; ++a) {
        x.mutable_at(i, a) = ok ? xi(a) : std::numeric_limits<double>::quiet_NaN();
        for (int b = 0; b < 6; ++b) cov.mutable_at(i, a, b) = ok ? Pi(a, b) : std::numeric_limits<double>::quiet_NaN();
      }
    }
    py::dict d;
    d["x"] = x;
    d["cov"] = cov;
    d["initialised"] = init;
    d["method"] = sim_->result().estimator_names.at(static_cast<std::size_t>(k));
    return d;
  }
  py::dict Tables() const {
    if (!logger_) throw py::value_error("PursuitSim(log=False) keeps no tables: build it with log=True");
    py::dict tables;
    tables["pursuers"] = TableToDict(logger_->pursuers);
    tables["target"] = TableToDict(logger_->target);
    tables["estimates"] = TableToDict(logger_->estimates);
    tables["inputs"] = TableToDict(logger_->inputs);
    tables["messages"] = TableToDict(logger_->messages);
    return tables;
  }
  py::dict EstimatorStats() const {
    py::dict d;
    d["calls"] = stats_->calls.load();
    d["seconds"] = static_cast<double>(stats_->nanoseconds.load()) * 1e-9;
    return d;
  }

  const PursuitSim& sim() const { return *sim_; }

 private:
  std::shared_ptr<EstimatorCallStats> stats_;
  std::shared_ptr<EstimatorPlugin> plugin_;
  std::unique_ptr<TableLogger> logger_;
  std::unique_ptr<PursuitSim> sim_;
};

}  // namespace

void BindPursuit(py::module_& m) {
  py::class_<PySim>(m, "PursuitSim", R"doc(One closed-loop pursuit trial stepped from Python: the code `netcatch run` and
`netcatch batch` run (pursuit/sim.h), one control step per step().

    sim = netcatch.PursuitSim("paper_sim", seed=7, overrides={"duration": 10})
    while sim.step(): ...                     # or sim.run_until(5.0); sim.run()
    sim.pursuers()["p"]                       # (n, 3) m, world; see pursuers() for every field
    sim.target()["p"]; sim.estimates()["x"]   # (3,), (n, 6) [p; v]
    sim.command("capture", [0]); sim.set_target_waypoint([10, 0, 5], speed=3.0)
    sim.finish()                              # the summary dict of netcatch.run

scenario, overrides, seed, **kwargs: as for netcatch.run. log=True keeps the tables of netcatch.run
(tables()). estimator: a callable estimator(pursuer) -> object with initialise / predict / update
(each returning (x (6,), P (6, 6))); it sets estimation.method to python, each pursuer gets its own
object fed what plkf gets (own bearings), or with estimator_uses_comms=True what stt gets (own and
received bearings, the neighbours' priors). A method that raises or returns a wrong shape ends the
trial with status estimator_error naming it. The GIL is released while C++ runs.)doc")
      .def(py::init<const py::object&, const py::object&, const py::object&, const py::object&, bool, bool,
                    const py::kwargs&>(),
           py::arg("scenario") = py::none(), py::arg("overrides") = py::none(), py::arg("seed") = py::none(),
           py::arg("estimator") = py::none(), py::arg("estimator_uses_comms") = false, py::arg("log") = false)
      .def("step", &PySim::Step, "One control step; False once the run has ended.")
      .def("run_until", &PySim::RunUntil, py::arg("t"),
           "Steps while the run goes on and time < t (s); finishes the run if it ended. True while it goes on.")
      .def("run", &PySim::Run, "Runs to the end; returns the summary.")
      .def("finish", &PySim::Finish, "Scores the shots in flight, ends the run; returns the summary (idempotent).")
      .def("summary", &PySim::Summary, "The summary so far (totals after finish()).")
      .def("command", &PySim::Command, py::arg("mode"), py::arg("pursuers") = py::none(),
           "A ground-station mode command (name or index 0-5) for the listed pursuers (None: all), applied at\n"
           "the next control step.")
      .def("set_target_waypoint", &PySim::SetTargetWaypoint, py::arg("p"), py::arg("speed"),
           "From the next physics step the target flies to p (m, world) at most at speed (m/s) and hovers there.")
      .def("pursuers", &PySim::Pursuers,
           "The pursuers at time: p v w (n, 3) m, m/s, rad/s (world; w body), q (n, 4) body->world wxyz,\n"
           "thrust (n,) N, mode / commanded (n,) int (MODE_NAMES), a_des (n, 3) m/s^2, slot (n, 3) m,\n"
           "gimbal_error (n,) rad, capturable_est / capturable_true / armed / has_net (n,) bool, dwell (n,) s.")
      .def("target", &PySim::Target, "The true target: p (3,) m, v m/s, a m/s^2 (world).")
      .def("estimates", &PySim::Estimates, py::arg("network") = 0,
           "Estimator `network` (0: estimation.method, 1..: output.compare_estimators): x (n, 6) [p; v] m, m/s\n"
           "world, cov (n, 6, 6), initialised (n,) bool (x, cov NaN before), method.")
      .def("tables", &PySim::Tables, "The log tables so far (log=True), as netcatch.run's 'tables'.")
      .def_property_readonly("estimator_stats", &PySim::EstimatorStats,
                             "Python estimator callbacks so far: calls and seconds (wall, GIL taking included).")
      .def_property_readonly("time", [](const PySim& s) { return s.sim().time(); }, "s, start of the next step")
      .def_property_readonly("step_index", [](const PySim& s) { return s.sim().step_index(); })
      .def_property_readonly("total_steps", [](const PySim& s) { return s.sim().total_steps(); })
      .def_property_readonly("finished", [](const PySim& s) { return s.sim().finished(); })
      .def_property_readonly("num_pursuers", [](const PySim& s) { return s.sim().num_pursuers(); })
      .def_property_readonly("control_dt", [](const PySim& s) { return s.sim().control_dt(); }, "s")
      .def_property_readonly("estimation_dt", [](const PySim& s) { return s.sim().estimation_dt(); }, "s");

  m.def("run", &Run, py::arg("scenario") = py::none(), py::arg("overrides") = py::none(), py::arg("seed") = py::none(),
        "One closed-loop pursuit trial (the code of `netcatch run`).\n\n"
        "scenario: a data/scenarios name ('paper_sim'), a path, a dict of keys, or None (pursuit_default).\n"
        "overrides: {dotted key: value} or ['key=value', ...]; seed: the run seed (default: the scenario's).\n"
        "Returns {'summary': dict, 'tables': {'pursuers'|'target'|'estimates'|'inputs'|'messages': {column:\n"
        "ndarray}}, 'events': [dict], 'wall_seconds': float}. Verdicts of scorer 'envelope' are the envelope\n"
        "model's opinion, not the full-net physics. Raises ConfigError for bad input.");
  m.def("batch", &Batch, py::arg("scenario") = py::none(), py::arg("overrides") = py::none(), py::arg("trials") = 100,
        py::arg("jobs") = 1, py::arg("seed") = py::none(), py::arg("envelope") = py::none(),
        "Seeded Monte Carlo trials in parallel threads (the code of `netcatch batch`); trial i uses seed + i.\n"
        "Returns the summary dict: trials, captures, capture_rate, ci_low, ci_high (Wilson 95 %),\n"
        "failed_trials, mean_time_to_capture, mean_shots_fired, per_trial [dict], wall_seconds.\n"
        "envelope: a PursuitEnvelope of the same fire/gun settings (pursuit_envelope()), reused instead of\n"
        "building one (ConfigError if its settings differ).");
  py::class_<PyEnvelope>(m, "PursuitEnvelope",
                         "The envelope model of a scenario's fire and gun settings (one full-net shot), for batch().")
      .def_property_readonly("build_seconds", [](const PyEnvelope& e) { return e.env->build_seconds; },
                             "wall time of the build (s)")
      .def_property_readonly("key", [](const PyEnvelope& e) { return e.key; },
                             "the fire and gun sections it was built from (YAML)");
  m.def("pursuit_envelope", &BuildPyEnvelope, py::arg("scenario") = py::none(), py::arg("overrides") = py::none(),
        "Builds the envelope batch() would build for this scenario (GIL released); pass it as batch(envelope=).");
  m.def("scenario_warnings", &ScenarioWarningsPy, py::arg("scenario") = py::none(), py::arg("overrides") = py::none(),
        "The warnings run()/batch() raise (UserWarning) for this scenario, as strings, not raised: netcatch.sweep\n"
        "warns them once in the client, its tasks not again. Raises ConfigError like run().");
  m.def("resolve_scenario", &ResolveScenario, py::arg("scenario") = py::none(), py::arg("overrides") = py::none(),
        py::arg("seed") = py::none(),
        "The pursuit scenario run()/batch() would run with the same arguments, read and checked but not run, as\n"
        "a nested dict (the content of config.resolved.yaml). Raises ConfigError like run().");
}

}  // namespace netcatch::py_bindings
