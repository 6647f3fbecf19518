// Config schema machinery: parsing, checking and formatting of single fields, include files and
// `--set` overrides. See config.h for the story.
#include "netcatch/core/config.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace netcatch {
namespace fs = std::filesystem;

ConfigError::ConfigError(std::string key, std::string value, std::string expected)
    : std::runtime_error(key + ": " + value + " " + expected),
      key_(std::move(key)), value_(std::move(value)), expected_(std::move(expected)) {}

std::string JoinKey(const std::string& prefix, const std::string& key) {
  return prefix.empty() ? key : prefix + "." + key;
}

std::string FormatValue(double v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, r.ptr);
  // Keep a decimal point or exponent so the text reads back as a float.
  if (s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}
std::string FormatValue(int v) { return std::to_string(v); }
std::string FormatValue(bool v) { return v ? "true" : "false"; }
std::string FormatValue(std::uint64_t v) { return std::to_string(v); }
std::string FormatValue(const std::string& v) { return v; }
std::string FormatValue(const Vec3d& v) {
  std::string s = "[";
  for (int i = 0; i < 3; ++i) {
    if (i) s += ", ";
    s += FormatValue(v[i]);
  }
  s += "]";
  return s;
}
std::string FormatValue(const AutoDouble& v) { return v.is_auto ? "auto" : FormatValue(v.value); }
std::string FormatValue(const IntLists& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i) s += ", ";
    s += "[";
    for (std::size_t j = 0; j < v[i].size(); ++j) {
      if (j) s += ", ";
      s += std::to_string(v[i][j]);
    }
    s += "]";
  }
  s += "]";
  return s;
}

std::string FormatValue(const std::vector<double>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + FormatValue(v[i]);
  return s + "]";
}

YAML::Node ToNode(double v) { return YAML::Node(FormatValue(v)); }
YAML::Node ToNode(int v) { return YAML::Node(v); }
YAML::Node ToNode(bool v) { return YAML::Node(v); }
YAML::Node ToNode(std::uint64_t v) { return YAML::Node(v); }
YAML::Node ToNode(const std::string& v) { return YAML::Node(v); }
YAML::Node ToNode(const Vec3d& v) {
  YAML::Node n(YAML::NodeType::Sequence);
  for (double x : v) n.push_back(ToNode(x));
  n.SetStyle(YAML::EmitterStyle::Flow);
  return n;
}
YAML::Node ToNode(const AutoDouble& v) { return YAML::Node(FormatValue(v)); }
YAML::Node ToNode(const std::vector<double>& v) {
  YAML::Node n(YAML::NodeType::Sequence);
  for (double x : v) n.push_back(ToNode(x));
  n.SetStyle(YAML::EmitterStyle::Flow);
  return n;
}
YAML::Node ToNode(const IntLists& v) {
  YAML::Node n(YAML::NodeType::Sequence);
  for (const auto& row : v) {
    YAML::Node r(YAML::NodeType::Sequence);
    for (int x : row) r.push_back(x);
    r.SetStyle(YAML::EmitterStyle::Flow);
    n.push_back(r);
  }
  n.SetStyle(YAML::EmitterStyle::Flow);
  return n;
}

std::string FormatValue(const std::vector<std::string>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + v[i];
  return s + "]";
}
YAML::Node ToNode(const std::vector<std::string>& v) {
  YAML::Node n(YAML::NodeType::Sequence);
  for (const auto& x : v) n.push_back(ToNode(x));
  return n;
}

namespace {
std::string WithUnit(const std::string& what, const Field& f) {
  return f.unit.empty() || f.unit == "-" ? what : what + " (" + f.unit + ")";
}
}  // namespace

