// Python: the envelope lookup table and its queries, building a table, and the validation.
//   t = netcatch.EnvelopeTable()                          the shipped table (data/envelope/default.json)
//   t.static(p_S, shooter_vx=0, ...)            -> bool   the paper's test (inside A, outside B)
//   t.time_of_flight(p_S, v_S, ..., capture_fraction=None) -> float crossing time, < 0: hold
//   t.track(shooter_vx=0, ...)                  -> (T, 4, 3) corner positions in S; t.times
//   netcatch.envelope_build(config=None, overrides=None, out=None) -> EnvelopeTable
//   netcatch.envelope_validate(config=None, overrides=None) -> dict (summary.json's content)
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "netcatch/net/envelope_validation.h"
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
      .def_property_readonly("times", [](const EnvelopeTable& t) { return t.times(); })
      .def_property_readonly("hash", &EnvelopeTable::hash)
      .def_property_readonly("num_nodes", &EnvelopeTable::num_nodes)
      .def_property_readonly("axes", [](const EnvelopeTable& t) {
        py::dict d;
        const char* names[] = {"shooter_vx", "shooter_vy", "shooter_vz", "wind_x"};
        for (int a = 0; a < EnvelopeTable::kAxes; ++a) d[names[a]] = t.axes()[a];
        return d;
      });

  m.def(
      "envelope_build",
      [](const py::object& config, const py::object& overrides, const py::object& out) {
        const auto cfg = LoadPy<EnvelopeBuildConfig>(config, overrides, "scenarios/envelope_default.yaml");
        EnvelopeTable t;
        {
          py::gil_scoped_release release;
          t = EnvelopeTable::Build(cfg);
        }
        if (!out.is_none()) t.Write(out.cast<std::string>());
        return t;
      },
      py::arg("config") = py::none(), py::arg("overrides") = py::none(), py::arg("out") = py::none(),
      "Builds a table with the full net (writes it to `out` if given). ConfigError for bad input.");
  m.def(
      "envelope_validate",
      [](const py::object& config, const py::object& overrides) {
        const auto cfg = LoadPy<ValidationConfig>(config, overrides, "scenarios/envelope_validate.yaml");
        const EnvelopeTable table = EnvelopeTable::Load(ResolveDataPath(cfg.validation.table));
        nlohmann::json summary;
        {
          py::gil_scoped_release release;
          summary = ValidateEnvelope(cfg, table).Summary();
        }
        return JsonToPython(summary);
      },
      py::arg("config") = py::none(), py::arg("overrides") = py::none(),
      "Validates the envelope against the full net + contact verdict; returns summary.json's dict.");
}

}  // namespace netcatch::py_bindings
