// bindings/py_config.h — the bridge between Python values and the config schema.
//
// Python input is never parsed by hand: dicts and values become YAML nodes, `key=value` overrides go
// through ApplyOverrides, and the struct is read with ReadConfig<C>, exactly as the CLI does, so a bad
// key or value raises the same ConfigError text (surfaced in Python as netcatch.ConfigError, a
// ValueError). Output goes the other way: a schema visitor writes typed Python values.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <pybind11/pybind11.h>
#include <yaml-cpp/yaml.h>

#include "netcatch/core/config.h"

namespace netcatch::py_bindings {

namespace py = pybind11;

/// Raises each of `warnings` (net/warnings.h) as a Python UserWarning (shown once per call site by
/// Python's default filter); throws error_already_set if a filter turned warnings into errors.
void WarnAll(const std::vector<std::string>& warnings);

/// Registers netcatch.ConfigError(ValueError) with attributes key, value and expected, and the
/// translator from the C++ ConfigError.
void RegisterConfigError(py::module_& m);

/// A Python value as a YAML node: None, bool, int, float (shortest round-trip text), str (a plain
/// scalar, not parsed as YAML), list/tuple, dict with str keys, or anything with tolist() (numpy
/// arrays and scalars). Throws ConfigError naming `key` for anything else.
YAML::Node ToYamlNode(const py::handle& obj, const std::string& key);

/// The node tree a scenario starts from: `config` is None (the data folder's default scenario for
/// `default_scenario`, a path relative to DataDir()), a path (str or os.PathLike; includes
/// resolved) or the name of a shipped scenario ("paper_field": data/scenarios/paper_field.yaml; a
/// name that is neither raises ConfigError("config") listing the shipped ones), or a nested dict
/// of keys (absent keys keep their in-class defaults).
YAML::Node LoadConfigRoot(const py::handle& config, const std::string& default_scenario);

/// Applies `overrides` (None; a dict of dotted key -> Python value, nested dicts flattened into
/// dotted keys; an iterable of "key=value" strings whose value is YAML text as for `--set`; or one
/// such string), then `kwargs` (top-level keys, "__" standing for "."; dict values flattened).
/// Every override goes through ApplyOverrides.
void ApplyPythonOverrides(YAML::Node& root, const py::handle& overrides, const py::dict& kwargs);

/// Nested dict of every key of a schema struct with its typed value (float, int, bool, str,
/// [x, y, z] list, "auto" or float for AutoDouble).
class PyDictWriter {
 public:
  explicit PyDictWriter(py::dict& out) : out_(out) {}
  template <class T>
  void operator()(const char* key, T& value, const Field&) {
    out_[key] = ToPython(value);
  }
  template <class S>
  void Section(const char* key, S& section) {
    py::dict child;
    PyDictWriter sub(child);
    section.Visit(sub);
    out_[key] = child;
  }

  static py::object ToPython(double v) { return py::float_(v); }
  static py::object ToPython(int v) { return py::int_(v); }
  static py::object ToPython(bool v) { return py::bool_(v); }
  static py::object ToPython(std::uint64_t v) { return py::int_(v); }
  static py::object ToPython(const std::string& v) { return py::str(v); }
  static py::object ToPython(const Vec3d& v);
  static py::object ToPython(const AutoDouble& v);
  static py::object ToPython(const std::vector<std::string>& v) {
    py::list l;
    for (const auto& x : v) l.append(py::str(x));
    return l;
  }
  static py::object ToPython(const IntLists& v);
  static py::object ToPython(const std::vector<double>& v);

 private:
  py::dict& out_;
};

/// Rows (dotted key, typed default, unit, doc) in schema order; the same walk as Flattener.
class PyRowWriter {
 public:
  explicit PyRowWriter(py::list& out, std::string prefix = {}) : out_(out), prefix_(std::move(prefix)) {}
  template <class T>
  void operator()(const char* key, T& value, const Field& f) {
    out_.append(py::make_tuple(JoinKey(prefix_, key), PyDictWriter::ToPython(value), f.unit, f.doc));
  }
  template <class S>
  void Section(const char* key, S& section) {
    PyRowWriter sub(out_, JoinKey(prefix_, key));
    section.Visit(sub);
  }

 private:
  py::list& out_;
  std::string prefix_;
};

/// A JSON value as Python objects (dict, list, str, int, float, bool, None).
py::object JsonToPython(const nlohmann::json& j);

}  // namespace netcatch::py_bindings