void CheckField(const std::string& key, double v, const Field& f) {
  const std::string text = FormatValue(v);
  if (!std::isfinite(v)) throw ConfigError(key, text, WithUnit("must be a finite number", f));
  switch (f.bound) {
    case Field::Bound::kPositive:
      if (!(v > 0)) throw ConfigError(key, text, WithUnit("must be > 0", f));
      break;
    case Field::Bound::kNonNegative:
      if (!(v >= 0)) throw ConfigError(key, text, WithUnit("must be >= 0", f));
      break;
    case Field::Bound::kRange:
    case Field::Bound::kMinInt:
      if (v < f.lo || v > f.hi)
        throw ConfigError(key, text,
                          WithUnit("must be in [" + FormatValue(f.lo) + ", " + FormatValue(f.hi) + "]", f));
      break;
    case Field::Bound::kNone:
      break;
  }
  if (f.bound != Field::Bound::kRange && v > f.hi)
    throw ConfigError(key, text, WithUnit("must be <= " + FormatValue(f.hi), f) + ": " + f.why_hi);
}

void CheckField(const std::string& key, int v, const Field& f) {
  if (f.bound == Field::Bound::kMinInt && v < f.lo)
    throw ConfigError(key, std::to_string(v),
                      WithUnit("must be an integer >= " + std::to_string(static_cast<long>(f.lo)), f));
  if (f.bound == Field::Bound::kPositive && v <= 0)
    throw ConfigError(key, std::to_string(v), WithUnit("must be an integer > 0", f));
  if (f.bound == Field::Bound::kNonNegative && v < 0)
    throw ConfigError(key, std::to_string(v), WithUnit("must be an integer >= 0", f));
  if (f.bound == Field::Bound::kRange && (v < f.lo || v > f.hi))
    throw ConfigError(key, std::to_string(v),
                      WithUnit("must be an integer in [" + FormatValue(f.lo) + ", " + FormatValue(f.hi) + "]", f));
  if (f.bound != Field::Bound::kRange && v > f.hi)
    throw ConfigError(key, std::to_string(v),
                      WithUnit("must be an integer <= " + FormatValue(f.hi), f) + ": " + f.why_hi);
}

void CheckField(const std::string& key, const std::string& v, const Field& f) {
  if (f.choices.empty()) return;
  for (const auto& c : f.choices)
    if (c == v) return;
  std::string list;
  for (const auto& c : f.choices) {
    if (!list.empty()) list += " | ";
    list += c;
  }
  throw ConfigError(key, "'" + v + "'", "is not one of: " + list);
}

void CheckField(const std::string& key, const Vec3d& v, const Field& f) {
  for (double x : v)
    if (!std::isfinite(x)) throw ConfigError(key, FormatValue(v), WithUnit("must be 3 finite numbers", f));
  if (f.nonzero_vector && v[0] == 0 && v[1] == 0 && v[2] == 0)
    throw ConfigError(key, FormatValue(v), "must not be the zero vector");
}

void CheckField(const std::string& key, const AutoDouble& v, const Field& f) {
  if (!v.is_auto) CheckField(key, v.value, f);
}

void CheckField(const std::string& key, const std::vector<std::string>& v, const Field& f) {
  for (std::size_t i = 0; i < v.size(); ++i) CheckField(key + "[" + std::to_string(i) + "]", v[i], f);
}

void CheckField(const std::string& key, const std::vector<double>& v, const Field& f) {
  for (std::size_t i = 0; i < v.size(); ++i) CheckField(key + "[" + std::to_string(i) + "]", v[i], f);
}

void CheckField(const std::string& key, const IntLists& v, const Field& f) {
  for (std::size_t i = 0; i < v.size(); ++i)
    for (int x : v[i]) {
      try {
        CheckField(key, x, f);
      } catch (const ConfigError& e) {
        throw ConfigError(key, FormatValue(v), "entry " + std::to_string(x) + " of list " + std::to_string(i) + ": " +
                                                   e.expected());
      }
    }
}

void CommentedYamlWriter::Line(const char* key, const YAML::Node& value, const Field& f) {
  YAML::Emitter e;
  e.SetSeqFormat(YAML::Flow);
  e.SetMapFormat(YAML::Flow);
  e << value;
  std::string line = std::string(indent_, ' ') + key + ": " + e.c_str();
  std::string comment = f.unit.empty() || f.unit == "-" ? "" : f.unit + "  ";
  comment += f.doc;
  if (note_) {
    const std::string extra = note_(JoinKey(prefix_, key));
    if (!extra.empty()) comment += "  [" + extra + "]";
  }
  if (!comment.empty()) {
    const std::size_t col = std::max<std::size_t>(line.size() + 1, 36);
    line.resize(col, ' ');
    line += "# " + comment;
  }
  out_ += line + "\n";
}

