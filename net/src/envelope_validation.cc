// Validation of the envelope decision against the full net + contact verdict. See
// envelope_validation.h.
#include "netcatch/net/envelope_validation.h"

#include <algorithm>
#include <exception>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <numbers>
#include <random>
#include <thread>

#include "netcatch/core/output.h"
#include "netcatch/core/rng.h"
#include "netcatch/net/shoot.h"

namespace netcatch {

using Eigen::Vector3d;

std::string ResolveDataPath(const std::string& p) {
  namespace fs = std::filesystem;
  if (fs::path(p).is_absolute() || fs::exists(p)) return p;
  return (fs::path(DataDir()) / p).string();
}

void ValidationConfig::Validate() const {
  for (int d = 0; d < 3; ++d)
    if (!(validation.box_max[d] > validation.box_min[d]))
      throw ConfigError("validation.box_max", FormatValue(validation.box_max),
                        "greater than validation.box_min " + FormatValue(validation.box_min) + " on every axis");
  if (validation.distribution == "boundary") {
    if (!(validation.boundary_radius_max > validation.boundary_radius_min))
      throw ConfigError("validation.boundary_radius_max", FormatValue(validation.boundary_radius_max),
                        "greater than validation.boundary_radius_min " + FormatValue(validation.boundary_radius_min));
    if (!(validation.boundary_time_max > 0))
      throw ConfigError("validation.boundary_time_max", FormatValue(validation.boundary_time_max), "positive");
  }
  // Size guard (issue 13): each truth shot keeps window x rate samples of every node in memory.
  if (!(validation.window * validation.output_rate_hz <= 1e6))
    throw ConfigError("validation.output_rate_hz", FormatValue(validation.output_rate_hz),
                      "gives more than 1e6 samples per truth shot over validation.window " +
                          FormatValue(validation.window) + " s; lower it");
}

nlohmann::json VariantScore::ToJson() const {
  return {{"n", n},
          {"accuracy", accuracy()},
          {"false_fire_rate", false_fire_rate()},
          {"missed_opportunity_rate", missed_opportunity_rate()},
          {"capture_fraction", capture_fraction},
          {"confusion", {{"fire_captured", tp}, {"fire_not_captured", fp}, {"hold_captured", fn}, {"hold_not_captured", tn}}},
          {"test_split_only", test_only},
          {"skill", skill.ToJson()}};
}

nlohmann::json TruthFloor::ToJson() const {
  return {{"n", n},
          {"agreement", n ? nlohmann::json(agreement()) : nlohmann::json(nullptr)},
          {"agreement_ci", {WilsonScore(agree, n).lo, WilsonScore(agree, n).hi}},
          {"disagreement", n ? nlohmann::json(1 - agreement()) : nlohmann::json(nullptr)},
          {"twin_as_predictor", twin.ToJson()}};
}

namespace {
// The goal for a figure of the envelope given the truth's own figure (twin as predictor):
// min(goal, 1 - factor (1 - own)); without a floor (own undefined) the goal itself.
double FloorGoal(double goal, double own, double factor) {
  if (!std::isfinite(own)) return goal;
  return std::min(goal, 1 - factor * (1 - own));
}
nlohmann::json Judged(const VariantScore& s, const ValidationResult& r) {
  const bool have_floor = r.floor.n > 0;
  const double gp = have_floor ? FloorGoal(r.goal_precision, r.floor.twin.precision, r.floor_factor) : r.goal_precision;
  const double gr = have_floor ? FloorGoal(r.goal_recall, r.floor.twin.recall, r.floor_factor) : r.goal_recall;
  auto num = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); };
  const double err = s.n ? double(s.fp + s.fn) / s.n : 0;
  const double dis = have_floor ? 1 - r.floor.agreement() : NAN;
  return {{"precision", num(s.skill.precision)},
          {"precision_goal", gp},
          {"precision_met", std::isfinite(s.skill.precision) && s.skill.precision >= gp},
          {"recall", num(s.skill.recall)},
          {"recall_goal", gr},
          {"recall_met", std::isfinite(s.skill.recall) && s.skill.recall >= gr},
          {"error_rate", err},
          {"truth_disagreement", num(dis)},
          {"error_over_truth_disagreement", num(dis > 0 ? err / dis : NAN)}};
}
}  // namespace

nlohmann::json ValidationResult::Summary() const {
  nlohmann::json j;
  j["draws"] = draws.size();
  j["table_hash"] = table_hash;
  j["distribution"] = distribution;
  if (!loop_states.empty()) {
    j["coverage"] = coverage;
    j["by_source"] = by_source;
    int beyond = 0;
    for (const auto& d : draws)
      if (d.first_contact_time >= 0 && d.first_contact_time > loop_states[d.loop_state].path_end + 1e-9) ++beyond;
    j["path_log"] = {{"states_whose_log_ends_before_the_window",
                      std::count_if(loop_states.begin(), loop_states.end(),
                                    [&](const LoopDecisionState& s) { return s.path_end + 1e-6 < distribution.value("window", 0.0); })},
                     {"first_contact_after_log_end", beyond}};
  }
  j["truth"] = {{"captured", truth_captured}, {"grazed", truth_grazed},       {"missed", truth_missed},
                {"failed", failed},          {"pierced", truth_pierced},        {"max_penetration", truth_max_penetration}};
  j["wall_seconds"] = wall_seconds;
  if (!engine.is_null()) j["engine"] = engine;
  nlohmann::json v;
  for (const auto& s : variants) v[s.name] = s.ToJson();
  j["variants"] = v;
  j["no_skill"] = no_skill.ToJson();
  j["no_skill_test_split"] = no_skill_test.ToJson();
  nlohmann::json fl = floor.ToJson();
  fl["goal_precision"] = goal_precision;
  fl["goal_recall"] = goal_recall;
  fl["floor_factor"] = floor_factor;
  nlohmann::json judged;
  for (const auto& s : variants) judged[s.name] = Judged(s, *this);
  fl["judged"] = judged;
  j["truth_floor"] = fl;
  {
    auto check = [&](const BinarySkill& k) { return nlohmann::json(SkillShortfalls(k, requirement)); };
    nlohmann::json sc = {{"requirement", {{"recall_lo_above", requirement.recall_lo}, {"mcc_lo_above", requirement.mcc_lo}}}};
    for (const auto& s : variants) sc["variants"][s.name] = check(s.skill);
    sc["no_skill"] = {{"never", check(no_skill.never)}, {"always", check(no_skill.always)}, {"random", check(no_skill.random)}};
    sc["no_skill_test_split"] = {{"never", check(no_skill_test.never)},
                                 {"always", check(no_skill_test.always)},
                                 {"random", check(no_skill_test.random)}};
    j["skill_check"] = sc;
  }
  const VariantScore* best = nullptr;
  for (const auto& s : variants)
    if (!best || s.accuracy() > best->accuracy()) best = &s;
  if (best) j["better_variant"] = best->name;
  // Every candidate capture fraction on all draws (train and test together): the calibration curve.
  nlohmann::json scan = nlohmann::json::array();
  for (std::size_t f = 0; f < fractions.size(); ++f) {
    int tp = 0, fp = 0, fn = 0, tn = 0;
    for (const auto& d : draws) {
      const bool truth = d.truth == CaptureVerdict::Outcome::kCaptured, fire = d.tof[f] >= 0;
      (fire ? (truth ? tp : fp) : (truth ? fn : tn))++;
    }
    const double n = static_cast<double>(draws.size());
    scan.push_back({{"capture_fraction", fractions[f]}, {"accuracy", (tp + tn) / n}, {"false_fire_rate", fp / n},
                    {"missed_opportunity_rate", fn / n}});
  }
  j["capture_fraction_scan"] = scan;
  // The rim and sheet tests at every candidate margin on all draws (each draw's decision per margin
  // in `test`, < 0 = hold); written when the draws carry them (the rim scan also, empty, for a table
  // without a rim, as before the sheet came).
  const auto margin_scan = [&](std::vector<double> ValidationDraw::*test, const char* key, const char* margin_key,
                               bool skip_empty) {
    if (draws.empty() || (skip_empty && (draws.front().*test).empty()) ||
        (draws.front().*test).size() != rim_margins.size())
      return;
    nlohmann::json rs = nlohmann::json::array();
    for (std::size_t k = 0; k < rim_margins.size(); ++k) {
      int tp = 0, fp = 0, fn = 0, tn = 0;
      for (const auto& d : draws) {
        const bool t = d.captured(), f = (d.*test)[k] >= 0;
        (f ? (t ? tp : fp) : (t ? fn : tn))++;
      }
      const BinarySkill s = ScoreSkill(tp, fp, fn, tn);
      rs.push_back({{margin_key, rim_margins[k]},
                    {"precision", JsonNumberOrNull(s.precision)},
                    {"recall", JsonNumberOrNull(s.recall)},
                    {"mcc", JsonNumberOrNull(s.mcc)}});
    }
    j[key] = rs;
  };
  margin_scan(&ValidationDraw::rim, "rim_margin_scan", "rim_margin", false);
  margin_scan(&ValidationDraw::sheet, "sheet_margin_scan", "sheet_margin", true);
  nlohmann::json byt = nlohmann::json::array();
  for (const auto& [t, f] : fraction_by_time) byt.push_back({{"t", t}, {"capture_fraction", f}});
  j["capture_fraction_by_time"] = byt;
  return j;
}

