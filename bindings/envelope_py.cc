// Python: the envelope lookup table and its queries, building a table, and the validation.
//   t = netcatch.EnvelopeTable()                          the shipped table (data/envelope/default.json)
//   t.static(p_S, shooter_vx=0, ...)            -> bool   the paper's test (inside A, outside B)
//   t.time_of_flight(p_S, v_S, ..., capture_fraction=None) -> float crossing time, < 0: hold
//   t.track(shooter_vx=0, ...)                  -> (T, 4, 3) corner positions in S; t.times
//   t.write(path)                               the table file (byte-identical to `netcatch envelope build`'s)
// The build and the validation as plans whose pieces can run on other processes (netcatch.envelopes
// runs them on Dask; netcatch.envelope_build / envelope_validate are its functions):
//   b = EnvelopeBuildPlan(config=None, overrides=None)   b.num_nodes; b.node(i) -> the node's data
//       (a tuple of floats and float64 arrays, picklable); b.assemble([node 0, ...]) -> EnvelopeTable;
//       b.build() -> EnvelopeTable (EnvelopeTable::Build in this process, as the CLI)
//   v = ValidationPlan(config=None, overrides=None)      the draws prepared (PrepareValidation);
//       v.num_draws; v.shoot(first, count) -> [outcome of each draw] (picklable tuples);
//       v.finish([outcome of every draw], wall_seconds) -> summary dict (ScoreValidation);
//       v.validate() -> summary dict (ValidateEnvelope in validation.jobs threads, as the CLI);
//       v.write(dir) -> the CLI's files (draws.csv, summary.json, corners_S.csv, config.resolved.yaml)
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "netcatch/net/envelope_validation.h"
#include "netcatch/net/shoot.h"
#include "py_config.h"

