// `netcatch bench shoot`: what contact costs, against the free flight of the same net measured in
// the same run (issue 11 deliverable 4). Nothing here is asserted: speed goals are shown, not tested.
//
//  1. Shots of the default scene (data/scenarios/shoot_default.yaml, 1 s window) with no target
//     (SimulateNet: the free shot), a target so far away that the broad phase culls every step, a
//     near miss (the broad phase passes, nothing touches; also stopped at its verdict: once the net
//     provably cannot reach the target, shoot.h), an edge graze and a centred capture (also stopped
//     at its verdict), for each contact variant (narrow phase x stepping scheme: fcl/substep, the
//     reference, sdf/substep, sdf/multirate, fcl/analytic, sdf/analytic). Every other case
//     runs the whole 1 s window (capture.stop_at_verdict false).
//     Per shot: wall and CPU seconds per simulated second (thread CPU time: on the shared machine
//     the wall clock also counts other people's work) and their ratios to the free shot. The runs
//     are interleaved repetition by repetition so that a change of machine load hits every case;
//     medians are reported with the load average before and after. `--set key=value` overrides a
//     key of every shot (e.g. contact.frequency), after the variant's keys.
//  2. The cost of one contact query near the target: the centred capture is recorded at 10 kHz
//     (positions; velocities by central differences) and every recorded state whose net box
//     reaches the target is replayed through the narrow phase (NetTargetContact::Compute) of each
//     variant, timed with the thread CPU clock: microseconds per query for the whole net, with
//     the primitives it looked at and the contacts it found. `--query-only`: part 2 alone (for a
//     profiler: the recording shot and the replay, no timed shots).
#include <time.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "cli_util.h"
#include "commands.h"
#include "netcatch/core/config.h"
#include "netcatch/core/output.h"
#include "netcatch/net/shoot.h"