ShootConfig TwinShot(const ShootConfig& s, const ShotResult& first, const ValidationParams& vp) {
  ShootConfig t = s;
  t.launch.speed *= 1 + vp.twin_speed_change;
  if (t.solver.method == "explicit" || t.solver.method == "bullet") {
    // The step the first shot actually took (auto or given), times the factor; the contact
    // substeps near the target likewise.
    t.solver.fixed_step = AutoDouble::Of(first.net.stats.fixed_step * vp.twin_step_factor);
    t.contact.step_fraction *= vp.twin_step_factor;
  } else {
    t.solver.rtol *= vp.twin_step_factor;
    t.solver.atol *= vp.twin_step_factor;
    if (!t.solver.atol_velocity.is_auto) t.solver.atol_velocity.value *= vp.twin_step_factor;
  }
  return t;
}

const std::vector<std::string>& DecisionStateColumns() {
  static const std::vector<std::string> c = {
      "trial", "t", "pursuer", "muzzle_x", "muzzle_y", "muzzle_z", "axis_x", "axis_y", "axis_z",
      "shooter_vx", "shooter_vy", "shooter_vz", "body_vx", "body_vy", "body_vz", "level_vx", "level_vy", "level_vz",
      "roll", "pitch", "axis_pitch_deg", "wind_x", "wind_y", "wind_z", "target_px", "target_py", "target_pz",
      "target_vx", "target_vy", "target_vz", "target_ax", "target_ay", "target_az", "x_S", "y_S", "z_S",
      "vx_S", "vy_S", "vz_S", "capturable_est", "capturable_true", "dwell"};
  return c;
}

const std::vector<std::string>& DecisionPathColumns() {
  static const std::vector<std::string> c = {"trial", "t", "px", "py", "pz", "vx", "vy", "vz", "ax", "ay", "az"};
  return c;
}

std::size_t NumericCsv::Col(const std::string& name, const std::string& path) const {
  const auto it = std::find(header.begin(), header.end(), name);
  if (it == header.end()) throw ConfigError(path, "(column " + name + " missing)", "the columns of " + what);
  return static_cast<std::size_t>(it - header.begin());
}

NumericCsv ReadNumericCsv(const std::string& path, const std::string& what) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path, "(missing)", what);
  NumericCsv c;
  c.what = what;
  std::string line;
  if (!std::getline(in, line)) throw ConfigError(path, "(empty)", "a CSV header line");
  {
    std::stringstream ss(line);
    std::string f;
    while (std::getline(ss, f, ',')) c.header.push_back(f);
  }
  long lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty()) continue;
    std::vector<double> r;
    r.reserve(c.header.size());
    const char* p = line.c_str();
    while (true) {
      char* end = nullptr;
      const double v = std::strtod(p, &end);
      if (end == p) throw ConfigError(path, "line " + std::to_string(lineno), "numbers separated by commas");
      r.push_back(v);
      if (*end == ',') p = end + 1;
      else break;
    }
    if (r.size() != c.header.size())
      throw ConfigError(path, "line " + std::to_string(lineno) + " (" + std::to_string(r.size()) + " fields)",
                        std::to_string(c.header.size()) + " fields as in its header");
    c.rows.push_back(std::move(r));
  }
  return c;
}

