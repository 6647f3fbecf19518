// Outputs of one pursuit run and the Monte Carlo batch; see runner.h.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>

#include "netcatch/core/output.h"
#include "netcatch/core/skill.h"
#include "netcatch/pursuit/decision_log.h"
#include "netcatch/pursuit/runner.h"

namespace netcatch::pursuit {
namespace fs = std::filesystem;

namespace {

void WriteTable(const std::string& path, const Table& t) {
  CsvWriter w(path, t.columns);
  const std::size_t nc = t.columns.size();
  for (std::size_t r = 0; r < t.rows(); ++r) w.Row(t.data.data() + r * nc, nc);
}

std::string CsvQuote(const std::string& s) {
  std::string o = "\"";
  for (char ch : s) o += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return o + "\"";
}
}  // namespace

nlohmann::json SummaryJson(const PursuitResult& r) {
  nlohmann::json j;
  j["status"] = ToJson(r.status);
  j["seed"] = r.seed;
  j["verdict"] = r.verdict;
  j["scorer"] = r.scorer;
  j["scorer_note"] = r.scorer == "envelope"
                         ? "verdicts are the envelope model's opinion (its time-of-flight test on the true target), "
                           "not the full net + contact physics"
                         : r.scorer == "full_net"
                               ? "verdicts from the full net + contact shot on the true target state at fire time "
                                 "(target on a constant-acceleration path over the shot)"
                               : "verdicts from the " + r.scorer + " scorer";
  j["t_capture"] = JsonNumberOrNull(r.t_capture >= 0 ? r.t_capture : NAN);
  j["t_first_fire"] = JsonNumberOrNull(r.t_first_fire >= 0 ? r.t_first_fire : NAN);
  j["shots_fired"] = r.shots;
  nlohmann::json shots = nlohmann::json::array();
  for (const auto& s : r.shot_list)
    shots.push_back({{"shooter", s.shooter},
                     {"t_fire", s.t_fire},
                     {"t_verdict", s.t_verdict},
                     {"verdict", ShotVerdict::Name(s.verdict.kind)},
                     {"t_contact", JsonNumberOrNull(s.verdict.t_contact >= 0 ? s.verdict.t_contact : NAN)},
                     {"scorer", s.verdict.scorer},
                     {"detail", s.verdict.detail},
                     {"shot_status", ToJson(s.verdict.status)},
                     {"max_penetration", JsonNumberOrNull(s.verdict.max_penetration)},
                     {"pierced_queries", s.verdict.pierced_queries >= 0 ? nlohmann::json(s.verdict.pierced_queries)
                                                                        : nlohmann::json(nullptr)},
                     {"estimate_in_shooter_frame", {s.p_S_estimate.x(), s.p_S_estimate.y(), s.p_S_estimate.z()}},
                     {"truth_in_shooter_frame", {s.p_S_true.x(), s.p_S_true.y(), s.p_S_true.z()}}});
  j["shots"] = shots;
  j["min_separation"] = JsonNumberOrNull(r.min_separation);
  nlohmann::json err = nlohmann::json::array();
  for (double e : r.mean_position_error) err.push_back(JsonNumberOrNull(e));
  j["mean_position_error"] = err;
  j["capturable_fraction"] = r.capturable_fraction;
  j["estimators"] = r.estimator_names;
  j["comms"] = {{"messages_sent", r.comms.messages_sent},
                {"messages_delivered", r.comms.messages_delivered},
                {"messages_dropped", r.comms.messages_dropped},
                {"bytes_sent", r.comms.bytes_sent},
                {"bytes_delivered", r.comms.bytes_delivered},
                {"bytes_per_message", EstimateMessage::kWireBytes}};
  j["sim_seconds"] = r.sim_seconds;
  return j;
}

void WritePursuitRun(const std::string& dir, const PursuitScenario& cfg, const PursuitResult& r) {
  fs::create_directories(dir);
  const fs::path d(dir);
  WriteText((d / "config.resolved.yaml").string(), ToYaml(cfg));
  WriteText((d / "seed.txt").string(), std::to_string(r.seed) + "\n");
  const std::vector<std::pair<std::string, const Table*>> tables = {{"pursuers", &r.pursuers},
                                                                   {"target", &r.target},
                                                                   {"estimates", &r.estimates},
                                                                   {"inputs", &r.inputs},
                                                                   {"messages", &r.messages}};
  if (cfg.output.csv)
    for (const auto& [name, t] : tables) WriteTable((d / (name + ".csv")).string(), *t);
  {
    std::ofstream ev(d / "events.csv");
    ev << "t,pursuer,kind,detail\n";
    char buf[32];
    for (const auto& e : r.events) {
      std::snprintf(buf, sizeof buf, "%.17g", e.t);
      ev << buf << "," << e.pursuer << "," << e.kind << "," << CsvQuote(e.detail) << "\n";
    }
  }
  if (cfg.output.npz) {
    std::vector<NpyArray> arrays;
    for (const auto& [name, t] : tables)
      for (std::size_t c = 0; c < t->columns.size(); ++c) {
        NpyArray a;
        a.name = name + "." + t->columns[c];
        a.f64 = t->Column(t->columns[c]);
        a.shape = {a.f64.size()};
        arrays.push_back(std::move(a));
      }
    WriteNpz((d / "log.npz").string(), arrays);
  }
  WriteJson((d / "summary.json").string(), SummaryJson(r));
  if (cfg.output.decision_states) WriteDecisionLog(dir, r.decision_header, r.decisions, r.decision_paths);
  // Wall-clock figures differ between identical runs: kept apart from the reproducible outputs.
  WriteJson((d / "timing.json").string(), {{"wall_seconds", r.wall_seconds},
                                           {"envelope_build_seconds", r.envelope_build_seconds},
                                           {"real_time_factor", r.wall_seconds > 0 ? r.sim_seconds / r.wall_seconds : 0}});
}

BatchRow ToBatchRow(const PursuitResult& r) {
  BatchRow row;
  row.seed = r.seed;
  row.status = r.status.name();
  row.message = r.status.message;
  row.verdict = r.verdict;
  row.t_capture = r.t_capture;
  row.t_first_fire = r.t_first_fire;
  row.shots = r.shots;
  row.min_separation = r.min_separation;
  double s = 0;
  int k = 0;
  for (double e : r.mean_position_error)
    if (std::isfinite(e)) s += e, ++k;
  row.mean_position_error = k ? s / k : NAN;
  row.wall_seconds = r.wall_seconds;
  return row;
}

BatchResult RunBatch(const PursuitScenario& cfg, int trials, int jobs, const std::string& dir,
                     const std::function<void(int, int)>& progress, std::shared_ptr<const Envelope> envelope,
                     const std::atomic<bool>* cancel) {
  const auto wall0 = std::chrono::steady_clock::now();
  BatchResult b;
  b.trials = trials;
  // The envelope (one full-net shot) is built once and shared read-only by every trial.
  std::shared_ptr<const Envelope> env =
      envelope ? std::move(envelope) : std::make_shared<const Envelope>(BuildEnvelope(cfg.fire, cfg.gun));
  b.envelope_build_seconds = env->build_seconds;
  b.rows.resize(trials);
  std::vector<Table> dec(trials), dpath(trials);
  struct ShotCounts {
    int captured = 0, scored = 0, pierced = 0;
  };
  std::vector<ShotCounts> shot_counts(trials);
  std::atomic<int> next{0}, done{0};
  std::mutex progress_mutex;
  auto worker = [&]() {
    for (int i = next++; i < trials; i = next++) {
      BatchRow& row = b.rows[i];
      row.trial = i;
      row.seed = cfg.seed + static_cast<std::uint64_t>(i);
      PursuitScenario c = cfg;
      c.seed = row.seed;
      RunOptions o;
      o.envelope = env;
      o.log = false;
      o.scenario_dir = dir;
      o.trial = i;
      o.cancel = cancel;
      if (cancel && cancel->load()) {
        row.status = "timeout";
        row.verdict = "none";
        row.message = "not started: the batch was cancelled (its wall limit) before this trial";
      } else {
        try {
          const int trial = row.trial;
          const std::uint64_t seed = row.seed;
          PursuitResult r = RunPursuit(c, o);
          for (const auto& s : r.shot_list) {
            ++shot_counts[i].scored;
            shot_counts[i].captured += s.verdict.kind == ShotVerdict::Kind::kCaptured;
            shot_counts[i].pierced += s.verdict.pierced_queries > 0;
          }
          dec[i] = std::move(r.decisions);
          dpath[i] = std::move(r.decision_paths);
          row = ToBatchRow(r);
          row.trial = trial;
          row.seed = seed;
        } catch (const std::exception& e) {
          row.status = "error";
          row.verdict = "none";
          row.message = e.what();
        }
      }
      const int d = ++done;
      if (progress) {
        std::lock_guard<std::mutex> lock(progress_mutex);
        progress(d, trials);
      }
    }
  };
  std::vector<std::thread> pool;
  for (int j = 0; j < std::max(1, std::min(jobs, trials)); ++j) pool.emplace_back(worker);
  for (auto& th : pool) th.join();

  double tsum = 0, shots = 0;
  if (cfg.output.decision_states) {
    b.decision_header = DecisionLogHeader(cfg, *env, trials);
    b.decisions.columns = DecisionStateColumns();
    b.decision_paths.columns = DecisionPathColumns();
    for (int i = 0; i < trials; ++i) {
      b.decisions.data.insert(b.decisions.data.end(), dec[i].data.begin(), dec[i].data.end());
      b.decision_paths.data.insert(b.decision_paths.data.end(), dpath[i].data.begin(), dpath[i].data.end());
    }
  }
  for (std::size_t i = 0; i < b.rows.size(); ++i) {
    const auto& r = b.rows[i];
    if (r.status != "complete") {
      ++b.failed;
      continue;
    }
    b.shots_captured += shot_counts[i].captured;
    b.shots_scored += shot_counts[i].scored;
    b.shots_pierced += shot_counts[i].pierced;
    ++b.valid;
    shots += r.shots;
    if (r.verdict == "captured") {
      ++b.captures;
      tsum += r.t_capture;
    }
    b.grazed += r.verdict == "grazed";
    b.missed += r.verdict == "missed";
    b.not_scored += r.verdict == "none";
  }
  b.capture_rate = b.valid ? double(b.captures) / b.valid : 0;
  const Interval ci = WilsonScore(b.captures, b.valid);
  b.ci_low = ci.lo;
  b.ci_high = ci.hi;
  b.mean_time_to_capture = b.captures ? tsum / b.captures : -1;
  b.mean_shots = b.valid ? shots / b.valid : 0;
  b.scorer = cfg.scorer.kind;
  b.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return b;
}

nlohmann::json BatchJson(const BatchResult& b) {
  nlohmann::json j;
  j["trials"] = b.trials;
  j["captures"] = b.captures;
  j["capture_rate"] = b.capture_rate;
  j["ci_low"] = b.ci_low;
  j["ci_high"] = b.ci_high;
  j["ci_method"] = "Wilson score, 95 %, over the trials that completed";
  j["failed_trials"] = b.failed;
  {
    // The failed trials by status (per_trial names each one's and its message).
    nlohmann::json by = nlohmann::json::object();
    for (const auto& r : b.rows)
      if (r.status != "complete") by[r.status] = by.value(r.status, 0) + 1;
    j["failed_by_status"] = by;
  }
  j["valid_trials"] = b.valid;
  j["scorer"] = b.scorer;
  j["scorer_note"] = b.scorer == "envelope" ? "captures are the envelope model's opinion, not the full net + contact physics"
                                            : b.scorer == "full_net" ? "captures scored by the full net + contact shot"
                                                                     : "captures scored by " + b.scorer;
  {
    // Every verdict of the completed trials, each share with its Wilson interval (they add up to
    // valid_trials; `none`: the trial ended without a scored shot).
    nlohmann::json o;
    for (const auto& [name, k] : {std::pair<const char*, int>{"captured", b.captures}, {"grazed", b.grazed},
                                  {"missed", b.missed}, {"none", b.not_scored}}) {
      const Interval ci = WilsonScore(k, b.valid);
      o[name] = {{"count", k},
                 {"share", b.valid ? nlohmann::json(double(k) / b.valid) : nlohmann::json(nullptr)},
                 {"ci", {ci.lo, ci.hi}}};
    }
    o["note"] = "each completed trial's best verdict (captured > grazed > missed; none: no shot scored); "
                "share of the completed trials with its 95 % Wilson score interval";
    j["outcomes"] = o;
  }
  j["mean_time_to_capture"] = JsonNumberOrNull(b.mean_time_to_capture >= 0 ? b.mean_time_to_capture : NAN);
  j["mean_shots_fired"] = b.mean_shots;
  {
    const Interval ci = WilsonScore(b.shots_captured, b.shots_scored);
    j["shots"] = {{"scored", b.shots_scored},
                  {"captured", b.shots_captured},
                  {"capture_share", b.shots_scored ? nlohmann::json(double(b.shots_captured) / b.shots_scored)
                                                   : nlohmann::json(nullptr)},
                  {"capture_share_ci", {ci.lo, ci.hi}},
                  {"pierced", b.shots_pierced},
                  {"note", "fired shots of the completed trials, captured by the scorer's verdict"}};
  }
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& r : b.rows)
    rows.push_back({{"trial", r.trial},
                    {"seed", r.seed},
                    {"status", r.status},
                    {"message", r.message},
                    {"verdict", r.verdict},
                    {"t_capture", JsonNumberOrNull(r.t_capture >= 0 ? r.t_capture : NAN)},
                    {"t_first_fire", JsonNumberOrNull(r.t_first_fire >= 0 ? r.t_first_fire : NAN)},
                    {"shots_fired", r.shots},
                    {"min_separation", JsonNumberOrNull(r.min_separation)},
                    {"mean_position_error", JsonNumberOrNull(r.mean_position_error)}});
  j["per_trial"] = rows;
  return j;
}

}  // namespace netcatch::pursuit
