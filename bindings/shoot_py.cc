// netcatch.shoot: one net shot at a rigid target (net/shoot.h: full net + FCL contact + capture
// verdict) from Python — `netcatch shoot` as a function, mirroring netcatch.net_shot.
//
// The config is resolved and the target mesh loaded on the Python thread (bad keys and a missing
// mesh raise netcatch.ConfigError there); the shot runs with the GIL released, taking it back for a
// moment every ~50 output times (or 0.2 s) to run the signal handlers, so Ctrl-C stops it
// (KeyboardInterrupt). Large buffers are moved into the returned numpy arrays, not copied.
#include <chrono>
#include <cstdint>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "netcatch/core/output.h"
#include "netcatch/net/shoot.h"
#include "netcatch/net/shoot_map.h"
#include "netcatch/net/warnings.h"
#include "opening_py.h"
#include "py_config.h"

namespace netcatch::py_bindings {
namespace {

// A numpy array owning a vector moved into it (as in net_shot_py.cc).
template <class T>
py::array_t<T> Owning(std::vector<T>&& v, std::vector<py::ssize_t> shape) {
  auto* owned = new std::vector<T>(std::move(v));
  py::capsule free_when_done(owned, [](void* p) noexcept { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<T>(shape, owned->data(), free_when_done);
}

// (T, D) float64 array from T Eigen vectors of size D.
template <class V>
py::array_t<double> Rows(const std::vector<V>& rows) {
  const auto T = static_cast<py::ssize_t>(rows.size());
  const auto D = static_cast<py::ssize_t>(V::RowsAtCompileTime);
  std::vector<double> flat;
  flat.reserve(static_cast<std::size_t>(T * D));
  for (const V& r : rows)
    for (py::ssize_t d = 0; d < D; ++d) flat.push_back(r[d]);
  return Owning(std::move(flat), {T, D});
}

py::dict RunShoot(const py::object& config, const py::object& overrides, const py::kwargs& kwargs) {
  YAML::Node root = LoadConfigRoot(config, "scenarios/shoot_default.yaml");
  ApplyPythonOverrides(root, overrides, kwargs);
  const ShootConfig cfg = ReadConfig<ShootConfig>(root);
  const TriangleMesh mesh = LoadTargetMesh(cfg.target.mesh);
  WarnAll(ShootConfigWarnings(cfg, CentrePath{}));  // the launch (the reach needs a free flight: CLI)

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

  ShotResult r;
  {
    py::gil_scoped_release nogil;
    r = SimulateShot(cfg, mesh, progress);
  }
  if (interrupted) throw py::error_already_set();

  NetShotResult& net = r.net;
  const auto T = static_cast<py::ssize_t>(net.trajectory.t.size());
  const int N = net.model.num_nodes;
  std::vector<double> corners(static_cast<std::size_t>(T) * 12);
  for (py::ssize_t k = 0; k < T; ++k) {
    const double* p = net.trajectory.at(static_cast<std::size_t>(k));
    for (int c = 0; c < 4; ++c)
      for (int d = 0; d < 3; ++d) corners[12 * k + 3 * c + d] = p[3 * net.model.corner_node[c] + d];
  }

  py::dict target;
  target["t"] = Owning(std::vector<double>(r.target.t), {static_cast<py::ssize_t>(r.target.t.size())});
  target["p"] = Rows(r.target.p);
  target["q"] = Rows(r.target.q);
  target["v"] = Rows(r.target.v);
  target["w"] = Rows(r.target.w);

  py::dict contacts;
  const auto Tc = static_cast<py::ssize_t>(r.contacts.t.size());
  contacts["t"] = Owning(std::vector<double>(r.contacts.t), {Tc});
  contacts["num_contacts"] =
      Owning(std::vector<std::int32_t>(r.contacts.num_contacts.begin(), r.contacts.num_contacts.end()), {Tc});
  contacts["max_penetration"] = Owning(std::vector<double>(r.contacts.max_penetration), {Tc});
  contacts["force"] = Rows(r.contacts.force);
  contacts["torque"] = Rows(r.contacts.torque);

  nlohmann::json stats = net.stats.ToJson();
  stats["contact"] = {{"queries", r.contact_queries},
                      {"culled", r.contact_skipped},
                      {"near_substeps", r.near_substeps},
                      {"seconds", r.contact_seconds},
                      {"max_penetration", r.max_penetration},
                      {"first_contact_penetration", r.first_contact_penetration},
                      {"pierced_queries", r.pierced_queries}};

  py::dict out;
  AddOpening(out, net.model, net.trajectory, cfg.launch.direction);  // before the trajectory is moved out
  out["t"] = Owning(std::move(net.trajectory.t), {T});
  out["corners"] = Owning(std::move(corners), {T, 4, 3});
  if (cfg.output.nodes) out["nodes"] = Owning(std::move(net.trajectory.positions), {T, N, 3});
  out["target"] = target;
  out["contacts"] = contacts;
  out["verdict"] = JsonToPython(r.verdict.ToJson());
  out["stats"] = JsonToPython(stats);
  out["status"] = JsonToPython(ToJson(net.status));
  out["wall_seconds"] = net.wall_seconds;
  out["config_yaml"] = ToYaml(cfg);
  return out;
}

// A grid axis given as "LO:HI:N", one number, or a (lo, hi, n) sequence; parsed by the CLI's parser.
GridAxis AxisArg(const py::handle& v, const std::string& name, bool positive) {
  std::string text;
  if (py::isinstance<py::str>(v)) {
    text = v.cast<std::string>();
  } else if (py::isinstance<py::float_>(v) || py::isinstance<py::int_>(v)) {
    text = FormatValue(v.cast<double>());
  } else if (py::isinstance<py::sequence>(v) && py::len(v) == 3) {
    const py::sequence s = v.cast<py::sequence>();
    text = FormatValue(s[0].cast<double>()) + ":" + FormatValue(s[1].cast<double>()) + ":" +
           std::to_string(s[2].cast<long long>());
  } else {
    throw ConfigError(name, py::str(v).cast<std::string>(), "'LO:HI:N', one number or (lo, hi, n)");
  }
  return ParseGridAxis(name, text, positive);
}

py::dict RunShootMap(const py::object& config, const py::object& range, const py::object& offset,
                     const py::object& height, int perturb, double jitter, int jobs, const py::object& overrides,
                     const py::kwargs& kwargs) {
  YAML::Node root = LoadConfigRoot(config, "scenarios/shoot_default.yaml");
  ApplyPythonOverrides(root, overrides, kwargs);
  const ShootConfig cfg = ReadConfig<ShootConfig>(root);
  const TriangleMesh mesh = LoadTargetMesh(cfg.target.mesh);
  MapParams p;
  p.range = AxisArg(range, "range", true);
  p.offset = AxisArg(offset, "offset", false);
  p.height = AxisArg(height, "height", false);
  p.perturb = perturb;
  p.jitter = jitter;
  p.jobs = jobs;
  p.flag_prefix = "";
  WarnAll(NetConfigWarnings(cfg));
  bool interrupted = false;
  const ProgressFn progress = [&](double) {  // called under the map's lock, one thread at a time
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) interrupted = true;
    return !interrupted;
  };
  MapResult r;
  try {
    py::gil_scoped_release nogil;
    r = ShootMap(cfg, mesh, p, progress);
  } catch (const std::runtime_error& e) {
    if (interrupted) throw py::error_already_set();
    throw;
  }
  py::dict cols;
  for (const std::string& c : MapColumns()) cols[c.c_str()] = py::list();
  for (const MapCell& c : r.cells) {
    const CaptureVerdict& v = c.verdict;
    const bool touched = v.first_contact_time >= 0;
    const py::object nan = py::float_(std::nan(""));
    const py::object row[] = {py::float_(c.range), py::float_(c.offset), py::float_(c.height),
                              py::float_(c.p_W.x()), py::float_(c.p_W.y()), py::float_(c.p_W.z()),
                              py::float_(c.p0_W.x()), py::float_(c.p0_W.y()), py::float_(c.p0_W.z()),
                              py::float_(c.t_arrival), py::str(OutcomeName(v.outcome)),
                              touched ? py::object(py::float_(v.first_contact_time)) : nan, py::bool_(v.contact_held),
                              touched ? py::object(py::float_(v.enclosure_depth)) : nan, py::float_(v.contact_time),
                              py::int_(c.twins), py::int_(c.twins_captured), py::float_(c.capture_probability),
                              py::bool_(c.flips()), py::str(c.status), py::float_(c.max_penetration),
                              py::int_(c.pierced_queries)};
    for (std::size_t i = 0; i < MapColumns().size(); ++i) cols[MapColumns()[i].c_str()].cast<py::list>().append(row[i]);
  }
  py::list ranges;
  for (const MapRange& m : r.ranges) {
    py::dict d;
    d["range_m"] = m.range;
    d["t_arrival_s"] = m.aim.t;
    d["aim_x_m"] = m.aim.p_W.x();
    d["aim_y_m"] = m.aim.p_W.y();
    d["aim_z_m"] = m.aim.p_W.z();
    d["aim_lateral_m"] = m.aim.lateral();
    d["aim_drop_m"] = m.aim.drop();
    d["points"] = m.cells;
    d["captured"] = m.captured;
    d["grazed"] = m.grazed;
    d["missed"] = m.missed;
    d["flips"] = m.flips;
    d["captured_radius_m"] = m.captured_radius;
    d["radius_is_lower_bound"] = m.radius_is_lower_bound;
    d["nearest_uncaptured_m"] = m.nearest_uncaptured >= 0 ? m.nearest_uncaptured : std::nan("");
    d["farthest_captured_m"] = m.farthest_captured >= 0 ? m.farthest_captured : std::nan("");
    ranges.append(d);
  }
  py::dict out;
  out["cells"] = cols;
  out["ranges"] = ranges;
  out["reach_m"] = r.reach;
  out["shots"] = r.shots;
  out["timing"] = py::dict(py::arg("wall_seconds") = r.wall_seconds,
                           py::arg("free_flight_seconds") = r.free_flight_seconds,
                           py::arg("shot_seconds_summed") = r.shot_cpu_seconds, py::arg("cpu_seconds") = r.cpu_seconds,
                           py::arg("free_flight_cpu_seconds") = r.free_flight_cpu_seconds, py::arg("jobs") = jobs);
  out["config_yaml"] = ToYaml(cfg);
  return out;
}

}  // namespace

void BindShoot(py::module_& m) {
  m.def("_shoot_map", &RunShootMap, py::arg("config") = py::none(), py::arg("range"), py::arg("offset"),
        py::arg("height") = py::str("0"), py::arg("perturb") = 0, py::arg("jitter") = 0.01, py::arg("jobs") = 1,
        py::arg("overrides") = py::none(),
        "The compiled capture map (net/shoot_map.h); use netcatch.shoot_map, which returns DataFrames.");
  m.def("shoot", &RunShoot, py::arg("config") = py::none(), py::arg("overrides") = py::none(),
        R"doc(Run one net shot at a rigid target: the full net launched as net_shot does, FCL penalty contact
with the target mesh, the target's kinematic path or free rigid-body motion, and the capture
verdict (captured / grazed / missed) -- `netcatch shoot` as a function.

config     None (the data folder's scenarios/shoot_default.yaml), a path to a YAML scenario, or a
           nested dict of keys (absent keys keep their in-class defaults).
overrides  a dict of dotted keys -> values, e.g. {"target.position": [8, 0.05, -0.75],
           "capture.stop_at_verdict": False}, or a list of "key=value" strings (YAML values), as
           for `netcatch shoot --set`. The shot ends at its verdict (capture.stop_at_verdict,
           default true, as the CLI); False runs the whole duration (`--full-window`).
**kwargs   more overrides by top-level key, "__" standing for ".": duration=0.6,
           target__motion="free".

Bad keys or values, and a missing or open target mesh, raise netcatch.ConfigError naming the key.
The GIL is released while the shot runs; Ctrl-C stops it (KeyboardInterrupt). A run that fails
is not an exception: see result["status"] (the verdict is then taken on what was simulated).

Returns a dict:
  t            (T,) float64, s, output times reached
  corners      (T, 4, 3) float64, m, world: the corner masses
  nodes        (T, N, 3) float64, m, world: every node (only when output.nodes is true)
  target       dict: t (T,), p (T, 3) m, q (T, 4) unit quaternion body->world (w, x, y, z),
               v (T, 3) m/s, w (T, 3) rad/s (world)
  contacts     dict: t (T,), num_contacts (T,) int32, max_penetration (T,) m,
               force (T, 3) N and torque (T, 3) N m on the target (world, about its centre of mass)
  verdict      dict: outcome (captured | grazed | missed), first_contact_time (s, -1 = none),
               contact_held, enclosure_depth (m), contact_time, approach_axis, final_contacts,
               window_end, note
  stats        dict, integrator statistics plus contact {queries, culled, near_substeps, seconds,
               max_penetration (m, over every query), first_contact_penetration (m, of the first
               query that found a contact: how deep it got before it was seen), pierced_queries
               (queries in which a thread or node reached the target's surface: the net may have
               passed through it, contact.h)}
  opening, opening_history  the opening metrics, as in netcatch.net_shot (net/opening.h)
  status       dict {"status", "solver_flag", "message", "t_reached"}
  wall_seconds float, s of wall time of the shot
  config_yaml  str, the resolved config)doc");
}

}  // namespace netcatch::py_bindings