std::vector<LoopDecisionState> LoadLoopStates(const std::vector<std::string>& dirs, const std::string& table_hash,
                                              double window) {
  namespace fs = std::filesystem;
  std::vector<LoopDecisionState> out;
  for (std::size_t src = 0; src < dirs.size(); ++src) {
    const fs::path d(dirs[src]);
    const std::string meta_path = (d / "decisions.json").string();
    if (!fs::is_directory(d)) throw ConfigError("validation.from_runs", dirs[src], "an existing run or batch folder");
    std::ifstream mi(meta_path);
    if (!mi)
      throw ConfigError(meta_path, "(missing)",
                        "a decision log: run the batch with --set output.decision_states=true (decisions.json, "
                        "decisions.csv, decision_paths.csv)");
    nlohmann::json meta;
    try {
      meta = nlohmann::json::parse(mi);
      if (meta.at("format").get<std::string>() != kDecisionFormat)
        throw ConfigError(meta_path, meta.at("format").dump(), std::string("format ") + kDecisionFormat);
    } catch (const nlohmann::json::exception& e) {
      throw ConfigError(meta_path, "(malformed)", std::string("a JSON decision log header: ") + e.what());
    }
    const std::string run_hash = meta.value("table_hash", "");
    if (run_hash != table_hash)
      throw ConfigError(meta_path + ": table_hash", run_hash.empty() ? "(none: the run had no table)" : run_hash,
                        "the hash of the validated table, " + table_hash +
                            " (the run decided with another net or launch; rebuild or pass its table)");
    const std::string sp = (d / "decisions.csv").string(), pp = (d / "decision_paths.csv").string();
    const char* what = "a decision log file (pursuit runs with output.decision_states: true)";
    const NumericCsv st = ReadNumericCsv(sp, what), pa = ReadNumericCsv(pp, what);
    // The target paths per trial (rows in time order per trial as the logger writes them).
    std::map<int, std::vector<TargetPathSample>> paths;
    {
      const std::size_t ct = pa.Col("trial", pp), cti = pa.Col("t", pp), cp = pa.Col("px", pp), cv = pa.Col("vx", pp),
                        ca = pa.Col("ax", pp);
      for (const auto& r : pa.rows) {
        TargetPathSample s;
        s.t = r[cti];
        s.p = Vector3d(r[cp], r[cp + 1], r[cp + 2]);
        s.v = Vector3d(r[cv], r[cv + 1], r[cv + 2]);
        s.a = Vector3d(r[ca], r[ca + 1], r[ca + 2]);
        auto& v = paths[static_cast<int>(r[ct])];
        if (!v.empty() && !(s.t > v.back().t))
          throw ConfigError(pp, "trial " + std::to_string(static_cast<int>(r[ct])) + " t = " + FormatValue(s.t),
                            "increasing times per trial");
        v.push_back(s);
      }
    }
    auto col = [&](const char* n) { return st.Col(n, sp); };
    const std::size_t c_tr = col("trial"), c_t = col("t"), c_pu = col("pursuer"), c_mu = col("muzzle_x"),
                      c_ax = col("axis_x"), c_sv = col("shooter_vx"), c_bv = col("body_vx"), c_lv = col("level_vx"),
                      c_ro = col("roll"), c_pi = col("pitch"), c_ap = col("axis_pitch_deg"), c_wi = col("wind_x"),
                      c_ce = col("capturable_est"), c_ct = col("capturable_true");
    auto v3 = [](const std::vector<double>& r, std::size_t c) { return Vector3d(r[c], r[c + 1], r[c + 2]); };
    for (const auto& r : st.rows) {
      LoopDecisionState s;
      s.source = static_cast<int>(src);
      s.trial = static_cast<int>(r[c_tr]);
      s.t = r[c_t];
      s.pursuer = static_cast<int>(r[c_pu]);
      s.muzzle_W = v3(r, c_mu);
      s.axis_W = v3(r, c_ax);
      s.shooter_v_W = v3(r, c_sv);
      s.body_v = v3(r, c_bv);
      s.level_v = v3(r, c_lv);
      s.roll = r[c_ro];
      s.pitch = r[c_pi];
      s.axis_pitch_deg = r[c_ap];
      s.wind_W = v3(r, c_wi);
      s.capturable_est = r[c_ce] != 0;
      s.capturable_true = r[c_ct] != 0;
      const auto it = paths.find(s.trial);
      if (it == paths.end())
        throw ConfigError(pp, "(no path of trial " + std::to_string(s.trial) + ")", "the target path of every logged trial");
      const auto& tp = it->second;
      auto k = std::lower_bound(tp.begin(), tp.end(), s.t - 1e-9,
                                [](const TargetPathSample& a, double x) { return a.t < x; });
      if (k == tp.end() || std::abs(k->t - s.t) > 1e-6)
        throw ConfigError(pp, "(trial " + std::to_string(s.trial) + " has no sample at t = " + FormatValue(s.t) + ")",
                          "a target sample at every logged decision time");
      for (; k != tp.end() && k->t <= s.t + window + 1e-9; ++k) {
        TargetPathSample q = *k;
        q.t -= s.t;
        s.path.push_back(q);
      }
      s.path_end = s.path.back().t;
      out.push_back(std::move(s));
    }
  }
  if (out.empty())
    throw ConfigError("validation.from_runs", FormatValue(dirs), "folders whose decision logs hold at least one state "
                                                                 "(an armed pursuer: capture mode with a net)");
  return out;
}

ShootConfig LoopStateShot(const EnvelopeBuildConfig& net, const LoopDecisionState& st) {
  ShootConfig c;
  static_cast<NetShotConfig&>(c) = net;
  c.launch.muzzle_position = {st.muzzle_W.x(), st.muzzle_W.y(), st.muzzle_W.z()};
  c.launch.direction = {st.axis_W.x(), st.axis_W.y(), st.axis_W.z()};
  c.launch.shooter_velocity = {st.shooter_v_W.x(), st.shooter_v_W.y(), st.shooter_v_W.z()};
  c.net.wind = {st.wind_W.x(), st.wind_W.y(), st.wind_W.z()};
  c.output.nodes = false;
  c.target.motion = "kinematic";
  const TargetPathSample& s0 = st.path.front();
  c.target.position = {s0.p.x(), s0.p.y(), s0.p.z()};
  c.target.velocity = {s0.v.x(), s0.v.y(), s0.v.z()};
  c.target.acceleration = {s0.a.x(), s0.a.y(), s0.a.z()};
  // Heading along the velocity, turning at (v x a)_z / |v_xy|^2 (as the loop's full-net scorer).
  const double vxy2 = s0.v.head<2>().squaredNorm();
  c.target.yaw = vxy2 > 1e-12 ? std::atan2(s0.v.y(), s0.v.x()) : 0.0;
  c.target.angular_velocity = {0.0, 0.0, vxy2 > 1e-2 ? (s0.v.x() * s0.a.y() - s0.v.y() * s0.a.x()) / vxy2 : 0.0};
  c.target.path = st.path;
  return c;
}

ShootConfig DrawShot(const ValidationConfig& cfg, const EnvelopeTable& table, const ValidationDraw& d,
                     const LoopDecisionState* loop) {
  const ValidationParams& vp = cfg.validation;
  const EnvelopeBuildConfig& tc = table.config();
  ShootConfig s;
  if (loop) {
    s = LoopStateShot(tc, *loop);
  } else {
    static_cast<NetShotConfig&>(s) = tc;
    s.launch = TableLaunch(tc, d.conditions);
    s.net.wind = {d.conditions.wind_x, 0.0, 0.0};
  }
  s.duration = vp.window;
  s.output.rate_hz = vp.output_rate_hz;
  s.output.nodes = false;
  s.contact = cfg.contact;
  s.capture = cfg.capture;
  s.capture.stop_at_verdict = true;
  s.target.mesh = cfg.target_mesh;
  s.target.motion = "kinematic";
  if (!loop) {
    const Eigen::Matrix3d R_WS = ShooterFrame(s.launch);
    const Vector3d p_W = R_WS * d.p_S, v_W = R_WS * d.v_S;
    s.target.position = {p_W.x(), p_W.y(), p_W.z()};
    s.target.velocity = {v_W.x(), v_W.y(), v_W.z()};
    s.target.yaw = d.yaw;
  }
  return s;
}

const std::vector<std::string>& DrawColumns() {
  static const std::vector<std::string> c = {
      "draw", "x_S", "y_S", "z_S", "vx_S", "vy_S", "vz_S", "yaw", "shooter_vx", "shooter_vy", "shooter_vz", "wind_x",
      "axis_pitch_deg", "truth", "first_contact_time", "fire_static", "fire_tof_corners", "fire_tof",
      "fire_tof_refit", "calibration", "twin_truth", "cross_time", "cross_radius", "late_cross_time", "late_gauge",
      "source", "trial", "pursuer", "t_run", "path_end", "max_penetration", "pierced_queries", "t_open", "t_close",
      "rim_cross_time", "rim_rho", "rim_radius", "sheet_radius", "fire_rim", "fire_sheet"};
  return c;
}