namespace netcatch::py_bindings {
namespace py = pybind11;

namespace {
LaunchConditions Cond(double vx, double vy, double vz, double wind) { return {vx, vy, vz, wind}; }

template <class C>
C LoadPy(const py::object& config, const py::object& overrides, const char* fallback) {
  YAML::Node root = LoadConfigRoot(config, fallback);
  ApplyPythonOverrides(root, overrides, py::kwargs());
  return ReadConfig<C>(root);
}

py::array_t<double> Array(const double* x, std::size_t n) {
  py::array_t<double> a(static_cast<py::ssize_t>(n));
  std::copy(x, x + n, a.mutable_data());
  return a;
}
std::vector<double> Vector(const py::handle& h) {
  const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(h);
  if (!a || a.ndim() != 1) throw py::type_error("expected a 1-d array of floats");
  return {a.data(), a.data() + a.size()};
}

struct BuildPlan {
  EnvelopeBuildConfig cfg;
};

// Node data <-> a picklable tuple (corners, rim, t_open, t_close, support_A, support_B, sheet).
py::tuple NodeTuple(const EnvelopeTable::Node& n) {
  return py::make_tuple(Array(n.corners.data(), n.corners.size()), Array(n.rim.data(), n.rim.size()), n.t_open,
                        n.t_close, Array(n.support_A.data(), n.support_A.size()),
                        Array(n.support_B.data(), n.support_B.size()), Array(n.sheet.data(), n.sheet.size()));
}
EnvelopeTable::Node NodeFrom(const py::handle& h) {
  const auto t = py::reinterpret_borrow<py::tuple>(h);
  if (t.size() != 7) throw py::value_error("an envelope node is a tuple of 7 (EnvelopeBuildPlan.node's)");
  EnvelopeTable::Node n;
  n.corners = Vector(t[0]);
  n.rim = Vector(t[1]);
  n.t_open = t[2].cast<double>();
  n.t_close = t[3].cast<double>();
  const std::vector<double> a = Vector(t[4]), b = Vector(t[5]);
  if (a.size() != n.support_A.size() || b.size() != n.support_B.size())
    throw py::value_error("an envelope node's supports hold 26 values each");
  std::copy(a.begin(), a.end(), n.support_A.begin());
  std::copy(b.begin(), b.end(), n.support_B.begin());
  n.sheet = Vector(t[6]);
  return n;
}

struct ValidationPlan {
  ValidationConfig cfg;
  EnvelopeTable table;
  TriangleMesh mesh;
  ValidationResult res;  // prepared; shot and scored by finish() / validate()
  bool scored = false;
};

// A draw's outcome (the fields ShootValidationDraw fills) <-> a picklable tuple.
py::tuple OutcomeTuple(const ValidationDraw& d) {
  return py::make_tuple(d.status, static_cast<int>(d.truth), d.first_contact_time, d.has_twin, d.twin_status,
                        static_cast<int>(d.twin_truth), d.fire_static, Array(d.tof.data(), d.tof.size()), d.tof_table,
                        Array(d.rim.data(), d.rim.size()), d.late_cross_time, d.late_gauge, d.max_penetration,
                        d.pierced_queries, Array(d.sheet.data(), d.sheet.size()), d.rim_cross.time, d.rim_cross.rho,
                        d.rim_cross.rim, d.rim_cross.sheet, d.t_open, d.t_close);
}
void SetOutcome(const py::handle& h, ValidationDraw& d) {
  const auto t = py::reinterpret_borrow<py::tuple>(h);
  if (t.size() != 21) throw py::value_error("a draw's outcome is a tuple of 21 (ValidationPlan.shoot's)");
  d.status = t[0].cast<std::string>();
  d.truth = static_cast<CaptureVerdict::Outcome>(t[1].cast<int>());
  d.first_contact_time = t[2].cast<double>();
  d.has_twin = t[3].cast<bool>();
  d.twin_status = t[4].cast<std::string>();
  d.twin_truth = static_cast<CaptureVerdict::Outcome>(t[5].cast<int>());
  d.fire_static = t[6].cast<bool>();
  d.tof = Vector(t[7]);
  d.tof_table = t[8].cast<double>();
  d.rim = Vector(t[9]);
  d.late_cross_time = t[10].cast<double>();
  d.late_gauge = t[11].cast<double>();
  d.max_penetration = t[12].cast<double>();
  d.pierced_queries = t[13].cast<long>();
  d.sheet = Vector(t[14]);
  d.rim_cross.time = t[15].cast<double>();
  d.rim_cross.rho = t[16].cast<double>();
  d.rim_cross.rim = t[17].cast<double>();
  d.rim_cross.sheet = t[18].cast<double>();
  d.t_open = t[19].cast<double>();
  d.t_close = t[20].cast<double>();
}

void RequireScored(const ValidationPlan& v) {
  if (!v.scored) throw std::logic_error("ValidationPlan: call finish() or validate() first");
}
}  // namespace

void BindEnvelope(py::module_& m) {
  py::class_<EnvelopeTable>(m, "EnvelopeTable", "A flying-envelope lookup table built from the full net.")
      .def(py::init([](const std::string& path) { return EnvelopeTable::Load(ResolveDataPath(path)); }),
           py::arg("path") = "envelope/default.json",
           "Loads a table (data-folder relative or a path). ConfigError for a missing or malformed file.")
      .def("static",
           [](const EnvelopeTable& t, const Eigen::Vector3d& p, double vx, double vy, double vz, double wind) {
             return t.CapturableStatic(Cond(vx, vy, vz, wind), p);
           },
           py::arg("p_S"), py::arg("shooter_vx") = 0.0, py::arg("shooter_vy") = 0.0, py::arg("shooter_vz") = 0.0,
           py::arg("wind_x") = 0.0, "The paper's static test at target position p_S (m, shooter frame).")
      .def("time_of_flight",
           [](const EnvelopeTable& t, const Eigen::Vector3d& p, const Eigen::Vector3d& v, double vx, double vy,
              double vz, double wind, const py::object& fraction) {
             const LaunchConditions c = Cond(vx, vy, vz, wind);
             return fraction.is_none() ? t.CaptureTimeOfFlight(c, p, v)
                                       : t.CaptureTimeOfFlight(c, p, v, fraction.cast<double>());
           },
           py::arg("p_S"), py::arg("v_S"), py::arg("shooter_vx") = 0.0, py::arg("shooter_vy") = 0.0,
           py::arg("shooter_vz") = 0.0, py::arg("wind_x") = 0.0, py::arg("capture_fraction") = py::none(),
           "Time-of-flight test: crossing time (s) or a negative number when not capturable.")
      .def("track",
           [](const EnvelopeTable& t, double vx, double vy, double vz, double wind) {
             const CornerTrack tr = t.TrackAt(Cond(vx, vy, vz, wind));
             py::array_t<double> a({static_cast<py::ssize_t>(tr.t.size()), py::ssize_t{4}, py::ssize_t{3}});
             auto r = a.mutable_unchecked<3>();
             for (std::size_t k = 0; k < tr.t.size(); ++k)
               for (int i = 0; i < 4; ++i)
                 for (int d = 0; d < 3; ++d) r(k, i, d) = tr.c[k][i][d];
             return a;
           },
           py::arg("shooter_vx") = 0.0, py::arg("shooter_vy") = 0.0, py::arg("shooter_vz") = 0.0,
           py::arg("wind_x") = 0.0, "Interpolated corner positions (T, 4, 3) in the shooter frame, m.")
      .def("write", [](const EnvelopeTable& t, const std::string& path) { t.Write(path); }, py::arg("path"),
           "Writes the table file (the bytes `netcatch envelope build` writes).")
      .def_property_readonly("times", [](const EnvelopeTable& t) { return t.times(); })
      .def_property_readonly("hash", &EnvelopeTable::hash)
      .def_property_readonly("num_nodes", &EnvelopeTable::num_nodes)
      .def_property_readonly("axes", [](const EnvelopeTable& t) {
        py::dict d;
        const char* names[] = {"shooter_vx", "shooter_vy", "shooter_vz", "wind_x"};
        for (int a = 0; a < EnvelopeTable::kAxes; ++a) d[names[a]] = t.axes()[a];
        return d;
      });

  py::class_<BuildPlan>(m, "EnvelopeBuildPlan",
                        "The table build in pieces: one full-net shot per grid node (node(i), GIL released), "
                        "assembled here (netcatch.envelope_build runs the nodes on Dask).")
      .def(py::init([](const py::object& config, const py::object& overrides) {
             return BuildPlan{LoadPy<EnvelopeBuildConfig>(config, overrides, "scenarios/envelope_default.yaml")};
           }),
           py::arg("config") = py::none(), py::arg("overrides") = py::none(),
           "Resolves an `envelope build` config (ConfigError for bad input).")
      .def_property_readonly("num_nodes", [](const BuildPlan& b) { return EnvelopeTable::NumNodes(b.cfg); })
      .def("node",
           [](const BuildPlan& b, int i) {
             EnvelopeTable::Node n;
             {
               py::gil_scoped_release release;
               n = EnvelopeTable::BuildNode(b.cfg, i);
             }
             return NodeTuple(n);
           },
           py::arg("i"), "The full-net shot of grid node i: (corners, rim, t_open, t_close, support_A, support_B, sheet).")
      .def("assemble",
           [](const BuildPlan& b, const py::sequence& nodes) {
             std::vector<EnvelopeTable::Node> v;
             for (const auto& h : nodes) v.push_back(NodeFrom(h));
             return EnvelopeTable::Assemble(b.cfg, v);
           },
           py::arg("nodes"), "The table from every node's data, in node order.")
      .def("build",
           [](const BuildPlan& b) {
             py::gil_scoped_release release;
             return EnvelopeTable::Build(b.cfg);
           },
           "EnvelopeTable::Build in this process (the CLI's way).");

  py::class_<ValidationPlan>(m, "ValidationPlan",
                             "`envelope validate` in pieces: the draws prepared here, the truth shots of any "
                             "range of them anywhere (shoot, GIL released), scored here (finish).")
      .def(py::init([](const py::object& config, const py::object& overrides) {
             ValidationPlan v;
             v.cfg = LoadPy<ValidationConfig>(config, overrides, "scenarios/envelope_validate.yaml");
             try {
               v.table = EnvelopeTable::Load(ResolveDataPath(v.cfg.validation.table));
             } catch (const ConfigError& e) {  // as the CLI: the user gave validation.table
               throw ConfigError("validation.table", e.value(), e.expected());
             }
             v.mesh = LoadTargetMesh(v.cfg.target_mesh, "target_mesh");
             v.res = PrepareValidation(v.cfg, v.table);
             return v;
           }),
           py::arg("config") = py::none(), py::arg("overrides") = py::none(),
           "Resolves an `envelope validate` config, loads its table and mesh, prepares the draws "
           "(ConfigError for bad input).")
      .def_property_readonly("num_draws", [](const ValidationPlan& v) { return v.res.draws.size(); })
      .def("shoot",
           [](const ValidationPlan& v, int first, int count) {
             const int n = static_cast<int>(v.res.draws.size());
             if (first < 0 || count < 0 || first + count > n)
               throw py::index_error("draws " + std::to_string(first) + " .. " + std::to_string(first + count - 1) +
                                     " outside the " + std::to_string(n) + " draws");
             std::vector<ValidationDraw> done(v.res.draws.begin() + first, v.res.draws.begin() + first + count);
             {
               py::gil_scoped_release release;
               for (auto& d : done) ShootValidationDraw(v.cfg, v.table, v.mesh, v.res, d);
             }
             py::list out;
             for (const auto& d : done) out.append(OutcomeTuple(d));
             return out;
           },
           py::arg("first"), py::arg("count"), "Shoots draws first .. first+count-1: their outcomes.")
      .def("finish",
           [](ValidationPlan& v, const py::sequence& outcomes, double wall_seconds, const std::string& engine_json) {
             if (outcomes.size() != v.res.draws.size())
               throw py::value_error(std::to_string(outcomes.size()) + " outcomes given for " +
                                     std::to_string(v.res.draws.size()) + " draws");
             nlohmann::json engine;  // null: no "engine" in summary.json
             if (!engine_json.empty()) {
               engine = nlohmann::json::parse(engine_json, nullptr, /*allow_exceptions=*/false);
               if (!engine.is_object()) throw py::value_error("engine_json: expected a JSON object");
             }
             for (std::size_t i = 0; i < v.res.draws.size(); ++i) SetOutcome(outcomes[i], v.res.draws[i]);
             ScoreValidation(v.cfg, v.table, v.res);
             v.res.wall_seconds = wall_seconds;
             v.res.engine = engine;
             v.scored = true;
             return JsonToPython(v.res.Summary());
           },
           py::arg("outcomes"), py::arg("wall_seconds"), py::arg("engine_json") = "",
           "Scores every draw's outcome: summary.json's dict. engine_json (a JSON object): where the "
           "shots ran, summary.json's \"engine\" (none when empty).")
      .def_property_readonly("jobs", [](const ValidationPlan& v) { return v.cfg.validation.jobs; },
                             "validation.jobs of the resolved config (threads of validate(), the CLI's path).")
      .def("validate",
           [](ValidationPlan& v) {
             {
               py::gil_scoped_release release;
               v.res = ValidateEnvelope(v.cfg, v.table);
             }
             v.scored = true;
             return JsonToPython(v.res.Summary());
           },
           "ValidateEnvelope in this process (validation.jobs threads, the CLI's way): summary.json's dict.")
      .def("write",
           [](const ValidationPlan& v, const std::string& dir) {
             RequireScored(v);
             WriteValidationFiles(dir, v.cfg, v.table, v.res);
           },
           py::arg("dir"), "Writes the CLI's files into the existing folder dir.");
}

}  // namespace netcatch::py_bindings
