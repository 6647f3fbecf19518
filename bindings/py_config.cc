// Python values <-> config schema. See py_config.h.
#include "py_config.h"

#include "netcatch/core/scenarios.h"

#include <filesystem>

namespace netcatch::py_bindings {
namespace {

std::string Repr(const py::handle& obj) { return py::repr(obj).cast<std::string>(); }

// Flow-style YAML text of a node: the value part of a `key=value` override. Strings are quoted by
// the emitter where YAML would otherwise read them as something else, so they round-trip.
std::string EmitFlow(const YAML::Node& n) {
  YAML::Emitter e;
  e << YAML::Flow << n;
  return e.c_str();
}

// One dotted key -> Python value override; nested dicts become dotted sub-keys (so
// {"net": {"nodes_per_side": 7}} sets that one key and keeps the rest of the section).
void CollectOverride(const std::string& key, const py::handle& value, std::vector<std::string>& out) {
  if (py::isinstance<py::dict>(value)) {
    for (auto kv : py::reinterpret_borrow<py::dict>(value)) {
      if (!py::isinstance<py::str>(kv.first))
        throw ConfigError(key.empty() ? "overrides" : key, Repr(kv.first), "is not a string key");
      CollectOverride(JoinKey(key, kv.first.cast<std::string>()), kv.second, out);
    }
    return;
  }
  out.push_back(key + "=" + EmitFlow(ToYamlNode(value, key)));
}

}  // namespace

void RegisterConfigError(py::module_& m) {
  // The exception type lives as long as the module; gil_safe_call_once_and_store keeps it for the
  // translator without a static py::object destroyed after the interpreter.
  PYBIND11_CONSTINIT static py::gil_safe_call_once_and_store<py::object> storage;
  storage.call_once_and_store_result([&]() -> py::object {
    py::object type = py::exception<ConfigError>(m, "ConfigError", PyExc_ValueError);
    type.attr("__doc__") =
        "Bad configuration input: a key the schema does not know, a value of the wrong type or out of\n"
        "range, a malformed override or an unreadable scenario file. Attributes: key (dotted key path),\n"
        "value (the offending value as text), expected (what was expected). A subclass of ValueError.";
    return type;
  });
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ConfigError& e) {
      py::object type = storage.get_stored();
      py::object exc = type(py::str(e.what()));
      exc.attr("key") = py::str(e.key());
      exc.attr("value") = py::str(e.value());
      exc.attr("expected") = py::str(e.expected());
      PyErr_SetObject(type.ptr(), exc.ptr());
    }
  });
}

YAML::Node ToYamlNode(const py::handle& obj, const std::string& key) {
  if (obj.is_none()) return YAML::Node(YAML::NodeType::Null);
  if (py::isinstance<py::bool_>(obj)) return YAML::Node(obj.cast<bool>() ? "true" : "false");
  if (py::isinstance<py::int_>(obj)) return YAML::Node(py::str(obj).cast<std::string>());  // any size
  if (py::isinstance<py::float_>(obj)) return ToNode(obj.cast<double>());
  if (py::isinstance<py::str>(obj)) {
    // A Python str is text, as a quoted YAML scalar is: "1e3" for a number key is an error, not 1000.
    YAML::Node n(obj.cast<std::string>());
    n.SetTag("tag:yaml.org,2002:str");
    return n;
  }
  if (py::isinstance<py::dict>(obj)) {
    YAML::Node map(YAML::NodeType::Map);
    for (auto kv : py::reinterpret_borrow<py::dict>(obj)) {
      if (!py::isinstance<py::str>(kv.first))
        throw ConfigError(key.empty() ? "(top level)" : key, Repr(kv.first), "is not a string key");
      const std::string k = kv.first.cast<std::string>();
      map[k] = ToYamlNode(kv.second, JoinKey(key, k));
    }
    return map;
  }
  if (py::isinstance<py::list>(obj) || py::isinstance<py::tuple>(obj)) {
    YAML::Node seq(YAML::NodeType::Sequence);
    for (auto item : obj) seq.push_back(ToYamlNode(item, key));
    seq.SetStyle(YAML::EmitterStyle::Flow);
    return seq;
  }
  // numpy arrays and scalars (np.int64, np.bool_, ...): their Python equivalents.
  if (py::hasattr(obj, "tolist")) return ToYamlNode(obj.attr("tolist")(), key);
  throw ConfigError(key.empty() ? "(top level)" : key, Repr(obj),
                    "must be a number, string, bool, None, list or dict");
}