void WriteDrawsCsv(const std::string& path, const ValidationResult& r) {
  CsvWriter csv(path, DrawColumns());
  double f_cal = 1;
  for (const auto& s : r.variants)
    if (s.name == "tof_refit") f_cal = s.capture_fraction;
  std::size_t k_cal = 0;
  for (std::size_t k = 0; k < r.fractions.size(); ++k)
    if (r.fractions[k] == f_cal) k_cal = k;
  for (std::size_t i = 0; i < r.draws.size(); ++i) {
    const ValidationDraw& d = r.draws[i];
    const LoopDecisionState* ls = d.loop_state >= 0 ? &r.loop_states[d.loop_state] : nullptr;
    const LaunchConditions& c = d.conditions;
    auto yes = [](bool b) { return b ? 1.0 : 0.0; };
    csv.Row({static_cast<double>(i), d.p_S.x(), d.p_S.y(), d.p_S.z(), d.v_S.x(), d.v_S.y(), d.v_S.z(), d.yaw,
             c.shooter_vx, c.shooter_vy, c.shooter_vz, c.wind_x, c.axis_pitch_deg, static_cast<double>(d.truth),
             d.first_contact_time, yes(d.fire_static), yes(d.tof[0] >= 0), yes(d.tof_table >= 0),
             yes(d.tof[k_cal] >= 0), yes(d.calibration), d.has_twin ? static_cast<double>(d.twin_truth) : NAN,
             d.cross_time, d.cross_radius, d.late_cross_time, d.late_gauge, ls ? ls->source : NAN,
             ls ? ls->trial : NAN, ls ? ls->pursuer : NAN, ls ? ls->t : NAN, ls ? ls->path_end : NAN,
             d.max_penetration, static_cast<double>(d.pierced_queries), d.t_open, d.t_close, d.rim_cross.time,
             d.rim_cross.rho, d.rim_cross.rim, d.rim_cross.sheet, d.rim.empty() ? NAN : yes(d.rim[0] >= 0),
             d.sheet.empty() ? NAN : yes(d.sheet[0] >= 0)});
  }
  csv.Close();
}

DrawReplay LoadDrawReplay(const std::string& dir, long index) {
  namespace fs = std::filesystem;
  DrawReplay rp;
  const std::string cfg_path = (fs::path(dir) / "config.resolved.yaml").string();
  if (!fs::is_regular_file(cfg_path))
    throw ConfigError("FOLDER", dir, "a folder written by `netcatch envelope validate --out` (config.resolved.yaml, "
                                     "draws.csv, summary.json)");
  rp.cfg = LoadConfig<ValidationConfig>(cfg_path, {});
  const ValidationParams& vp = rp.cfg.validation;
  const std::string draws_path = (fs::path(dir) / "draws.csv").string();
  const NumericCsv csv = ReadNumericCsv(draws_path, "draws.csv of `netcatch envelope validate --out`");
  rp.draws = static_cast<long>(csv.rows.size());
  if (index < 0 || index >= rp.draws)
    throw ConfigError("--draw", std::to_string(index),
                      rp.draws ? "a draw of " + draws_path + ": 0 to " + std::to_string(rp.draws - 1)
                               : draws_path + " to hold a draw (it has none)");
  auto col = [&](const char* n) { return csv.rows[static_cast<std::size_t>(index)][csv.Col(n, draws_path)]; };
  if (col("draw") != static_cast<double>(index))
    throw ConfigError(draws_path, "row " + std::to_string(index) + ": draw " + FormatValue(col("draw")),
                      "the rows in draw order, column draw = the row's index");
  try {
    rp.table = EnvelopeTable::Load(ResolveDataPath(vp.table));
  } catch (const ConfigError& e) {
    throw ConfigError("validation.table", e.value(), e.expected());
  }
  {
    // summary.json's table_hash checks the table (a folder without summary.json is not checked);
    // a summary.json that is there must be the validation's: an object whose table_hash is a string.
    const std::string sum_path = (fs::path(dir) / "summary.json").string();
    std::ifstream in(sum_path);
    std::string want;
    if (in) {
      const nlohmann::json sum = nlohmann::json::parse(in, nullptr, false);
      if (!sum.is_object())
        throw ConfigError(sum_path, sum.is_discarded() ? "not JSON" : sum.dump().substr(0, 40),
                          "the summary.json of `netcatch envelope validate --out` (a JSON object)");
      if (sum.contains("table_hash")) {
        if (!sum["table_hash"].is_string())
          throw ConfigError(sum_path + ": table_hash", sum["table_hash"].dump().substr(0, 40),
                            "the hash of the table the draws were scored with, a string");
        want = sum["table_hash"].get<std::string>();
      }
    }
    if (!want.empty() && want != rp.table.hash())
      throw ConfigError("validation.table", vp.table + " (hash " + rp.table.hash() + ")",
                        "the table the draws were scored with, hash " + want + " (summary.json table_hash)");
  }
  // The row's inputs as validate wrote them: finite numbers, outcome codes, a drawn launch inside
  // the table's grid (a mutated row is refused naming the column, not flown as garbage).
  const std::string row = "row " + std::to_string(index) + ": ";
  auto bad = [&](const char* n, const std::string& expected) {
    throw ConfigError(draws_path, row + n + " = " + FormatValue(col(n)), expected);
  };
  for (const char* n : {"x_S", "y_S", "z_S", "vx_S", "vy_S", "vz_S", "yaw", "shooter_vx", "shooter_vy", "shooter_vz",
                        "wind_x", "axis_pitch_deg", "first_contact_time"})
    if (!std::isfinite(col(n))) bad(n, "a finite number");
  auto outcome_code = [](double v) { return v == 0 || v == 1 || v == 2; };
  if (!outcome_code(col("truth"))) bad("truth", "an outcome code: 0 missed, 1 grazed, 2 captured");
  if (!std::isnan(col("twin_truth")) && !outcome_code(col("twin_truth")))
    bad("twin_truth", "an outcome code (0 missed, 1 grazed, 2 captured) or nan without a twin");
  if (col("first_contact_time") != -1 && col("first_contact_time") < 0)
    bad("first_contact_time", "a time >= 0, or -1 without contact");
  const bool loop_state = !std::isnan(col("source"));
  if (loop_state)
    for (const char* n : {"source", "trial", "pursuer", "t_run"})
      if (!std::isfinite(col(n))) bad(n, "a finite number (a loop state's source folder, trial, pursuer, time)");
  ValidationDraw& d = rp.recorded;
  d.p_S = Vector3d(col("x_S"), col("y_S"), col("z_S"));
  d.v_S = Vector3d(col("vx_S"), col("vy_S"), col("vz_S"));
  d.yaw = col("yaw");
  d.conditions = {col("shooter_vx"), col("shooter_vy"), col("shooter_vz"), col("wind_x"), col("axis_pitch_deg")};
  if (!loop_state && !rp.table.InGrid(d.conditions))
    throw ConfigError(draws_path,
                      row + "launch conditions (" + FormatValue(col("shooter_vx")) + ", " + FormatValue(col("shooter_vy")) +
                          ", " + FormatValue(col("shooter_vz")) + ", " + FormatValue(col("wind_x")) + ", " +
                          FormatValue(col("axis_pitch_deg")) + ")",
                      "shooter_vx, shooter_vy, shooter_vz, wind_x, axis_pitch_deg inside the table's grid "
                      "(a drawn state is drawn inside it)");
  d.truth = static_cast<CaptureVerdict::Outcome>(static_cast<int>(col("truth")));
  d.first_contact_time = col("first_contact_time");
  d.has_twin = !std::isnan(col("twin_truth"));
  if (d.has_twin) d.twin_truth = static_cast<CaptureVerdict::Outcome>(static_cast<int>(col("twin_truth")));
  d.cross_time = col("cross_time");
  d.cross_radius = col("cross_radius");
  if (!std::isnan(col("source"))) {
    // A loop state: found again among the run folders' logged states by source, trial, pursuer, t.
    for (LoopDecisionState& st : LoadLoopStates(vp.from_runs, rp.table.hash(), std::min(vp.window, rp.table.times().back())))
      if (st.source == col("source") && st.trial == col("trial") && st.pursuer == col("pursuer") && st.t == col("t_run")) {
        rp.loop.push_back(std::move(st));
        break;
      }
    if (rp.loop.empty())
      throw ConfigError("validation.from_runs", FormatValue(vp.from_runs),
                        "the run folders the draws came from, logging draw " + std::to_string(index) + "'s state");
    d.loop_state = 0;
  }
  rp.shot = DrawShot(rp.cfg, rp.table, d, rp.loop.empty() ? nullptr : &rp.loop.front());
  return rp;
}

