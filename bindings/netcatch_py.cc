// The compiled core `netcatch._core` of the Python package `netcatch` (bindings/python/netcatch):
// version, ConfigError, the config schema (defaults, describe, resolve_config) and the free-flight
// net shot (net_shot_py.cc). Thin: everything is C++ from
// core/ and net/; the schema's Visit() drives every key listed here, so nothing can drift.
#include <pybind11/pybind11.h>

#include <functional>

#include "netcatch/net/envelope_table.h"
#include "netcatch/net/envelope_validation.h"
#include "netcatch/net/net_config.h"
#include "netcatch/net/shoot.h"
#include "netcatch/pursuit/scenario.h"
#include "py_config.h"
#ifdef NETCATCH_HAS_RENDER
#include "netcatch/render/vision_scenes.h"
#include "netcatch/vision_bridge/vision_sensor.h"
#endif

#ifndef NETCATCH_VERSION
#error "NETCATCH_VERSION must be defined by the build (bindings/CMakeLists.txt)"
#endif

namespace netcatch::py_bindings {
void BindNetShot(py::module_& m);  // net_shot_py.cc
void BindPursuit(py::module_& m);  // pursuit_py.cc
void BindEnvelope(py::module_& m);  // envelope_py.cc
#ifdef NETCATCH_HAS_RENDER
void BindVision(py::module_& m);   // vision_py.cc
#endif
void BindShoot(py::module_& m);    // shoot_py.cc
}  // namespace netcatch::py_bindings

namespace {
namespace py = pybind11;
using netcatch::NetShotConfig;
using netcatch::py_bindings::PyDictWriter;
using netcatch::py_bindings::PyRowWriter;

// Every command's schema (issue 14, D5): name, the default scenario, and what a schema offers.
struct Schema {
  const char* name;
  const char* default_scenario;  // relative to the data folder
  std::function<py::dict()> defaults;
  std::function<py::list()> describe;
  std::function<py::dict(const YAML::Node&)> resolve;
};

template <class C>
Schema MakeSchema(const char* name, const char* default_scenario) {
  return {name, default_scenario,
          [] {
            C c;
            py::dict d;
            PyDictWriter w(d);
            c.Visit(w);
            return d;
          },
          [] {
            C c;
            py::list rows;
            PyRowWriter w(rows);
            c.Visit(w);
            return rows;
          },
          [](const YAML::Node& root) {
            C c = netcatch::ReadConfig<C>(root);
            py::dict d;
            PyDictWriter w(d);
            c.Visit(w);
            return d;
          }};
}

const std::vector<Schema>& Schemas() {
  static const std::vector<Schema> s = {
      MakeSchema<NetShotConfig>("net", "scenarios/net_default.yaml"),
      MakeSchema<netcatch::ShootConfig>("shoot", "scenarios/shoot_default.yaml"),
      MakeSchema<netcatch::EnvelopeBuildConfig>("envelope_build", "scenarios/envelope_default.yaml"),
      MakeSchema<netcatch::ValidationConfig>("envelope_validate", "scenarios/envelope_validate.yaml"),
      MakeSchema<netcatch::pursuit::PursuitScenario>("pursuit", "scenarios/pursuit_default.yaml"),
#ifdef NETCATCH_HAS_RENDER
      MakeSchema<netcatch::render::VisionRunConfig>("vision", "scenarios/vision_default.yaml"),
#endif
  };
  return s;
}

const Schema& SchemaNamed(const std::string& name) {
  std::string names;
  for (const Schema& s : Schemas()) {
    if (name == s.name) return s;
    if (!names.empty()) names += ", ";
    names += s.name;
  }
  throw netcatch::ConfigError("schema", "'" + name + "'", "expected one of " + names);
}

// The schema of a scenario's top-level keys when none is named: the command whose sections it has.
std::string GuessSchema(const YAML::Node& root) {
  if (!root.IsMap()) return "net";
  auto has = [&](const char* k) { return static_cast<bool>(root[k]); };
  if (has("pursuers") || has("formation") || has("estimation") || has("fire")) return "pursuit";
  if (has("validation")) return "envelope_validate";
  if (has("target") || has("contact") || has("capture")) return "shoot";
  if (has("table") || has("grid")) return "envelope_build";
  if (has("scenes") || has("camera") || has("detector")) return "vision";
  return "net";
}

py::dict Defaults(const std::string& schema) { return SchemaNamed(schema).defaults(); }
py::list Describe(const std::string& schema) { return SchemaNamed(schema).describe(); }

py::dict ResolveConfig(const py::object& config, const py::object& overrides, const py::object& schema,
                       const py::kwargs& kwargs) {
  const std::string first = schema.is_none() ? "net" : schema.cast<std::string>();
  const Schema* s = &SchemaNamed(first);
  YAML::Node root = netcatch::py_bindings::LoadConfigRoot(config, s->default_scenario);
  if (schema.is_none() && !config.is_none()) s = &SchemaNamed(GuessSchema(root));
  netcatch::py_bindings::ApplyPythonOverrides(root, overrides, kwargs);
  return s->resolve(root);
}

}  // namespace

