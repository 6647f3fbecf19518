// netcatch/core/config.h — one schema per parameter struct drives YAML loading, `--set key=value`
// overrides, YAML output of the resolved config and "what differs from the defaults".
//
// A parameter struct holds plain members with in-class defaults and units, and a member template
//
//     template <class V> void Visit(V& v) {
//       v("thread_radius", thread_radius, Field{"m", "thread radius"}.Positive());
//       v.Section("launch", launch);
//     }
//
// Every visitor (reader, writer, flattener) walks the same list, so the key names, units and
// constraints cannot drift between loading, printing and the Python bindings.
//
// Errors in user input are reported as ConfigError naming the key path, the offending value and
// what was expected: "net.thread_radius: -0.001 must be > 0 (m)". The CLI turns them into exit code 2.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>

namespace netcatch {

using Vec3d = std::array<double, 3>;
/// A list of integer lists, e.g. a graph's adjacency list: [[1, 3], [0, 2], []].
using IntLists = std::vector<std::vector<int>>;

/// Bad user input: names the key path (dotted), the value given and what was expected.
class ConfigError : public std::runtime_error {
 public:
  ConfigError(std::string key, std::string value, std::string expected);
  const std::string& key() const { return key_; }
  const std::string& value() const { return value_; }
  const std::string& expected() const { return expected_; }

 private:
  std::string key_, value_, expected_;
};

/// A double that may be given as the word `auto` (then derived from other parameters).
struct AutoDouble {
  bool is_auto = true;
  double value = 0.0;
  static AutoDouble Auto() { return {}; }
  static AutoDouble Of(double v) { return {false, v}; }
  bool operator==(const AutoDouble&) const = default;
};

/// Unit, one-line description and constraint of one config field.
struct Field {
  enum class Bound { kNone, kPositive, kNonNegative, kRange, kMinInt };
  std::string unit;
  std::string doc;
  Bound bound = Bound::kNone;
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  std::vector<std::string> choices;  // for strings: allowed words
  bool nonzero_vector = false;       // for Vec3: must not be the zero vector
  std::string why_hi;                // AtMost: why values above hi are refused (in the message)