std::string YamlReader::Dump(const YAML::Node& n) {
  YAML::Emitter e;
  e << YAML::Flow << n;
  return e.c_str();
}

namespace {
// A scalar the user wrote in quotes ('1e3', "20") or tagged !!str is text, never a number: YAML
// says so, and a number that silently came from a string hides a typo. yaml-cpp tags a quoted
// scalar "!" and a plain one "?"; nodes built in code (resolved configs, Python values) have no tag.
bool IsText(const YAML::Node& n) {
  const std::string& tag = n.Tag();
  return tag == "!" || tag == "tag:yaml.org,2002:str";
}

// The error for a number field given a quoted string: names the quotes, so the fix is obvious.
[[noreturn]] void ThrowQuoted(const std::string& key, const YAML::Node& n, const std::string& what, const Field& f);

bool ScalarToDouble(const YAML::Node& n, double& out) {
  if (!n.IsScalar() || IsText(n)) return false;
  const std::string s = n.Scalar();
  if (s == ".nan" || s == ".NaN") { out = std::nan(""); return true; }
  if (s == ".inf" || s == "+.inf") { out = INFINITY; return true; }
  if (s == "-.inf") { out = -INFINITY; return true; }
  const char* b = s.data();
  const char* e = b + s.size();
  if (b != e && *b == '+') ++b;
  auto r = std::from_chars(b, e, out);
  return r.ec == std::errc() && r.ptr == e && b != e;
}

void ThrowQuoted(const std::string& key, const YAML::Node& n, const std::string& what, const Field& f) {
  throw ConfigError(key, "'" + n.Scalar() + "' (a quoted string)", WithUnit(what + ", written without quotes", f));
}

// Numbers and booleans: a quoted scalar is rejected with the message above.
void RejectText(const std::string& key, const YAML::Node& n, const std::string& what, const Field& f) {
  if (n.IsScalar() && IsText(n)) ThrowQuoted(key, n, what, f);
}
}  // namespace

void Parse(const std::string& key, const YAML::Node& n, double& out, const Field& f) {
  RejectText(key, n, "must be a number", f);
  if (!ScalarToDouble(n, out)) throw ConfigError(key, YamlReader::Dump(n), WithUnit("must be a number", f));
}

void Parse(const std::string& key, const YAML::Node& n, int& out, const Field& f) {
  RejectText(key, n, "must be an integer", f);
  double d = 0;
  if (!ScalarToDouble(n, d) || d != std::floor(d) || std::fabs(d) > 2e9)
    throw ConfigError(key, YamlReader::Dump(n), WithUnit("must be an integer", f));
  out = static_cast<int>(d);
}

void Parse(const std::string& key, const YAML::Node& n, std::uint64_t& out, const Field& f) {
  RejectText(key, n, "must be a non-negative integer", f);
  const std::string s = n.IsScalar() ? n.Scalar() : std::string();
  auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size())
    throw ConfigError(key, YamlReader::Dump(n), WithUnit("must be a non-negative integer", f));
}

void Parse(const std::string& key, const YAML::Node& n, bool& out, const Field& f) {
  RejectText(key, n, "must be true or false", f);
  const std::string s = n.IsScalar() ? n.Scalar() : std::string();
  if (s == "true" || s == "True" || s == "yes") out = true;
  else if (s == "false" || s == "False" || s == "no") out = false;
  else throw ConfigError(key, YamlReader::Dump(n), "must be true or false");
}

void Parse(const std::string& key, const YAML::Node& n, std::string& out, const Field&) {
  if (!n.IsScalar()) throw ConfigError(key, YamlReader::Dump(n), "must be a single word or string");
  out = n.Scalar();
}

void Parse(const std::string& key, const YAML::Node& n, Vec3d& out, const Field& f) {
  if (!n.IsSequence() || n.size() != 3)
    throw ConfigError(key, YamlReader::Dump(n), WithUnit("must be a list of 3 numbers [x, y, z]", f));
  for (std::size_t i = 0; i < 3; ++i) {
    RejectText(key + "[" + std::to_string(i) + "]", n[i], "must be a number", f);
    if (!ScalarToDouble(n[i], out[i]))
      throw ConfigError(key, YamlReader::Dump(n), WithUnit("must be a list of 3 numbers [x, y, z]", f));
  }
}