NetCrossing CrossingAfterOpen(const CornerTrack& tr, const Vector3d& p0, const Vector3d& v, double t_lo,
                              double t_hi) {
  NetCrossing out;
  const auto& ts = tr.t;
  if (ts.size() < 2 || !(t_hi > t_lo)) return out;
  auto centroid = [](const std::array<Vector3d, 4>& q) { return Vector3d(0.25 * (q[0] + q[1] + q[2] + q[3])); };
  auto normal = [](const std::array<Vector3d, 4>& q) {
    Vector3d n = (q[2] - q[0]).cross(q[3] - q[1]);
    if (n.x() < 0) n = -n;
    return n.norm() > 0 ? Vector3d(n.normalized()) : Vector3d(Vector3d::UnitX());
  };
  // Signed distance of the target ahead of the plane at sample k.
  auto dist = [&](std::size_t k) { return normal(tr.c[k]).dot(p0 + v * ts[k] - centroid(tr.c[k])); };
  std::size_t k0 = static_cast<std::size_t>(std::lower_bound(ts.begin(), ts.end(), t_lo) - ts.begin());
  if (k0 >= ts.size()) return out;
  double da = dist(k0);
  if (da <= 0) return out;  // already behind the net when the search starts
  for (std::size_t k = k0 + 1; k < ts.size() && ts[k - 1] < t_hi; ++k) {
    const double db = dist(k);
    if (db > 0) {
      da = db;
      continue;
    }
    const double f = da / (da - db);
    const double t = ts[k - 1] + f * (ts[k] - ts[k - 1]);
    if (t > t_hi) return out;
    std::array<Vector3d, 4> q;
    for (int i = 0; i < 4; ++i) q[i] = (1 - f) * tr.c[k - 1][i] + f * tr.c[k][i];
    const Vector3d c = centroid(q), n = (q[2] - q[0]).cross(q[3] - q[1]), x = p0 + v * t;
    double orient = 0;  // s: the sign that makes the centroid inside
    for (int i = 0; i < 4; ++i) orient -= (q[(i + 1) % 4] - q[i]).cross(q[i] - c).dot(n);
    const double sgn = orient >= 0 ? 1.0 : -1.0;
    double g = 0;
    for (int i = 0; i < 4; ++i) {
      const Vector3d d = q[(i + 1) % 4] - q[i];
      const double a = sgn * d.cross(x - c).dot(n), b = sgn * d.cross(q[i] - c).dot(n);
      if (b < 0) g = std::max(g, a / b);
      else if (a < 0) g = INFINITY;  // degenerate edge through the centroid: outside unless on it
    }
    out.time = t;
    out.gauge = g;
    return out;
  }
  return out;
}

std::vector<ValidationDraw> DrawValidationStates(const ValidationParams& vp, const EnvelopeTable& table,
                                                 std::uint64_t seed) {
  if (vp.distribution != "box" && vp.distribution != "boundary")
    throw ConfigError("validation.distribution", vp.distribution, "box or boundary");
  const bool boundary = vp.distribution == "boundary";
  // Each distribution its own stream: adding the boundary draw left the box draws unchanged.
  std::mt19937_64 rng = RngStreams(seed).Stream(boundary ? "envelope-validation-boundary" : "envelope-validation");
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const auto& ax = table.axes();
  auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * u01(rng); };
  const double window = std::min(vp.window, table.times().back());
  std::vector<ValidationDraw> draws(vp.draws);
  for (ValidationDraw& d : draws) {
    d.conditions = {uniform(ax[0].front(), ax[0].back()), uniform(ax[1].front(), ax[1].back()),
                    uniform(ax[2].front(), ax[2].back()), uniform(ax[3].front(), ax[3].back()), ax[4].front()};
    // (the pitch axis draws only when it varies: draws of tables without it are unchanged)
    if (ax[4].size() > 1) d.conditions.axis_pitch_deg = uniform(ax[4].front(), ax[4].back());
    Vector3d place = Vector3d::Zero();
    if (boundary) {
      // The crossing (header comment): time, then the place in the net's plane at that time.
      const auto [t_open, t_close] = table.OpenCloseAt(d.conditions);
      const double t_lo = std::clamp(vp.boundary_time_min * t_open, 0.0, window);
      const double t_hi = std::clamp(vp.boundary_time_max * t_close, t_lo, window);
      d.cross_time = uniform(t_lo, t_hi);
      d.cross_radius = uniform(vp.boundary_radius_min, vp.boundary_radius_max);
      const double angle = uniform(0, 2 * std::numbers::pi);
      const CornerTrack tr = table.TrackAt(d.conditions);
      const auto& ts = tr.t;
      std::size_t k = static_cast<std::size_t>(std::upper_bound(ts.begin(), ts.end(), d.cross_time) - ts.begin());
      k = std::clamp<std::size_t>(k, 1, ts.size() - 1);
      const double f = std::clamp((d.cross_time - ts[k - 1]) / (ts[k] - ts[k - 1]), 0.0, 1.0);
      std::array<Vector3d, 4> q;
      Vector3d centre = Vector3d::Zero();
      for (int i = 0; i < 4; ++i) {
        q[i] = (1 - f) * tr.c[k - 1][i] + f * tr.c[k][i];
        centre += 0.25 * q[i];
      }
      double radius = 0;
      for (const auto& c : q) radius += 0.25 * (c - centre).norm();
      Vector3d n = (q[2] - q[0]).cross(q[3] - q[1]);
      n = n.norm() > 0 ? Vector3d(n.normalized()) : Vector3d::UnitX();
      // An orthonormal pair in the plane (any one: the angle is uniform).
      const Vector3d e1 = (std::abs(n.z()) < 0.9 ? n.cross(Vector3d::UnitZ()) : n.cross(Vector3d::UnitY())).normalized();
      const Vector3d e2 = n.cross(e1);
      place = centre + d.cross_radius * radius * (std::cos(angle) * e1 + std::sin(angle) * e2);
    } else {
      for (int k = 0; k < 3; ++k) d.p_S[k] = uniform(vp.box_min[k], vp.box_max[k]);
    }
    // Uniform in the ball: direction uniform on the sphere, radius ~ cube root.
    Vector3d dir;
    do {
      dir = Vector3d(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
    } while (dir.squaredNorm() > 1 || dir.squaredNorm() < 1e-6);
    d.v_S = dir.normalized() * vp.max_speed * std::cbrt(u01(rng));
    d.yaw = uniform(0, 2 * std::numbers::pi);
    if (boundary) d.p_S = place - d.v_S * d.cross_time;
  }
  return draws;
}