  Field(std::string unit_, std::string doc_) : unit(std::move(unit_)), doc(std::move(doc_)) {}
  Field& Positive() { bound = Bound::kPositive; return *this; }
  Field& NonNegative() { bound = Bound::kNonNegative; return *this; }
  Field& Range(double l, double h) { bound = Bound::kRange; lo = l; hi = h; return *this; }
  Field& AtLeast(double l) { bound = Bound::kMinInt; lo = l; return *this; }
  /// An upper bound on top of Positive / NonNegative / AtLeast (issue 13: a value the schema accepts
  /// must not make the work unbounded); `why` says what is beyond it, e.g. "far above critical".
  Field& AtMost(double h, std::string why) { hi = h; why_hi = std::move(why); return *this; }
  Field& OneOf(std::vector<std::string> c) { choices = std::move(c); return *this; }
  Field& NonZero() { nonzero_vector = true; return *this; }
};

/// Joins a dotted key path.
std::string JoinKey(const std::string& prefix, const std::string& key);

/// Textual form of a value as it appears in YAML and in error messages.
std::string FormatValue(double v);
std::string FormatValue(int v);
std::string FormatValue(bool v);
std::string FormatValue(std::uint64_t v);
std::string FormatValue(const std::string& v);
std::string FormatValue(const Vec3d& v);
std::string FormatValue(const AutoDouble& v);
std::string FormatValue(const std::vector<std::string>& v);
std::string FormatValue(const IntLists& v);
std::string FormatValue(const std::vector<double>& v);

/// A value as a YAML node (numbers in shortest round-trip form).
YAML::Node ToNode(double v);
YAML::Node ToNode(int v);
YAML::Node ToNode(bool v);
YAML::Node ToNode(std::uint64_t v);
YAML::Node ToNode(const std::string& v);
YAML::Node ToNode(const Vec3d& v);
YAML::Node ToNode(const AutoDouble& v);
YAML::Node ToNode(const std::vector<std::string>& v);
YAML::Node ToNode(const IntLists& v);
YAML::Node ToNode(const std::vector<double>& v);

/// Checks the field's constraint; throws ConfigError on violation.
void CheckField(const std::string& key, double v, const Field& f);
void CheckField(const std::string& key, int v, const Field& f);
void CheckField(const std::string& key, const std::string& v, const Field& f);
void CheckField(const std::string& key, const Vec3d& v, const Field& f);
void CheckField(const std::string& key, const AutoDouble& v, const Field& f);
/// IntLists: NonNegative() / AtLeast(n) / Range(lo, hi) apply to every element.
void CheckField(const std::string& key, const IntLists& v, const Field& f);
/// A list of numbers: the bound applies to every element (key[i] named).
void CheckField(const std::string& key, const std::vector<double>& v, const Field& f);
inline void CheckField(const std::string&, bool, const Field&) {}
inline void CheckField(const std::string&, std::uint64_t, const Field&) {}
/// Lists of words: every element checked against the field's choices.
void CheckField(const std::string& key, const std::vector<std::string>& v, const Field& f);

/// Parses one YAML scalar/sequence into a value; throws ConfigError naming the key on a wrong type.
void Parse(const std::string& key, const YAML::Node& n, double& out, const Field& f);
void Parse(const std::string& key, const YAML::Node& n, int& out, const Field& f);
void Parse(const std::string& key, const YAML::Node& n, bool& out, const Field& f);
void Parse(const std::string& key, const YAML::Node& n, std::uint64_t& out, const Field& f);
void Parse(const std::string& key, const YAML::Node& n, std::string& out, const Field& f);
void Parse(const std::string& key, const YAML::Node& n, Vec3d& out, const Field& f);
void Parse(const std::string& key, const YAML::Node& n, AutoDouble& out, const Field& f);
/// A YAML list of strings (an empty list is allowed).
void Parse(const std::string& key, const YAML::Node& n, std::vector<std::string>& out, const Field& f);
void Parse(const std::string& key, const YAML::Node& n, IntLists& out, const Field& f);
void Parse(const std::string& key, const YAML::Node& n, std::vector<double>& out, const Field& f);

/// Reads a YAML map into a schema struct. Keys absent from the map keep their defaults; keys the
/// schema does not know are rejected.
class YamlReader {
 public:
  YamlReader(const YAML::Node& node, std::string prefix) : node_(node), prefix_(std::move(prefix)) {}

  template <class T>
  void operator()(const char* key, T& value, const Field& f) {
    seen_.emplace_back(key);
    const std::string path = JoinKey(prefix_, key);
    if (!node_ || !node_.IsMap()) return;
    YAML::Node child = node_[key];
    if (!child) return;
    Parse(path, child, value, f);
    CheckField(path, value, f);
  }

  template <class S>
  void Section(const char* key, S& section) {
    seen_.emplace_back(key);
    const std::string path = JoinKey(prefix_, key);
    YAML::Node child = (node_ && node_.IsMap()) ? node_[key] : YAML::Node();
    if (child && !child.IsMap() && !child.IsNull())
      throw ConfigError(path, Dump(child), "must be a map of keys");
    YamlReader sub(child, path);
    section.Visit(sub);
    sub.RejectUnknown();
  }

  /// Throws for the first key in the map that the schema did not visit.
  void RejectUnknown() const;

  static std::string Dump(const YAML::Node& n);

 private:
  YAML::Node node_;
  std::string prefix_;
  std::vector<std::string> seen_;
};

/// Writes a schema struct as a YAML node tree (the resolved config).
class YamlWriter {
 public:
  explicit YamlWriter(YAML::Node& out) : out_(out) {}
  template <class T>
  void operator()(const char* key, T& value, const Field&) {
    out_[key] = ToNode(value);
  }
  template <class S>
  void Section(const char* key, S& section) {
    YAML::Node child(YAML::NodeType::Map);
    YamlWriter sub(child);
    section.Visit(sub);
    out_[key] = child;
  }