void Parse(const std::string& key, const YAML::Node& n, AutoDouble& out, const Field& f) {
  if (n.IsScalar() && n.Scalar() == "auto") { out = AutoDouble::Auto(); return; }
  RejectText(key, n, "must be a number or 'auto'", f);
  double d = 0;
  if (!ScalarToDouble(n, d)) throw ConfigError(key, YamlReader::Dump(n), WithUnit("must be a number or 'auto'", f));
  out = AutoDouble::Of(d);
}

void Parse(const std::string& key, const YAML::Node& n, std::vector<std::string>& out, const Field&) {
  if (n.IsNull()) { out.clear(); return; }
  if (!n.IsSequence()) throw ConfigError(key, YamlReader::Dump(n), "must be a list of strings");
  out.clear();
  for (std::size_t i = 0; i < n.size(); ++i) {
    if (!n[i].IsScalar())
      throw ConfigError(key + "[" + std::to_string(i) + "]", YamlReader::Dump(n[i]), "must be a single word or string");
    out.push_back(n[i].Scalar());
  }
}

void Parse(const std::string& key, const YAML::Node& n, std::vector<double>& out, const Field& f) {
  if (!n.IsSequence()) throw ConfigError(key, YamlReader::Dump(n), "must be a list of numbers, e.g. [-2, 0, 2]");
  std::vector<double> v(n.size());
  for (std::size_t i = 0; i < n.size(); ++i) Parse(key + "[" + std::to_string(i) + "]", n[i], v[i], f);
  out = std::move(v);
}

void Parse(const std::string& key, const YAML::Node& n, IntLists& out, const Field& f) {
  const std::string expected = "must be a list of integer lists, e.g. [[1, 3], [0, 2]]";
  if (n.IsNull()) { out.clear(); return; }
  if (!n.IsSequence()) throw ConfigError(key, YamlReader::Dump(n), expected);
  IntLists v;
  for (const auto& row : n) {
    if (!row.IsSequence()) throw ConfigError(key, YamlReader::Dump(n), expected);
    std::vector<int> r;
    for (const auto& x : row) {
      int i = 0;
      try {
        Parse(key, x, i, f);
      } catch (const ConfigError&) {
        throw ConfigError(key, YamlReader::Dump(n), expected);
      }
      r.push_back(i);
    }
    v.push_back(std::move(r));
  }
  out = std::move(v);
}

void YamlReader::RejectUnknown() const {
  if (!node_ || !node_.IsMap()) return;
  for (const auto& kv : node_) {
    const std::string k = kv.first.Scalar();
    bool known = false;
    for (const auto& s : seen_) known = known || (s == k);
    if (!known) {
      std::string list;
      for (const auto& s : seen_) {
        if (!list.empty()) list += ", ";
        list += s;
      }
      throw ConfigError(JoinKey(prefix_, k), Dump(kv.second), "is not a known key; expected one of: " + list);
    }
  }
}

std::string DataDir() {
  if (const char* env = std::getenv("NETCATCH_DATA_DIR"); env && *env) return env;
#ifdef NETCATCH_SOURCE_DATA_DIR
  if (fs::exists(NETCATCH_SOURCE_DATA_DIR)) return NETCATCH_SOURCE_DATA_DIR;
#endif
#ifdef NETCATCH_INSTALL_DATA_DIR
  return NETCATCH_INSTALL_DATA_DIR;
#else
  return "data";
#endif
}