// The extension is the private submodule netcatch._core of the package bindings/python/netcatch,
// which re-exports every name below (issue 12).
PYBIND11_MODULE(_core, m) {
  m.doc() =
      "netcatch: headless simulator of drone net capture (C++ core, pybind11 bindings).\n\n"
      "  net_shot(config=None, overrides=None, **kwargs) -> dict   one free-flight net shot\n"
      "  shoot(config=None, overrides=None, **kwargs) -> dict      one net shot at a target (contact, verdict)\n"
      "  defaults(schema='net') -> dict                             every config key with its default\n"
      "  describe(schema='net') -> list[(key, default, unit, doc)]  a command's config schema\n"
      "  resolve_config(config=None, overrides=None, schema=None)   the checked config, without running\n"
      "  run(scenario=None, overrides=None, seed=None) -> dict     one closed-loop pursuit trial\n"
      "  batch(scenario=None, overrides=None, trials=100, jobs=1, seed=None) -> dict   Monte Carlo\n"
      "  EnvelopeTable(path='envelope/default.json')                a flying-envelope lookup table\n"
      "  envelope_build(config=None, overrides=None, out=None)      build a table with the full net\n"
      "  envelope_validate(config=None, overrides=None) -> dict     envelope vs the full net + contact\n"
      "  ConfigError(ValueError)                                    bad configuration input";
  m.attr("__version__") = NETCATCH_VERSION;

  netcatch::py_bindings::RegisterConfigError(m);

  m.def("defaults", &Defaults, py::arg("schema") = "net",
        "Nested dict of every config key of a command's schema with its in-class default value (float,\n"
        "int, bool, str, [x, y, z] list, or \"auto\"). schema: net (default), shoot, envelope_build,\n"
        "envelope_validate, pursuit, vision (when render/ was built). The key names are those of the YAML\n"
        "scenarios. An unknown schema raises ConfigError naming `schema` and listing them.");
  m.def("describe", &Describe, py::arg("schema") = "net",
        "A command's config schema as (dotted key, default, unit, description) rows, in schema order;\n"
        "unit \"-\" means dimensionless. schema as for defaults().");
  m.def("resolve_config", &ResolveConfig, py::arg("config") = py::none(), py::arg("overrides") = py::none(),
        py::arg("schema") = py::none(),
        "The config a command would run with the same arguments, read and checked but not run, as a\n"
        "nested dict like defaults(). config: None (the schema's default scenario), a path, the name of a\n"
        "shipped scenario (\"paper_field\"; a name that is neither lists them) or a dict. schema: as for\n"
        "defaults(); None: net for config=None, else the command whose sections the scenario has\n"
        "(pursuers/estimation/fire: pursuit; validation: envelope_validate; target/contact/capture: shoot;\n"
        "scenes/camera: vision; else net). Raises ConfigError like the command would.");
  netcatch::py_bindings::BindNetShot(m);
  netcatch::py_bindings::BindPursuit(m);
  netcatch::py_bindings::BindEnvelope(m);
#ifdef NETCATCH_HAS_RENDER
  netcatch::py_bindings::BindVision(m);
  netcatch::vision_bridge::RegisterVisionSensor();  // run()/batch() with sensing.model: vision
#endif
  netcatch::py_bindings::BindShoot(m);
}