nlohmann::json ValidationParams::DistributionJson() const {
  if (distribution == "boundary")
    return {{"name", distribution},
            {"boundary_time_min", boundary_time_min},
            {"boundary_time_max", boundary_time_max},
            {"boundary_radius_min", boundary_radius_min},
            {"boundary_radius_max", boundary_radius_max},
            {"max_speed", max_speed},
            {"stream", "envelope-validation-boundary"}};
  return {{"name", distribution}, {"box_min", box_min}, {"box_max", box_max}, {"max_speed", max_speed},
          {"stream", "envelope-validation"}};
}

namespace {

// The envelope's view of a loop state, as the loop decides (pursuit/autofire.cc Capturable): the
// target's position and absolute velocity in the shooter frame S of the logged axis (the net
// carries the shooter's velocity, the table's shots too), and the launch conditions: the
// shooter's velocity in the gun's heading frame H, which is the body frame of a level pursuer
// (the table's nodes) and for a tilted one the frame in which the table's level launch has the
// same velocity relative to S.
void LoopView(const LoopDecisionState& st, ValidationDraw& d) {
  LaunchParams l;
  l.direction = {st.axis_W.x(), st.axis_W.y(), st.axis_W.z()};
  const Eigen::Matrix3d R_WS = ShooterFrame(l);
  const TargetPathSample& s0 = st.path.front();
  d.p_S = R_WS.transpose() * (s0.p - st.muzzle_W);
  d.v_S = R_WS.transpose() * s0.v;
  d.conditions = {st.level_v.x(), st.level_v.y(), st.level_v.z(), 0.0, st.axis_pitch_deg};
  d.yaw = s0.v.head<2>().squaredNorm() > 1e-12 ? std::atan2(s0.v.y(), s0.v.x()) : 0.0;
}

// validation.from_runs: loads the states, checks the grid covers them, and picks up to
// vp.draws of them, an equal share per folder, from the stream "envelope-validation-runs".
void SelectLoopStates(const ValidationParams& vp, const EnvelopeTable& table, std::uint64_t seed,
                      ValidationResult& res) {
  std::vector<LoopDecisionState> all =
      LoadLoopStates(vp.from_runs, table.hash(), std::min(vp.window, table.times().back()));
  // Coverage of every logged state (not only the picked ones), per axis and in all.
  const auto& ax = table.axes();
  const char* names[EnvelopeTable::kAxes] = {"shooter_vx", "shooter_vy", "shooter_vz", "wind_x", "axis_pitch_deg"};
  std::array<int, EnvelopeTable::kAxes> outside{};
  std::array<double, EnvelopeTable::kAxes> lo, hi;
  lo.fill(INFINITY);
  hi.fill(-INFINITY);
  int inside = 0;
  double pitch_lo = INFINITY, pitch_hi = -INFINITY, pitch_dev = 0;
  for (const auto& st : all) {
    ValidationDraw d;
    LoopView(st, d);
    const double x[EnvelopeTable::kAxes] = {d.conditions.shooter_vx, d.conditions.shooter_vy, d.conditions.shooter_vz,
                                            d.conditions.wind_x, d.conditions.axis_pitch_deg};
    for (int a = 0; a < EnvelopeTable::kAxes; ++a) {
      lo[a] = std::min(lo[a], x[a]);
      hi[a] = std::max(hi[a], x[a]);
      outside[a] += x[a] < ax[a].front() - 1e-9 || x[a] > ax[a].back() + 1e-9;
    }
    inside += table.InGrid(d.conditions);
    pitch_lo = std::min(pitch_lo, st.axis_pitch_deg);
    pitch_hi = std::max(pitch_hi, st.axis_pitch_deg);
    pitch_dev = std::max(pitch_dev, std::abs(st.axis_pitch_deg - table.config().table.mount_pitch_deg));
  }
  const double n_all = static_cast<double>(all.size()), share = inside / n_all;
  nlohmann::json cov = {{"states", all.size()}, {"inside", share}, {"required", vp.min_coverage}};
  int worst = 0;
  for (int a = 0; a < EnvelopeTable::kAxes; ++a) {
    cov["axes"][names[a]] = {{"states_min", lo[a]}, {"states_max", hi[a]}, {"grid", {ax[a].front(), ax[a].back()}},
                             {"outside", outside[a] / n_all}};
    if (outside[a] > outside[worst]) worst = a;
  }
  cov["axis_pitch_deg"] = {{"states_min", pitch_lo}, {"states_max", pitch_hi},
                           {"table", table.config().table.mount_pitch_deg}, {"max_deviation", pitch_dev},
                           {"note", "the table's launch axis is the level mount's; a tilted pursuer's gravity differs"}};
  res.coverage = cov;
  if (share < vp.min_coverage)
    throw ConfigError("validation.table", vp.table,
                      "a table whose grid covers >= " + FormatValue(vp.min_coverage) + " of the decision states (it covers " +
                          FormatValue(share) + "; most outside on " + names[worst] + ": states " + FormatValue(lo[worst]) +
                          ".." + FormatValue(hi[worst]) + ", grid " + FormatValue(ax[worst].front()) + ".." +
                          FormatValue(ax[worst].back()) + ")");
  // An equal share per folder, without replacement.
  std::mt19937_64 rng = RngStreams(seed).Stream("envelope-validation-runs");
  const int n_src = static_cast<int>(vp.from_runs.size());
  std::vector<std::vector<int>> per(n_src);
  for (int i = 0; i < static_cast<int>(all.size()); ++i) per[all[i].source].push_back(i);
  std::vector<int> pick;
  const int quota = std::max(1, vp.draws / n_src);
  for (auto& v : per) {
    std::shuffle(v.begin(), v.end(), rng);
    v.resize(std::min<std::size_t>(v.size(), quota));
    pick.insert(pick.end(), v.begin(), v.end());
  }
  std::shuffle(pick.begin(), pick.end(), rng);
  std::vector<int> logged(n_src, 0);
  for (const auto& st : all) ++logged[st.source];
  for (int i : pick) {
    ValidationDraw d;
    LoopView(all[i], d);
    d.loop_state = static_cast<int>(res.loop_states.size());
    res.loop_states.push_back(std::move(all[i]));
    res.draws.push_back(std::move(d));
  }
  nlohmann::json src = nlohmann::json::array();
  for (int k = 0; k < n_src; ++k)
    src.push_back({{"folder", vp.from_runs[k]}, {"states_logged", logged[k]}, {"states_scored", per[k].size()}});
  res.distribution = {{"name", "runs"},
                      {"sources", src},
                      {"stream", "envelope-validation-runs"},
                      {"window", std::min(vp.window, table.times().back())},
                      {"truth", "full net + contact at the target on its logged true path (cubic Hermite between "
                                "control steps; after the log ends, the last sample's constant-acceleration parabola)"}};
}

}  // namespace

ValidationResult PrepareValidation(const ValidationConfig& cfg, const EnvelopeTable& table) {
  const ValidationParams& vp = cfg.validation;
  ValidationResult res;
  res.fractions = {1.0, 0.8, 0.6, 0.5, 0.4, 0.3, 0.25, 0.2, 0.15, 0.1, 0.075, 0.05};
  // Candidate rim margins (m) and the table's own first.
  res.rim_margins = {table.config().table.rim_margin, -0.1, 0.0, 0.1, 0.15, 0.2, 0.25, 0.3, 0.4, 0.5};
  // The draw, sequential in one seeded stream (independent of the number of jobs); or the loop's
  // decision states (validation.from_runs).
  if (vp.from_runs.empty()) {
    res.draws = DrawValidationStates(vp, table, cfg.seed);
    res.distribution = vp.DistributionJson();
  } else {
    SelectLoopStates(vp, table, cfg.seed, res);
  }
  res.requirement = {vp.skill_recall_lo, vp.skill_mcc_lo};
  res.table_hash = table.hash();
  const int n_draws = static_cast<int>(res.draws.size());
  const int n_cal = static_cast<int>(std::lround(vp.calibration_fraction * n_draws));
  for (int i = 0; i < n_draws; ++i) res.draws[i].calibration = i < n_cal;
  return res;
}