 private:
  YAML::Node& out_;
};

/// Writes a schema struct as YAML text with every key on its own line and a comment after it
/// ("# unit  description"), sections indented by two spaces: a full config a person can read and
/// `LoadConfig` reads back to the same values. `note(dotted key)` may return more comment text for
/// a key (e.g. a fitted value's uncertainty, `netcatch net calibrate`); empty = none.
class CommentedYamlWriter {
 public:
  using Note = std::function<std::string(const std::string& key)>;
  explicit CommentedYamlWriter(std::string& out, Note note = {}, std::string prefix = {}, int indent = 0)
      : out_(out), note_(std::move(note)), prefix_(std::move(prefix)), indent_(indent) {}
  template <class T>
  void operator()(const char* key, T& value, const Field& f) {
    Line(key, ToNode(value), f);
  }
  template <class S>
  void Section(const char* key, S& section) {
    out_ += std::string(indent_, ' ') + key + ":\n";
    CommentedYamlWriter sub(out_, note_, JoinKey(prefix_, key), indent_ + 2);
    section.Visit(sub);
  }

 private:
  void Line(const char* key, const YAML::Node& value, const Field& f);
  std::string& out_;
  Note note_;
  std::string prefix_;
  int indent_;
};

/// The config as commented YAML text (CommentedYamlWriter).
template <class C>
std::string ToCommentedYaml(const C& c, const CommentedYamlWriter::Note& note = {}) {
  std::string out;
  CommentedYamlWriter w(out, note);
  const_cast<C&>(c).Visit(w);
  return out;
}

/// One flattened field: dotted key, value text, unit and description.
struct FlatField {
  std::string key, value, unit, doc;
};

/// Flattens a schema struct to (key, value, unit, doc) rows.
class Flattener {
 public:
  explicit Flattener(std::vector<FlatField>& out, std::string prefix = {})
      : out_(out), prefix_(std::move(prefix)) {}
  template <class T>
  void operator()(const char* key, T& value, const Field& f) {
    out_.push_back({JoinKey(prefix_, key), FormatValue(value), f.unit, f.doc});
  }
  template <class S>
  void Section(const char* key, S& section) {
    Flattener sub(out_, JoinKey(prefix_, key));
    section.Visit(sub);
  }

 private:
  std::vector<FlatField>& out_;
  std::string prefix_;
};

/// Loads a YAML file, resolving its top-level `includes:` list (paths relative to the including
/// file, then to the data folder) underneath it: the including file's keys win.
/// Throws ConfigError for a missing or unparsable file.
YAML::Node LoadYamlWithIncludes(const std::string& path);

/// Applies `key.path=value` overrides (value parsed as YAML) onto a node tree.
/// Throws ConfigError for a malformed override.
void ApplyOverrides(YAML::Node& root, const std::vector<std::string>& overrides);

/// The data folder: $NETCATCH_DATA_DIR, else the source tree's data/ recorded at build time,
/// else the installed share/netcatch.
std::string DataDir();

/// Reads a whole config of type C from a node tree (top-level unknown keys rejected).
template <class C>
C ReadConfig(const YAML::Node& root) {
  C c;
  if (root && !root.IsMap() && !root.IsNull())
    throw ConfigError("(top level)", YamlReader::Dump(root), "must be a YAML map of keys");
  YamlReader r(root, "");
  c.Visit(r);
  r.RejectUnknown();
  c.Validate();
  return c;
}

/// Loads a config file (or the given default scenario when path is empty) with overrides.
template <class C>
C LoadConfig(const std::string& path, const std::vector<std::string>& overrides) {
  YAML::Node root = LoadYamlWithIncludes(path);
  ApplyOverrides(root, overrides);
  return ReadConfig<C>(root);
}

/// The resolved config as YAML text.
template <class C>
std::string ToYaml(const C& c) {
  YAML::Node root(YAML::NodeType::Map);
  YamlWriter w(root);
  const_cast<C&>(c).Visit(w);
  YAML::Emitter e;
  e << root;
  return std::string(e.c_str()) + "\n";
}

/// Rows for the keys whose value differs from the in-class defaults.
template <class C>
std::vector<std::pair<FlatField, std::string>> DiffFromDefaults(const C& c) {
  std::vector<FlatField> now, def;
  C d;
  Flattener fn(now), fd(def);
  const_cast<C&>(c).Visit(fn);
  d.Visit(fd);
  std::vector<std::pair<FlatField, std::string>> out;
  for (std::size_t i = 0; i < now.size(); ++i)
    if (now[i].value != def[i].value) out.emplace_back(now[i], def[i].value);
  return out;
}

}  // namespace netcatch