namespace netcatch::apps {
namespace {

double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// A contact variant: the keys that select it.
struct Variant {
  std::string label;
  std::vector<std::string> sets;
};

struct Case {
  std::string name;
  bool has_target;
  Vec3d position;
  bool stop_at_verdict;
};

}  // namespace

int RunBenchShoot(const BenchShootArgs& a) {
  if (!a.json.empty() && !CheckOutFile("bench shoot", "--json", a.json)) return 2;
  const std::string path = DataDir() + "/scenarios/shoot_default.yaml";
  const std::vector<Variant> all_variants = {{"fcl/substep", {"contact.narrow_phase=fcl", "contact.stepping=substep"}},
                                         {"sdf/substep", {"contact.narrow_phase=sdf", "contact.stepping=substep"}},
                                         {"sdf/multirate", {"contact.narrow_phase=sdf", "contact.stepping=multirate"}},
                                         {"fcl/analytic", {"contact.narrow_phase=fcl", "contact.stepping=analytic"}},
                                         {"sdf/analytic", {"contact.narrow_phase=sdf", "contact.stepping=analytic"}}};
  std::vector<ShootConfig> configs;
  std::vector<Variant> variants;  // those whose keys the overrides leave valid (the first must be)
  std::vector<std::string> left_out;
  TriangleMesh mesh;
  try {
    for (const Variant& v : all_variants) {
      std::vector<std::string> sets = {"output.nodes=false", "duration=1.0"};
      sets.insert(sets.end(), v.sets.begin(), v.sets.end());
      sets.insert(sets.end(), a.overrides.begin(), a.overrides.end());
      try {
        configs.push_back(LoadConfig<ShootConfig>(path, sets));
        variants.push_back(v);
      } catch (const ConfigError& e) {
        // e.g. --set contact.stiff_step_fraction=1 (substep stepping only) leaves out the multirate
        // and analytic variants; an override the reference variant rejects is bad input.
        if (variants.empty() || a.overrides.empty()) throw;
        left_out.push_back(v.label + " (" + e.what() + ")");
      }
    }
    mesh = LoadTargetMesh(configs.front().target.mesh);
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "netcatch bench shoot: config error: %s\n", e.what());
    return 2;
  }
  for (const std::string& v : left_out) std::printf("variant left out by the overrides: %s\n", v.c_str());
  // The sdf narrow phase's field is built once per process (MeshSdf::Shared): build it here, not
  // inside the first timed shot (its build time is printed).
  for (const ShootConfig& c : configs) {
    if (c.contact.narrow_phase != "sdf") continue;
    const double cpu0 = ThreadCpuSeconds();
    const NetModel model = BuildNetModel(c.net, c.gravity);
    const NetTargetContact warm(model, mesh, c.contact);
    std::printf("sdf field (cell %.2g m) ready in %.2f s CPU (built once per process, shared)\n", c.contact.sdf_cell,
                ThreadCpuSeconds() - cpu0);
  }
  const int reps = a.quick ? 1 : 5;
  // --quick (the ctest smoke run, cli.bench): the shots of the first variant only (fcl/substep, the
  // reference), one repetition; the query costs below still time every variant. At contact.frequency
  // 20000 the other two variants' shots tripled the smoke run's cost and nothing reads them there.
  const std::size_t shot_variants = a.quick ? 1 : variants.size();
  const std::vector<Case> cases = {{"free shot (no target)", false, {0, 0, 0}, false},
                                   {"far (culled)", true, {8.0, 40.0, -0.75}, false},
                                   {"near miss", true, {8.0, 1.2, -0.75}, false},
                                   {"near miss, stop at verdict", true, {8.0, 1.2, -0.75}, true},
                                   // (the default net in air, 2026-12-25: at y 0.65-0.8 m it captures, 0.85-0.95
                                   // grazes, 1.0 misses; the drag-free net grazed at 0.65, the point until then)
                                   {"edge graze", true, {8.0, 0.9, -0.2}, false},
                                   {"centred capture", true, {8.0, 0.02, -0.79}, false},
                                   {"centred capture, stop at verdict", true, {8.0, 0.02, -0.79}, true}};
  const std::vector<double> load_before = LoadAverages();
  std::printf("load average before: %.2f %.2f %.2f; %d repetition(s), interleaved\n", load_before[0],
              load_before[1], load_before[2], reps);
  for (const std::string& k : a.overrides) std::printf("every shot: --set %s\n", k.c_str());