void ShootValidationDraw(const ValidationConfig& cfg, const EnvelopeTable& table, const TriangleMesh& mesh,
                         const ValidationResult& res, ValidationDraw& d) {
  const ValidationParams& vp = cfg.validation;
  const ShootConfig s = DrawShot(cfg, table, d, d.loop_state >= 0 ? &res.loop_states[d.loop_state] : nullptr);
  const ShotResult r = SimulateShot(s, mesh);
  d.status = r.net.status.name();
  d.truth = r.verdict.outcome;
  d.first_contact_time = r.verdict.first_contact_time;
  d.max_penetration = r.max_penetration;
  d.pierced_queries = r.pierced_queries;
  if (vp.twin) {
    const ShotResult r2 = SimulateShot(TwinShot(s, r, vp), mesh);
    d.has_twin = true;
    d.twin_status = r2.net.status.name();
    d.twin_truth = r2.verdict.outcome;
  }
  d.fire_static = table.CapturableStatic(d.conditions, d.p_S);
  d.tof.clear();
  for (double f : res.fractions) d.tof.push_back(table.CaptureTimeOfFlight(d.conditions, d.p_S, d.v_S, f));
  d.tof_table = table.CaptureTimeOfFlight(d.conditions, d.p_S, d.v_S);
  d.rim.clear();
  d.sheet.clear();
  if (table.has_rim())
    for (double m : res.rim_margins) d.rim.push_back(table.CaptureRim(d.conditions, d.p_S, d.v_S, m));
  if (table.has_sheet())
    for (double m : res.rim_margins) d.sheet.push_back(table.CaptureSheet(d.conditions, d.p_S, d.v_S, m));
  d.rim_cross = table.RimCrossingAt(d.conditions, d.p_S, d.v_S);
  {
    const auto [t_open, t_close] = table.OpenCloseAt(d.conditions);
    d.t_open = t_open;
    d.t_close = t_close;
    const NetCrossing x =
        CrossingAfterOpen(table.TrackAt(d.conditions), d.p_S, d.v_S, t_open, std::min(vp.window, table.times().back()));
    d.late_cross_time = x.time;
    d.late_gauge = x.gauge;
  }
}