namespace {
// Recursive merge: keys of `over` win; maps merge key by key.
YAML::Node Merge(const YAML::Node& base, const YAML::Node& over) {
  if (!base || !base.IsMap() || !over.IsMap()) return YAML::Clone(over);
  YAML::Node out = YAML::Clone(base);
  for (const auto& kv : over) {
    const std::string k = kv.first.Scalar();
    out[k] = out[k] ? Merge(out[k], kv.second) : YAML::Clone(kv.second);
  }
  return out;
}

// Whether `p` names something, without throwing: a path the OS refuses (a name too long, a component
// that is a file, no permission to search) is a ConfigError naming `key`, not a filesystem_error.
bool PathExists(const fs::path& p, const std::string& key, const std::string& shown) {
  std::error_code ec;
  const fs::file_status st = fs::status(p, ec);
  if (ec && ec != std::errc::no_such_file_or_directory && ec != std::errc::not_a_directory)
    throw ConfigError(key, "'" + shown + "'", "must be a readable file path (" + ec.message() + ")");
  return fs::exists(st);
}

YAML::Node LoadFile(const std::string& path, const std::string& key, int depth) {
  if (depth > 8) throw ConfigError(key, "'" + path + "'", "includes nest too deeply (a cycle?)");
  if (!PathExists(path, key, path)) throw ConfigError(key, "'" + path + "'", "must be an existing YAML file (not found)");
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw ConfigError(key, "'" + path + "'", "must be a YAML file, not a folder");
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw ConfigError(key, "'" + path + "'", std::string("must be valid YAML: ") + e.what());
  }
  if (!root || root.IsNull()) return YAML::Node(YAML::NodeType::Map);
  if (!root.IsMap()) throw ConfigError(key, "'" + path + "'", "must hold a YAML map of keys at top level");
  YAML::Node inc = root["includes"];
  if (!inc) return root;
  if (!inc.IsSequence()) throw ConfigError("includes", YamlReader::Dump(inc), "must be a list of YAML file paths");
  YAML::Node merged(YAML::NodeType::Map);
  for (const auto& item : inc) {
    if (!item.IsScalar()) throw ConfigError("includes", YamlReader::Dump(item), "must be a file path");
    fs::path p = item.Scalar();
    if (p.is_relative()) {
      const fs::path local = fs::path(path).parent_path() / p;
      const fs::path data = fs::path(DataDir()) / p;
      const bool in_local = PathExists(local, "includes", item.Scalar());
      if (!in_local && !PathExists(data, "includes", item.Scalar()))
        throw ConfigError("includes", "'" + item.Scalar() + "'",
                          "must be an existing YAML file (looked in " + local.parent_path().string() + " and " +
                              data.parent_path().string() + ")");
      p = in_local ? local : data;
    }
    merged = Merge(merged, LoadFile(p.string(), "includes", depth + 1));
  }
  root.remove("includes");
  return Merge(merged, root);
}
}  // namespace

YAML::Node LoadYamlWithIncludes(const std::string& path) { return LoadFile(path, "config file", 0); }

void ApplyOverrides(YAML::Node& root, const std::vector<std::string>& overrides) {
  for (const auto& o : overrides) {
    const auto eq = o.find('=');
    if (eq == std::string::npos || eq == 0)
      throw ConfigError("--set", "'" + o + "'", "must have the form key.path=value");
    const std::string key = o.substr(0, eq);
    YAML::Node value;
    try {
      value = YAML::Load(o.substr(eq + 1));
    } catch (const YAML::Exception&) {
      throw ConfigError(key, "'" + o.substr(eq + 1) + "'", "is not a valid YAML value");
    }
    // Walk the dotted path, creating maps as needed. yaml-cpp nodes are handles: we rebuild
    // the chain from the leaf up so the assignment lands in `root`.
    std::vector<std::string> parts;
    std::stringstream ss(key);
    for (std::string p; std::getline(ss, p, '.');) {
      if (p.empty()) throw ConfigError("--set", "'" + o + "'", "has an empty component in its key path");
      parts.push_back(p);
    }
    std::vector<YAML::Node> chain{root};
    for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
      YAML::Node next = chain.back()[parts[i]];
      if (next && !next.IsMap()) {
        std::string sub;
        for (std::size_t j = 0; j <= i; ++j) {
          if (j) sub += ".";
          sub += parts[j];
        }
        throw ConfigError(sub, YamlReader::Dump(next), "is a value, not a section, so '" + key + "' cannot be set");
      }
      if (!next) next = YAML::Node(YAML::NodeType::Map);
      chain.push_back(next);
    }
    chain.back()[parts.back()] = value;
    for (std::size_t i = chain.size() - 1; i > 0; --i) chain[i - 1][parts[i - 1]] = chain[i];
  }
}

}  // namespace netcatch