  nlohmann::json out;
  if (!a.query_only) {  // --query-only: part 2 alone
    // 1. Shots. wall/cpu[variant][case] over repetitions, per simulated second.
    struct Row {
      std::vector<double> wall, cpu;
      ShotResult last;
    };
    std::vector<std::vector<Row>> rows(variants.size(), std::vector<Row>(cases.size()));
    for (int r = 0; r < reps; ++r) {
      for (std::size_t v = 0; v < shot_variants; ++v) {
        for (std::size_t c = 0; c < cases.size(); ++c) {
          if (!cases[c].has_target && v > 0) continue;  // one free shot per repetition
          ShootConfig cfg = configs[v];
          cfg.target.position = cases[c].position;
          cfg.capture.stop_at_verdict = cases[c].stop_at_verdict;
          Row& row = rows[v][c];
          const double cpu0 = ThreadCpuSeconds();
          double wall = 0, simulated = 0;
          if (cases[c].has_target) {
            row.last = SimulateShot(cfg, mesh);
            wall = row.last.net.wall_seconds;
            simulated = row.last.net.status.t_reached;
          } else {
            const NetShotResult n = SimulateNet(cfg);
            wall = n.wall_seconds;
            simulated = n.status.t_reached;
          }
          const double cpu = ThreadCpuSeconds() - cpu0;
          simulated = std::max(simulated, 1e-9);
          row.wall.push_back(wall / simulated);
          row.cpu.push_back(cpu / simulated);
        }
      }
    }
    const double free_wall = Median(rows[0][0].wall), free_cpu = Median(rows[0][0].cpu);
    std::printf("free shot of the same net: %.4f s CPU, %.4f s wall per simulated second\n", free_cpu, free_wall);
    out["repetitions"] = reps;
    out["overrides"] = a.overrides;
    out["free_shot"] = {{"cpu_per_simulated_s", free_cpu}, {"wall_per_simulated_s", free_wall}};
    nlohmann::json jcases = nlohmann::json::array();
    for (std::size_t v = 0; v < shot_variants; ++v) {
      std::printf("variant %s (%s)\n", variants[v].label.c_str(),
                  variants[v].sets.empty() ? "the scenario's keys" : [&] {
                    std::string s;
                    for (const auto& k : variants[v].sets) s += (s.empty() ? "" : " ") + k;
                    return s;
                  }().c_str());
      for (std::size_t c = 1; c < cases.size(); ++c) {
        const Row& row = rows[v][c];
        const double cpu = Median(row.cpu), wall = Median(row.wall);
        const ShotResult& s = row.last;
        const double active =
            s.multirate_steps > 0 ? static_cast<double>(s.multirate_active) / static_cast<double>(s.multirate_steps) : 0.0;
        std::printf("  %-34s CPU %.4f s/s = %5.2fx free, wall %.4f s/s = %5.2fx; %.3f s simulated; %ld steps, %ld queries, "
                    "%ld culled, %ld near substeps, %.1f active nodes; max penetration %.2f mm; %s\n",
                    cases[c].name.c_str(), cpu, cpu / free_cpu, wall, wall / free_wall, s.net.status.t_reached,
                    s.net.stats.steps, s.contact_queries,
                    s.contact_skipped, s.near_substeps, active, 1e3 * s.max_penetration, OutcomeName(s.verdict.outcome));
        jcases.push_back({{"variant", variants[v].label},
                          {"case", cases[c].name},
                          {"stop_at_verdict", cases[c].stop_at_verdict},
                          {"cpu_per_simulated_s", cpu},
                          {"wall_per_simulated_s", wall},
                          {"ratio_cpu", cpu / free_cpu},
                          {"ratio_wall", wall / free_wall},
                          {"simulated_s", s.net.status.t_reached},
                          {"queries", s.contact_queries},
                          {"culled", s.contact_skipped},
                          {"near_substeps", s.near_substeps},
                          {"steps", s.net.stats.steps},
                          {"contact_wall_us_per_query",
                           s.contact_queries > 0 ? 1e6 * s.contact_seconds / static_cast<double>(s.contact_queries) : 0.0},
                          {"max_penetration", s.max_penetration},
                          {"multirate_active_nodes_per_step", active},
                          // contact.stepping analytic: the steps taken in closed form, those redone
                          // once in closed form, those rolled back to the substeps (ShotResult)
                          {"multirate_steps", s.multirate_steps},
                          {"analytic_steps", s.analytic_steps},
                          {"analytic_redone", s.analytic_redone},
                          {"analytic_rollbacks", s.analytic_rollbacks},
                          {"outcome", OutcomeName(s.verdict.outcome)}});
      }
    }
    out["cases"] = jcases;
  }