YAML::Node LoadConfigRoot(const py::handle& config, const std::string& default_scenario) {
  if (config.is_none())
    return LoadYamlWithIncludes((std::filesystem::path(DataDir()) / default_scenario).string());
  if (py::isinstance<py::dict>(config)) {
    YAML::Node root = ToYamlNode(config, "");
    return root;
  }
  if (py::isinstance<py::str>(config) || py::hasattr(config, "__fspath__")) {
    const std::string path = py::module_::import("os").attr("fspath")(config).cast<std::string>();
    return LoadYamlWithIncludes(ResolveScenario(path, "config"));  // a path or a shipped scenario's name
  }
  throw ConfigError("config", Repr(config), "must be None, a path to a YAML scenario or a dict of keys");
}

void ApplyPythonOverrides(YAML::Node& root, const py::handle& overrides, const py::dict& kwargs) {
  std::vector<std::string> texts;
  if (overrides.is_none()) {
  } else if (py::isinstance<py::str>(overrides)) {
    texts.push_back(overrides.cast<std::string>());
  } else if (py::isinstance<py::dict>(overrides)) {
    CollectOverride("", overrides, texts);
  } else if (py::isinstance<py::iterable>(overrides)) {
    for (auto item : overrides) {
      if (!py::isinstance<py::str>(item))
        throw ConfigError("overrides", Repr(item), "must be a \"key.path=value\" string");
      texts.push_back(item.cast<std::string>());
    }
  } else {
    throw ConfigError("overrides", Repr(overrides),
                      "must be None, a dict of dotted keys -> values or a list of \"key=value\" strings");
  }
  for (auto kv : kwargs) {
    std::string key = kv.first.cast<std::string>();
    for (std::size_t p = key.find("__"); p != std::string::npos; p = key.find("__", p + 1)) key.replace(p, 2, ".");
    CollectOverride(key, kv.second, texts);
  }
  ApplyOverrides(root, texts);
}

py::object PyDictWriter::ToPython(const Vec3d& v) {
  py::list l;
  for (double x : v) l.append(py::float_(x));
  return l;
}

py::object PyDictWriter::ToPython(const AutoDouble& v) {
  if (v.is_auto) return py::str("auto");
  return py::float_(v.value);
}

py::object PyDictWriter::ToPython(const std::vector<double>& v) {
  py::list l;
  for (double x : v) l.append(py::float_(x));
  return l;
}

py::object PyDictWriter::ToPython(const IntLists& v) {
  py::list l;
  for (const auto& row : v) {
    py::list r;
    for (int x : row) r.append(py::int_(x));
    l.append(r);
  }
  return l;
}

py::object JsonToPython(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null:
      return py::none();
    case nlohmann::json::value_t::boolean:
      return py::bool_(j.get<bool>());
    case nlohmann::json::value_t::number_integer:
      return py::int_(j.get<std::int64_t>());
    case nlohmann::json::value_t::number_unsigned:
      return py::int_(j.get<std::uint64_t>());
    case nlohmann::json::value_t::number_float:
      return py::float_(j.get<double>());
    case nlohmann::json::value_t::string:
      return py::str(j.get<std::string>());
    case nlohmann::json::value_t::array: {
      py::list l;
      for (const auto& x : j) l.append(JsonToPython(x));
      return l;
    }
    case nlohmann::json::value_t::object: {
      py::dict d;
      for (const auto& [k, x] : j.items()) d[py::str(k)] = JsonToPython(x);
      return d;
    }
    default:
      return py::none();  // binary / discarded: never produced by our writers
  }
}

void WarnAll(const std::vector<std::string>& warnings) {
  for (const std::string& w : warnings)
    if (PyErr_WarnEx(PyExc_UserWarning, w.c_str(), 1) != 0) throw py::error_already_set();
}

}  // namespace netcatch::py_bindings
