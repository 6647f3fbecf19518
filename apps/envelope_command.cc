// `netcatch envelope build` (lookup tables of the flying envelope from the full net) and
// `netcatch envelope validate` (the envelope's decision against the full net + contact verdict).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "cli_util.h"
#include "commands.h"
#include "netcatch/core/config.h"
#include "netcatch/core/output.h"
#include "netcatch/net/envelope_validation.h"
#include "netcatch/net/shoot.h"

namespace netcatch::apps {
namespace fs = std::filesystem;

int RunEnvelopeBuild(const EnvelopeBuildArgs& a) {
  const std::string path =
      a.config.empty() ? (fs::path(DataDir()) / "scenarios" / "envelope_default.yaml").string() : a.config;
  EnvelopeBuildConfig cfg;
  try {
    cfg = LoadConfig<EnvelopeBuildConfig>(path, a.overrides);
  } catch (const ConfigError& e) {
    std::cerr << "netcatch envelope build: config error: " << e.what() << "\n";
    return 2;
  }
  std::string out = a.out;
  if (out.empty()) {
    std::string stem = fs::path(path).stem().string();
    if (stem.rfind("envelope_", 0) == 0) stem = stem.substr(9);
    out = (fs::path(DataDir()) / "envelope" / (stem + ".json")).string();
  }
  if (!GuardShotCost("envelope build", cfg, a.quiet)) return 2;  // one grid node's shot (net/shot_cost.h)
  if (!CheckOutFile("envelope build", "--out", out)) return 2;
  if (!a.quiet) {
    std::cout << "netcatch envelope build: " << path << "\n";
    PrintDiffFromDefaults(cfg);
  }
  ProgressBar bar("full-net shots", a.quiet);
  EnvelopeTable table;
  try {
    table = EnvelopeTable::Build(cfg, [&](int done, int total) {
      bar.Update(double(done) / total, std::to_string(done) + "/" + std::to_string(total));
    });
  } catch (const ConfigError& e) {
    std::cerr << "netcatch envelope build: config error: " << e.what() << "\n";
    return 2;
  } catch (const std::runtime_error& e) {
    std::cerr << "netcatch envelope build: " << e.what() << "\n";
    return 3;
  }
  bar.Done();
  if (!WriteOutFile("envelope build", "--out", out, [&](const std::string& f) { table.Write(f); })) return 2;
  if (!a.quiet)
    std::printf("  %d grid nodes x %zu samples; hash %s\n  table: %s\n", table.num_nodes(), table.times().size(),
                table.hash().c_str(), out.c_str());
  return 0;
}

namespace {
void PrintSkill(const char* indent, const BinarySkill& k) {
  auto f = [](double x) { return std::isfinite(x) ? x : -1.0; };
  std::printf("%sprecision %.3f [%.3f, %.3f]  recall %.3f [%.3f, %.3f]  F1 %.3f [%.3f, %.3f]\n", indent,
              f(k.precision), f(k.precision_ci.lo), f(k.precision_ci.hi), f(k.recall), f(k.recall_ci.lo),
              f(k.recall_ci.hi), f(k.f1), f(k.f1_ci.lo), f(k.f1_ci.hi));
  std::printf("%sMCC %.3f [%.3f, %.3f]  balanced accuracy %.3f [%.3f, %.3f]  fires %.3f of draws\n", indent,
              f(k.mcc), f(k.mcc_ci.lo), f(k.mcc_ci.hi), f(k.balanced_accuracy), f(k.balanced_accuracy_ci.lo),
              f(k.balanced_accuracy_ci.hi), f(k.fire_rate));
}

void PrintScore(const VariantScore& s) {
  std::printf("  %-15s n %4d  accuracy %.4f  false fire %.4f  missed opportunity %.4f", s.name.c_str(), s.n,
              s.accuracy(), s.false_fire_rate(), s.missed_opportunity_rate());
  if (s.name != "static" && s.capture_fraction > 0) std::printf("  (capture_fraction %.3f)", s.capture_fraction);
  std::printf("\n                  confusion: fire & captured %d, fire & not %d, hold & captured %d, hold & not %d\n",
              s.tp, s.fp, s.fn, s.tn);
  PrintSkill("                  ", s.skill);
}
}  // namespace

int RunEnvelopeValidate(const EnvelopeValidateArgs& a) {
  const std::string path =
      a.config.empty() ? (fs::path(DataDir()) / "scenarios" / "envelope_validate.yaml").string() : a.config;
  ValidationConfig cfg;
  EnvelopeTable table;
  try {
    cfg = LoadConfig<ValidationConfig>(path, a.overrides);
    if (!a.from_runs.empty()) cfg.validation.from_runs = a.from_runs;
    try {
      table = EnvelopeTable::Load(ResolveDataPath(cfg.validation.table));
    } catch (const ConfigError& e) {  // the table's loader names its own key; the user gave validation.table
      throw ConfigError("validation.table", e.value(), e.expected());
    }
    LoadTargetMesh(cfg.target_mesh, "target_mesh");
  } catch (const ConfigError& e) {
    std::cerr << "netcatch envelope validate: config error: " << e.what() << "\n";
    return 2;
  }
  // The truth shots' size guard (net/shot_cost.h): their duration is validation.window, their net the table's.
  const ShotCostKeys truth_keys{"validation.window", "validation.table", "'" + cfg.validation.table + "'",
                                "validation.output_rate_hz"};
  if (!GuardShotCost("envelope validate", DrawShot(cfg, table, ValidationDraw{}, nullptr), a.quiet, truth_keys))
    return 2;
  if (!a.out.empty() && !CheckOutFolder("envelope validate", a.out)) return 2;
  if (!a.quiet) {
    std::cout << "netcatch envelope validate: " << path << "\n";
    PrintDiffFromDefaults(cfg);
    std::printf("  table %s (hash %s, %d nodes)\n", cfg.validation.table.c_str(), table.hash().c_str(), table.num_nodes());
    if (cfg.validation.from_runs.empty())
      std::printf("  draw distribution: %s\n", cfg.validation.DistributionJson().dump().c_str());
  }
  ProgressBar bar("truth shots", a.quiet);
  ValidationResult r;
  try {
    // (validation.from_runs: the decision logs are read and checked before the first shot)
    r = ValidateEnvelope(cfg, table, [&](int done, int total) {
      bar.Update(double(done) / total, std::to_string(done) + "/" + std::to_string(total));
    });
  } catch (const ConfigError& e) {
    bar.Done();
    std::cerr << "netcatch envelope validate: config error: " << e.what() << "\n";
    return 2;
  }
  bar.Done();
  if (r.truth_pierced > 0) {
    char which[160], detail[120];
    std::snprintf(which, sizeof which, "%d of %zu truth shots had a thread or node reach the target's surface",
                  r.truth_pierced, r.draws.size());
    std::snprintf(detail, sizeof detail, "deepest %.2f mm; draws.csv pierced_queries", 1e3 * r.truth_max_penetration);
    PrintWarnings("envelope validate", {PierceWarning(which, detail, true, cfg.contact.frequency)});
  }
  if (!a.quiet) {
    std::printf("  truth (full net + contact): %d captured, %d grazed, %d missed of %zu (%d runs not complete); %.1f s\n",
                r.truth_captured, r.truth_grazed, r.truth_missed, r.draws.size(), r.failed, r.wall_seconds);
    std::printf("  truth contact: deepest %.2f mm; %d shots with a thread through the target's surface\n",
                1e3 * r.truth_max_penetration, r.truth_pierced);
    for (const auto& s : r.variants) PrintScore(s);
    std::printf("  no-skill rules on the same draws (-1: undefined):\n");
    for (const auto& [name, k] : {std::pair<const char*, const BinarySkill*>{"never", &r.no_skill.never},
                                  {"always", &r.no_skill.always},
                                  {"random", &r.no_skill.random}}) {
      std::printf("  %-15s\n", name);
      PrintSkill("                  ", *k);
    }
    {
      // The same requirement for every variant and every no-skill rule (summary.json's skill_check).
      const auto sc = r.Summary()["skill_check"];
      std::printf("  skill check (recall and MCC lower 95 %% bounds above %.2f and %.2f):\n", r.requirement.recall_lo,
                  r.requirement.mcc_lo);
      auto line = [](const std::string& name, const nlohmann::json& shortfalls) {
        std::string why;
        for (const auto& x : shortfalls) why += (why.empty() ? "" : "; ") + x.get<std::string>();
        std::printf("    %-18s %s\n", name.c_str(), shortfalls.empty() ? "meets" : ("fails: " + why).c_str());
      };
      for (const auto& [name, sh] : sc["variants"].items()) line(name, sh);
      for (const auto& [name, sh] : sc["no_skill"].items()) line("(no skill) " + name, sh);
    }
    if (r.floor.n > 0) {
      std::printf("  truth floor: the perturbed twin agrees on %d of %d draws (%.4f); as a predictor of the truth:\n",
                  r.floor.agree, r.floor.n, r.floor.agreement());
      PrintSkill("                  ", r.floor.twin);
    }
    std::printf("  tof_refit_by_time fractions (crossing time s: fraction):");
    for (const auto& [t, f] : r.fraction_by_time) std::printf(" %.3f:%.3f", t, f);
    std::printf("\n  better variant: %s\n", r.Summary()["better_variant"].get<std::string>().c_str());
    if (!r.loop_states.empty()) {
      std::printf("  loop decision states: %s\n  grid coverage: %.4f of %d logged states\n", r.distribution.dump().c_str(),
                  r.coverage["inside"].get<double>(), r.coverage["states"].get<int>());
      for (const auto& src : r.by_source) {
        std::printf("  %s: %d states, %d captured\n", src["folder"].get<std::string>().c_str(), src["states"].get<int>(),
                    src["captured"].get<int>());
        for (const auto& [name, k] : src["variants"].items())
          std::printf("    %-18s precision %s recall %s MCC %s\n", name.c_str(), k["precision"].dump().c_str(),
                      k["recall"].dump().c_str(), k["mcc"].dump().c_str());
      }
    }
  }
  // The outputs, the picture included, go to a temporary folder moved to --out whole.
  if (!a.out.empty() && !WriteStaged("envelope validate", a.out, [&](const std::string& dir) {
    WriteValidationFiles(dir, cfg, table, r);  // (complete before the picture reads them)
    if (!a.no_plots) RunPlotScript("plot_envelope.py", dir, "envelope.png", a.quiet, a.out);
  }))
    return 2;
  if (!a.out.empty() && !a.quiet)
    std::printf("  outputs: %s/{summary.json, draws.csv, corners_S.csv, config.resolved.yaml}\n", a.out.c_str());
  return 0;
}

int RunEnvelopeReplay(const EnvelopeReplayArgs& a) {
  DrawReplay rp;
  TriangleMesh mesh;
  try {
    rp = LoadDrawReplay(a.folder, a.draw);
    if (!a.out.empty()) rp.shot.output.nodes = true;  // for shot.png (recording changes no step)
    mesh = LoadTargetMesh(rp.shot.target.mesh, "target_mesh");
  } catch (const ConfigError& e) {
    std::cerr << "netcatch envelope replay: config error: " << e.what() << " (nothing written)\n";
    return 2;
  }
  if (!GuardShotCost("envelope replay", rp.shot, a.quiet,
                     {"validation.window", "validation.table", "'" + rp.cfg.validation.table + "'",
                      "validation.output_rate_hz"}))
    return 2;
  if (!a.out.empty() && !CheckOutFolder("envelope replay", a.out)) return 2;
  const ValidationDraw& d = rp.recorded;
  if (!a.quiet) {
    std::printf("netcatch envelope replay: %s draw %ld of %ld (%s)\n", a.folder.c_str(), a.draw, rp.draws,
                rp.loop.empty() ? "a drawn state" : "a logged loop state");
    std::printf("  target in S (%.4f, %.4f, %.4f) m, velocity (%.4f, %.4f, %.4f) m/s, yaw %.4f rad; shooter (%.3f, "
                "%.3f, %.3f) m/s, wind %.3f m/s, axis pitch %.2f deg\n",
                d.p_S.x(), d.p_S.y(), d.p_S.z(), d.v_S.x(), d.v_S.y(), d.v_S.z(), d.yaw, d.conditions.shooter_vx,
                d.conditions.shooter_vy, d.conditions.shooter_vz, d.conditions.wind_x, d.conditions.axis_pitch_deg);
    std::cout << std::flush;
  }
  ShotResult r, twin;
  try {
    r = SimulateShot(rp.shot, mesh);
    if (d.has_twin) twin = SimulateShot(TwinShot(rp.shot, r, rp.cfg.validation), mesh);
  } catch (const ConfigError& e) {
    std::cerr << "netcatch envelope replay: config error: " << e.what() << "\n";
    return 2;
  }
  const bool same = r.verdict.outcome == d.truth && r.verdict.first_contact_time == d.first_contact_time &&
                    (!d.has_twin || twin.verdict.outcome == d.twin_truth);
  bool plotted = false;
  if (!a.out.empty() && !WriteStaged("envelope replay", a.out, [&](const std::string& dir) {
        WriteShot(dir, rp.shot, ToYaml(rp.shot), r);
        if (!a.no_plots) plotted = RunPlotScript("plot_net.py", dir, "shot.png", true);
      }))
    return 2;
  if (!a.quiet) {
    std::printf("  truth: %s, first contact %.4f s (draws.csv: %s, %.4f s)\n", OutcomeName(r.verdict.outcome),
                r.verdict.first_contact_time, OutcomeName(d.truth), d.first_contact_time);
    if (d.has_twin)
      std::printf("  twin (launch speed x (1 + %g), step x %g): %s (draws.csv: %s)\n",
                  rp.cfg.validation.twin_speed_change, rp.cfg.validation.twin_step_factor,
                  OutcomeName(twin.verdict.outcome), OutcomeName(d.twin_truth));
    std::printf("  %s\n", same ? "the replay agrees with draws.csv"
                                : "the replay DIFFERS from draws.csv (the code or a data file changed since)");
    if (!a.out.empty())
      std::printf("  outputs: %s/{config.resolved.yaml (the shot), corners.csv, target.csv, "
                  "contacts.csv, verdict.json, stats.json, nodes.npz%s}\n",
                  a.out.c_str(), plotted ? ", shot.png" : "");
  }
  return !r.net.status.ok() || !same ? 3 : 0;
}

}  // namespace netcatch::apps