ValidationResult ValidateEnvelope(const ValidationConfig& cfg, const EnvelopeTable& table,
                                  const std::function<void(int, int)>& progress) {
  const auto start = std::chrono::steady_clock::now();
  ValidationResult res = PrepareValidation(cfg, table);
  const int n_draws = static_cast<int>(res.draws.size());
  // The truth shots.
  const TriangleMesh mesh = LoadTargetMesh(cfg.target_mesh, "target_mesh");
  std::atomic<int> next{0}, done{0};
  std::mutex progress_mutex;
  // The first exception of any worker (e.g. a ConfigError of the shot's contact, thrown when its
  // model is built) stops the others and is rethrown here once all have joined: escaping a
  // std::thread it would terminate the process (fuzz_cli case: contact.thickness 1e-300 puts the
  // default stiff_depth beyond the contact radius: SIGABRT instead of exit 2).
  std::exception_ptr error;
  auto worker = [&] {
    try {
      for (int i = next++; i < n_draws; i = next++) {
        ShootValidationDraw(cfg, table, mesh, res, res.draws[i]);
        const int k = ++done;
        if (progress) {
          std::lock_guard<std::mutex> lock(progress_mutex);
          progress(k, n_draws);
        }
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(progress_mutex);
      if (!error) error = std::current_exception();
      next = n_draws;
    }
  };
  int jobs = cfg.validation.jobs > 0 ? cfg.validation.jobs
                                     : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  jobs = std::max(1, std::min(jobs, n_draws));
  std::vector<std::thread> threads;
  for (int j = 1; j < jobs; ++j) threads.emplace_back(worker);
  worker();
  for (auto& t : threads) t.join();
  if (error) std::rethrow_exception(error);
  ScoreValidation(cfg, table, res);
  res.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return res;
}

void ScoreValidation(const ValidationConfig& cfg, const EnvelopeTable& table, ValidationResult& res) {
  const ValidationParams& vp = cfg.validation;
  res.failed = res.truth_captured = res.truth_grazed = res.truth_missed = res.truth_pierced = 0;
  res.truth_max_penetration = 0;
  res.variants.clear();
  res.fraction_by_time.clear();
  res.floor = {};
  for (const auto& d : res.draws) {
    if (d.status != "complete") ++res.failed;
    if (d.truth == CaptureVerdict::Outcome::kCaptured) ++res.truth_captured;
    else if (d.truth == CaptureVerdict::Outcome::kGrazed) ++res.truth_grazed;
    else ++res.truth_missed;
    res.truth_pierced += d.pierced_queries > 0;
    res.truth_max_penetration = std::max(res.truth_max_penetration, d.max_penetration);
  }
  SkillOptions so;
  so.bootstrap = vp.bootstrap;
  so.seed = cfg.seed;
  res.goal_precision = vp.goal_precision;
  res.goal_recall = vp.goal_recall;
  res.floor_factor = vp.floor_factor;
  struct Rule {
    std::string name;
    bool test_only;
    std::function<bool(const ValidationDraw&)> fires;
  };
  std::vector<Rule> rules;  // every variant's rule, for the per-folder scores of the runs
  auto score = [&](const std::string& name, double fraction, bool test_only, auto fires) {
    rules.push_back({name, test_only, fires});
    VariantScore s;
    s.name = name;
    s.capture_fraction = fraction;
    s.test_only = test_only;
    for (const auto& d : res.draws) {
      if (test_only && d.calibration) continue;
      const bool truth = d.truth == CaptureVerdict::Outcome::kCaptured;
      const bool fire = fires(d);
      ++s.n;
      (fire ? (truth ? s.tp : s.fp) : (truth ? s.fn : s.tn))++;
    }
    s.skill = ScoreSkill(s.tp, s.fp, s.fn, s.tn, so);
    return s;
  };
  {
    std::vector<bool> all, test;
    for (const auto& d : res.draws) {
      all.push_back(d.captured());
      if (!d.calibration) test.push_back(d.captured());
    }
    res.no_skill = ScoreNoSkill(all, so);
    res.no_skill_test = ScoreNoSkill(test, so);
    std::vector<bool> first, twin;
    for (const auto& d : res.draws)
      if (d.has_twin && d.status == "complete" && d.twin_status == "complete") {
        first.push_back(d.captured());
        twin.push_back(d.twin_captured());
        res.floor.agree += d.captured() == d.twin_captured();
      }
    res.floor.n = static_cast<int>(first.size());
    res.floor.twin = ScoreSkill(first, twin, so);
  }
  res.variants.push_back(score("static", 1.0, false, [](const ValidationDraw& d) { return d.fire_static; }));
  res.variants.push_back(score("tof_corners", 1.0, false, [](const ValidationDraw& d) { return d.tof[0] >= 0; }));
  res.variants.push_back(score("tof", table.config().table.capture_fraction, false,
                               [](const ValidationDraw& d) { return d.tof_table >= 0; }));
  // The same quadrilateral test on past t_close (CrossingAfterOpen): the net as a bag after its
  // corners have closed; the table's capture fraction, nothing refitted.
  {
    const double kappa = table.config().table.capture_fraction;
    res.variants.push_back(score("tof_through_close", kappa, false, [kappa](const ValidationDraw& d) {
      return d.late_cross_time >= 0 && d.late_gauge <= kappa;
    }));
  }
  // Calibration: the fraction with the best accuracy on the training draws (ties: fewer false fires).
  std::size_t best = 0;
  int best_right = -1, best_fp = 0;
  for (std::size_t f = 0; f < res.fractions.size(); ++f) {
    int right = 0, fp = 0;
    for (const auto& d : res.draws) {
      if (!d.calibration) continue;
      const bool truth = d.truth == CaptureVerdict::Outcome::kCaptured, fire = d.tof[f] >= 0;
      right += fire == truth;
      fp += fire && !truth;
    }
    if (right > best_right || (right == best_right && fp < best_fp)) {
      best = f;
      best_right = right;
      best_fp = fp;
    }
  }
  res.variants.push_back(score("tof_refit", res.fractions[best], true,
                               [best](const ValidationDraw& d) { return d.tof[best] >= 0; }));
  // By crossing time: the crossing does not depend on the fraction (the quads are nested), so each
  // draw the corner quad passes falls in one time bin; per bin, the fraction with the best accuracy
  // on the training draws (a time-dependent capture region, as the net bunches and spreads).
  const std::vector<double> edges = {0.0, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.5, 0.6, 2.0};
  auto bin_of = [&](const ValidationDraw& d) {
    if (d.tof[0] < 0) return -1;
    int b = 0;
    while (b + 2 < static_cast<int>(edges.size()) && d.tof[0] >= edges[b + 1]) ++b;
    return b;
  };
  std::vector<std::size_t> best_by_bin(edges.size() - 1, 0);
  for (std::size_t b = 0; b + 1 < edges.size(); ++b) {
    int best_right_b = -1;
    for (std::size_t f = 0; f < res.fractions.size(); ++f) {
      int right = 0;
      for (const auto& d : res.draws)
        if (d.calibration && bin_of(d) == static_cast<int>(b))
          right += (d.tof[f] >= 0) == (d.truth == CaptureVerdict::Outcome::kCaptured);
      if (right > best_right_b) {
        best_right_b = right;
        best_by_bin[b] = f;
      }
    }
    res.fraction_by_time.push_back({0.5 * (edges[b] + std::min(edges[b + 1], 1.0)), res.fractions[best_by_bin[b]]});
  }
  res.variants.push_back(score("tof_refit_by_time", -1, true, [&](const ValidationDraw& d) {
    const int b = bin_of(d);
    return b >= 0 && d.tof[best_by_bin[b]] >= 0;
  }));
  // The rim (or sheet) test with the table's margin, and the margin refitted for the best MCC on
  // the training draws (scored on the test split only).
  auto margin_variants = [&](const std::string& name, std::vector<double> ValidationDraw::*per_margin) {
    res.variants.push_back(score(name, res.rim_margins[0], false,
                                 [per_margin](const ValidationDraw& d) { return (d.*per_margin)[0] >= 0; }));
    std::size_t best_m = 0;
    double best_mcc = -2;
    for (std::size_t k = 0; k < res.rim_margins.size(); ++k) {
      int tp = 0, fp = 0, fn = 0, tn = 0;
      for (const auto& d : res.draws) {
        if (!d.calibration) continue;
        const bool t = d.captured(), f = (d.*per_margin)[k] >= 0;
        (f ? (t ? tp : fp) : (t ? fn : tn))++;
      }
      const double mcc = ScoreSkill(tp, fp, fn, tn).mcc;
      if (std::isfinite(mcc) && mcc > best_mcc) {
        best_mcc = mcc;
        best_m = k;
      }
    }
    res.variants.push_back(score(name + "_refit", res.rim_margins[best_m], true,
                                 [per_margin, best_m](const ValidationDraw& d) { return (d.*per_margin)[best_m] >= 0; }));
  };
  if (table.has_rim()) margin_variants("rim", &ValidationDraw::rim);
  if (table.has_sheet()) margin_variants("sheet", &ValidationDraw::sheet);
  if (!res.loop_states.empty()) {
    // The run's own decision on the true target (its test, conditions and table as logged).
    res.variants.push_back(score("loop_logged", -1, false, [&](const ValidationDraw& d) {
      return res.loop_states[d.loop_state].capturable_true;
    }));
    // Per folder (each a distribution of its own: scenario, target motion, ...).
    res.by_source = nlohmann::json::array();
    for (std::size_t k = 0; k < vp.from_runs.size(); ++k) {
      nlohmann::json src = {{"folder", vp.from_runs[k]}};
      std::vector<bool> truth, twin_first, twin;
      for (const auto& d : res.draws)
        if (res.loop_states[d.loop_state].source == static_cast<int>(k)) {
          truth.push_back(d.captured());
          if (d.has_twin && d.status == "complete" && d.twin_status == "complete") {
            twin_first.push_back(d.captured());
            twin.push_back(d.twin_captured());
          }
        }
      src["states"] = truth.size();
      src["captured"] = std::count(truth.begin(), truth.end(), true);
      src["no_skill"] = ScoreNoSkill(truth, so).ToJson();
      src["truth_twin"] = ScoreSkill(twin_first, twin, so).ToJson();
      for (const Rule& r : rules) {
        int tp = 0, fp = 0, fn = 0, tn = 0;
        for (const auto& d : res.draws) {
          if (res.loop_states[d.loop_state].source != static_cast<int>(k) || (r.test_only && d.calibration)) continue;
          const bool t = d.captured(), f = r.fires(d);
          (f ? (t ? tp : fp) : (t ? fn : tn))++;
        }
        src["variants"][r.name] = ScoreSkill(tp, fp, fn, tn, so).ToJson();
      }
      res.by_source.push_back(src);
    }
  }
}

void WriteValidationFiles(const std::string& dir, const ValidationConfig& cfg, const EnvelopeTable& table,
                          const ValidationResult& r) {
  namespace fs = std::filesystem;
  WriteText((fs::path(dir) / "config.resolved.yaml").string(), ToYaml(cfg));
  WriteJson((fs::path(dir) / "summary.json").string(), r.Summary());
  WriteDrawsCsv((fs::path(dir) / "draws.csv").string(), r);
  // The envelope at the grid's centre conditions, for the picture: corner tracks in S.
  const auto& ax = table.axes();
  const LaunchConditions mid{0.5 * (ax[0].front() + ax[0].back()), 0.5 * (ax[1].front() + ax[1].back()),
                             0.5 * (ax[2].front() + ax[2].back()), 0.5 * (ax[3].front() + ax[3].back()),
                             0.5 * (ax[4].front() + ax[4].back())};
  const CornerTrack tr = table.TrackAt(mid);
  CsvWriter ct((fs::path(dir) / "corners_S.csv").string(),
               {"t", "c0_x", "c0_y", "c0_z", "c1_x", "c1_y", "c1_z", "c2_x", "c2_y", "c2_z", "c3_x", "c3_y", "c3_z"});
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    std::vector<double> row = {tr.t[k]};
    for (const auto& p : tr.c[k]) row.insert(row.end(), {p.x(), p.y(), p.z()});
    ct.Row(row);
  }
  ct.Close();
}

}  // namespace netcatch