  // 2. Contact queries near the target, replayed from a 10 kHz recording of the centred capture.
  ShootConfig rec = configs[0];
  rec.target.position = {8.0, 0.02, -0.79};
  rec.output.rate_hz = 10000;
  rec.capture.stop_at_verdict = true;
  const ShotResult recorded = SimulateShot(rec, mesh);
  const NetTrajectory& tr = recorded.net.trajectory;
  const NetModel& model = recorded.net.model;
  const int n3 = 3 * model.num_nodes;
  struct State {
    std::vector<double> r, v;
    RigidPose pose;
  };
  std::vector<State> states;
  {
    NetTargetContact probe(model, mesh, configs[0].contact);
    std::vector<double> f(n3);
    for (std::size_t k = 1; k + 1 < tr.t.size(); ++k) {
      State s;
      s.r.assign(tr.at(k), tr.at(k) + n3);
      s.v.resize(n3);
      const double dt = tr.t[k + 1] - tr.t[k - 1];
      for (int i = 0; i < n3; ++i) s.v[i] = (tr.at(k + 1)[i] - tr.at(k - 1)[i]) / dt;
      s.pose.p_WT = recorded.target.p[k];
      s.pose.v_WT = recorded.target.v[k];
      s.pose.w_WT = recorded.target.w[k];
      const Eigen::Vector4d& q = recorded.target.q[k];
      s.pose.R_WT = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).toRotationMatrix();
      // Near: the net's box reaches the target's bounding sphere (the shot's broad phase).
      Eigen::Vector3d lo = Eigen::Map<const Eigen::Vector3d>(s.r.data()), hi = lo;
      for (int i = 1; i < model.num_nodes; ++i) {
        lo = lo.cwiseMin(Eigen::Map<const Eigen::Vector3d>(s.r.data() + 3 * i));
        hi = hi.cwiseMax(Eigen::Map<const Eigen::Vector3d>(s.r.data() + 3 * i));
      }
      const Eigen::Vector3d c = s.pose.p_WT + s.pose.R_WT * probe.reach_center();
      const Eigen::Vector3d gap = (lo - c).cwiseMax(c - hi).cwiseMax(0.0);
      if (gap.norm() <= probe.reach()) states.push_back(std::move(s));
    }
  }
  std::printf("contact query near the target (whole net, %zu recorded states of the centred capture at 10 kHz "
              "whose net box reaches the target):\n",
              states.size());
  nlohmann::json jq = nlohmann::json::array();
  for (std::size_t v = 0; v < variants.size() && !states.empty(); ++v) {
    if (configs[v].contact.stepping != "substep") continue;  // the same query as its narrow phase's
    NetTargetContact contact(model, mesh, configs[v].contact);
    std::vector<double> f(n3);
    std::vector<double> per_query;
    double contacts = 0, candidates = 0, samples = 0;
    const int passes = a.quick ? 1 : 5;
    for (int p = 0; p < passes; ++p) {
      const double cpu0 = ThreadCpuSeconds();
      long nc = 0, nb = 0, ns = 0;
      for (const State& s : states) {
        const ContactResult res = contact.Compute(s.r.data(), s.v.data(), s.pose, f.data());
        nc += res.num_contacts;
        nb += res.broad_phase_candidates;
        ns += res.field_samples;
      }
      samples = static_cast<double>(ns) / static_cast<double>(states.size());
      per_query.push_back((ThreadCpuSeconds() - cpu0) / static_cast<double>(states.size()));
      contacts = static_cast<double>(nc) / static_cast<double>(states.size());
      candidates = static_cast<double>(nb) / static_cast<double>(states.size());
    }
    const double us = 1e6 * Median(per_query);
    std::printf("  %-14s %7.2f us per query (median of %d passes); %.1f primitives past the broad phase, %.1f contacts, "
                "%.1f field samples per query\n",
                variants[v].label.c_str(), us, passes, candidates, contacts, samples);
    jq.push_back({{"variant", variants[v].label},
                  {"us_per_query", us},
                  {"field_samples", samples},
                  {"states", states.size()},
                  {"broad_phase_candidates", candidates},
                  {"contacts", contacts}});
  }
  out["query"] = jq;
  const std::vector<double> load_after = LoadAverages();
  std::printf("load average after: %.2f %.2f %.2f\n", load_after[0], load_after[1], load_after[2]);
  out["load_average_before"] = load_before;
  out["load_average_after"] = load_after;
  if (!a.json.empty() &&
      !WriteOutFile("bench shoot", "--json", a.json, [&](const std::string& path) { WriteJson(path, out); }))
    return 2;
  return 0;
}

}  // namespace netcatch::apps
