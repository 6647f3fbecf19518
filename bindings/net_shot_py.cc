// netcatch.net_shot: one free-flight net shot (net/net_shot.h) from Python.
//
// The config is resolved on the Python thread (it touches Python objects); the integration runs
// with the GIL released. Every ~50 output times (or 0.2 s of wall time) the progress callback takes
// the GIL back for a moment and runs the Python signal handlers, so Ctrl-C stops a long run and
// raises KeyboardInterrupt. The trajectory buffers are moved out of the result into capsules owned
// by the returned numpy arrays: no copy of the (T, N, 3) node array.
#include <chrono>
#include <memory>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "netcatch/core/output.h"
#include "netcatch/net/net_shot.h"
#include "opening_py.h"
#include "netcatch/net/warnings.h"
#include "py_config.h"

namespace netcatch::py_bindings {
namespace {

// A numpy array viewing a vector that it owns from now on (moved in, freed with the array).
template <class T>
py::array_t<T> OwningArray(std::vector<T>&& v, std::vector<py::ssize_t> shape) {
  auto* owned = new std::vector<T>(std::move(v));
  py::capsule free_when_done(owned, [](void* p) noexcept { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<T>(shape, owned->data(), free_when_done);
}

py::dict RunNetShot(const py::object& config, const py::object& overrides, const py::kwargs& kwargs) {
  YAML::Node root = LoadConfigRoot(config, "scenarios/net_default.yaml");
  ApplyPythonOverrides(root, overrides, kwargs);
  const NetShotConfig cfg = ReadConfig<NetShotConfig>(root);
  WarnAll(NetConfigWarnings(cfg));

  // Checked with the GIL held; set when a signal handler raised (its error stays set until we
  // return to Python, where error_already_set hands it on).
  bool interrupted = false;
  long calls_since_check = 0;
  auto last_check = std::chrono::steady_clock::now();
  const ProgressFn progress = [&](double) {
    const auto now = std::chrono::steady_clock::now();
    if (++calls_since_check < 50 && now - last_check < std::chrono::milliseconds(200)) return true;
    calls_since_check = 0;
    last_check = now;
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) interrupted = true;
    return !interrupted;
  };

  NetShotResult r;
  {
    py::gil_scoped_release nogil;
    r = SimulateNet(cfg, progress);
  }
  if (interrupted) throw py::error_already_set();

  const auto T = static_cast<py::ssize_t>(r.trajectory.t.size());
  const int N = r.model.num_nodes;

  // corners: a small contiguous copy, so it never aliases `nodes`.
  std::vector<double> corners(static_cast<std::size_t>(T) * 12);
  for (py::ssize_t k = 0; k < T; ++k) {
    const double* p = r.trajectory.at(static_cast<std::size_t>(k));
    for (int c = 0; c < 4; ++c)
      for (int d = 0; d < 3; ++d) corners[12 * k + 3 * c + d] = p[3 * r.model.corner_node[c] + d];
  }
  std::vector<std::int32_t> threads(2 * static_cast<std::size_t>(r.model.num_threads()));
  for (int j = 0; j < r.model.num_threads(); ++j) {
    threads[2 * j] = r.model.ti[j];
    threads[2 * j + 1] = r.model.tj[j];
  }
  std::vector<std::int32_t> corner_nodes(r.model.corner_node.begin(), r.model.corner_node.end());

  py::dict out;
  AddOpening(out, r.model, r.trajectory, cfg.launch.direction);  // before the trajectory is moved out
  out["t"] = OwningArray(std::move(r.trajectory.t), {T});
  out["nodes"] = OwningArray(std::move(r.trajectory.positions), {T, N, 3});
  out["corners"] = OwningArray(std::move(corners), {T, 4, 3});
  out["masses"] = OwningArray(std::move(r.model.mass), {N});
  out["threads"] = OwningArray(std::move(threads), {r.model.num_threads(), 2});
  out["corner_nodes"] = OwningArray(std::move(corner_nodes), {4});
  out["stats"] = JsonToPython(r.stats.ToJson());
  out["status"] = JsonToPython(ToJson(r.status));
  out["wall_seconds"] = r.wall_seconds;
  out["config_yaml"] = ToYaml(cfg);
  return out;
}

}  // namespace

void BindNetShot(py::module_& m) {
  m.def("net_shot", &RunNetShot, py::arg("config") = py::none(), py::arg("overrides") = py::none(),
        R"doc(Run one free-flight net shot: build the net, launch it from the folded state, integrate with
solver.method, and record every node at the output times 0, 1/output.rate_hz, ..., duration.

config     None (the data folder's scenarios/net_default.yaml), a path to a YAML scenario
           (its `includes:` resolved), or a nested dict of keys, e.g.
           {"net": {"nodes_per_side": 10}, "duration": 0.1}; keys absent from a dict keep
           their defaults (netcatch.defaults()).
overrides  a dict of dotted keys -> values, e.g. {"solver.method": "explicit",
           "launch.direction": [1, 0, 1]}, or a list of "key=value" strings whose values are
           YAML text, as for `netcatch net --set`.
**kwargs   more overrides by top-level key, "__" standing for ".":
           duration=0.1, solver__method="explicit", net={"nodes_per_side": 7}.

Bad keys or values raise netcatch.ConfigError (a ValueError) naming the key, the value and what
was expected, exactly as the CLI reports them. Ctrl-C stops the run (KeyboardInterrupt); the
GIL is released while integrating. A run that fails (integrator failure, non-finite state,
solver.timeout) is not an exception: see result["status"]; its trajectory is the partial one.

Returns a dict:
  t            (T,) float64, s, output times reached
  nodes        (T, N, 3) float64, m, world: every node (N = Ns^2 + 4; knot (a, b) is a*Ns + b)
  corners      (T, 4, 3) float64, m: the corner masses, == nodes[:, corner_nodes]
  masses       (N,) float64, kg per node (eq. (1))
  threads      (M, 2) int32, end nodes of each thread (grid threads, then the 4 corner threads)
  corner_nodes (4,) int32, node index of each corner mass
  stats        dict, integrator statistics (method, steps, rhs_evals, jac_evals, CVODE counters, ...)
  opening      dict, the opening summary of stats.json's "opening" (net/opening.h): max_mouth_fraction,
               t_at_max_s, axial_distance_at_max_m, mouth_fraction_at_axial_distance {"4m", ...}, ...
  opening_history dict of (T,) float64 arrays, the columns of opening.csv (t_s, mouth_area_m2,
               mouth_fraction, distance_m, axial_distance_m, ..., pocket_area_m2, dir_x/y/z)
  status       dict {"status": complete | integrator_failure | non_finite | timeout,
               "solver_flag", "message", "t_reached"}
  wall_seconds float, s of wall time spent integrating
  config_yaml  str, the resolved config (feed it back as a scenario file to repeat the run))doc");
}

}  // namespace netcatch::py_bindings
