// The explicit net shot's cost estimate and the --quiet size limit (shot_cost.h).
#include "netcatch/net/shot_cost.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "netcatch/core/config.h"
#include "netcatch/net/fixed_step.h"
#include "netcatch/net/net_model.h"
#include "netcatch/net/split_damping.h"

namespace netcatch {

namespace {

// Steps DriveFixedSteps takes over `duration`: per output interval, equal substeps of at most h.
double FixedSteps(double duration, double rate_hz, double h, double* h_used) {
  const double interval = 1.0 / rate_hz;
  const double per = std::ceil(interval / h * (1 - 1e-12));
  *h_used = interval / per;
  return std::floor(duration * rate_hz + 1e-9) * per;
}

std::string Num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}

}  // namespace

StepCause ExplicitStepCause(const NetShotConfig& c, bool split_stage) {
  const NetModel m = BuildNetModel(c.net, c.gravity);
  int node = 0;
  const double w = MaxAngularFrequencyBound(m, &node);
  // The split damping stage (split_damping.h) does not bound the step: the stiffness alone does.
  // Its work per step (split_stage) grows with zeta = beta w / 2: damping and stiffness both.
  const double beta = UsesSplitDamping(c.solver) && !split_stage ? 0.0 : RayleighStiffnessFactor(m);
  const NetParams d;
  const NetParams& p = c.net;
  auto num = [](double v) { return FormatValue(v); };
  StepCause s;
  const double zeta = 0.5 * beta * w;
  // (a 1e-9 m corner thread over-damps its mode through w alone)
  const NetModel md = BuildNetModel(d, c.gravity);
  const double w_default = MaxAngularFrequencyBound(md), beta_default = RayleighStiffnessFactor(md);
  if (beta / beta_default > w / w_default) {
    s.keys = {{"net.damping_ratio", num(p.damping_ratio), num(d.damping_ratio)},
              {"net.first_natural_frequency",
               p.first_natural_frequency.is_auto ? "auto (" + Num(m.omega_n1) + " rad/s)"
                                                 : num(p.first_natural_frequency.value),
               "auto (" + Num(m.omega_n1) + " rad/s)"}};
    s.why = "damps the net's fastest mode (" + Num(w) + " rad/s) at " + Num(zeta) +
            " times critical (eq. (3): zeta = net.damping_ratio x omega / net.first_natural_frequency)";
  } else {
    int stiffest = -1;
    for (int t = 0; t < m.num_threads(); ++t)
      if ((m.ti[t] == node || m.tj[t] == node) && (stiffest < 0 || m.k[t] > m.k[stiffest])) stiffest = t;
    const bool corner = stiffest >= m.num_grid_threads;
    if (corner)
      s.keys = {{"net.corner_thread_length", num(p.corner_thread_length), num(d.corner_thread_length)},
                {"net.corner_mass", num(p.corner_mass), num(d.corner_mass)}};
    else
      s.keys = {{"net.side_length", num(p.side_length), num(d.side_length)},
                {"net.nodes_per_side", std::to_string(p.nodes_per_side), std::to_string(d.nodes_per_side)},
                {"net.knot_density", num(p.knot_density), num(d.knot_density)},
                {"net.knot_length", num(p.knot_length), num(d.knot_length)}};
    s.keys.push_back({"net.young_modulus", num(p.young_modulus), num(d.young_modulus)});
    s.keys.push_back({"net.thread_radius", num(p.thread_radius), num(d.thread_radius)});
    s.keys.push_back({"net.thread_density", num(p.thread_density), num(d.thread_density)});
    s.why = std::string("makes the stiffest thread (") + (corner ? "a corner thread" : "a grid thread") +
            ", k = E pi r^2 / l0 of eq. (3), on its node's mass of " + Num(m.mass[node]) + " kg) oscillate at " +
            Num(w) + " rad/s";
  }
  std::stable_partition(s.keys.begin(), s.keys.end(),
                        [](const StepKey& k) { return k.value != k.default_value; });
  // Both damping keys changed (a named net sets both, e.g. the default net's 0.025 at 80 rad/s): the
  // one further from its default (by the factor it puts on beta = 2 xi / omega_n1) first.
  if (s.keys.size() == 2 && s.keys[0].name == "net.damping_ratio" && s.keys[1].value != s.keys[1].default_value) {
    const double xi_factor = std::fabs(std::log(p.damping_ratio / d.damping_ratio));
    const double omega_factor = std::fabs(std::log(md.omega_n1 / m.omega_n1));
    if (omega_factor > xi_factor) std::swap(s.keys[0], s.keys[1]);
  }
  return s;
}

SplitStageCount SplitStageWork(const NetShotConfig& cfg, double* h) {
  const NetModel m = BuildNetModel(cfg.net, cfg.gravity);
  const double h_max = cfg.solver.fixed_step.is_auto
                           ? AutoFixedStep(m, cfg.solver.explicit_scheme, UsesSplitDamping(cfg.solver))
                           : cfg.solver.fixed_step.value;
  double h_used = h_max;
  FixedSteps(cfg.duration, cfg.output.rate_hz, h_max, &h_used);
  if (h) *h = h_used;
  if (!UsesSplitDamping(cfg.solver)) return {};
  return CountSplitStages(h_used, SplitDampingLambdaMax(m));
}

ShotCost EstimateShotCost(const NetShotConfig& cfg) {
  ShotCost c;
  if (cfg.solver.method != "explicit") return c;
  const NetModel m = BuildNetModel(cfg.net, cfg.gravity);
  const double h_max = cfg.solver.fixed_step.is_auto
                           ? AutoFixedStep(m, cfg.solver.explicit_scheme, UsesSplitDamping(cfg.solver))
                           : cfg.solver.fixed_step.value;
  c.predictable = true;
  c.nodes = m.num_nodes;
  c.steps = FixedSteps(cfg.duration, cfg.output.rate_hz, h_max, &c.step);
  const double node_step = (m.num_nodes > 100000 ? 24e-9 : 11e-9) * (cfg.solver.explicit_scheme == "rk4" ? 4 : 1);
  // The split damping stage's applications of C, each ~kSplitStageApplicationCost of a step.
  if (UsesSplitDamping(cfg.solver)) c.stage_applications = CountSplitStages(c.step, SplitDampingLambdaMax(m)).applications;
  const double stage_factor = 1 + kSplitStageApplicationCost * c.stage_applications;
  c.cpu_seconds = m.num_nodes * c.steps * node_step * stage_factor;
  char what[200];
  if (c.stage_applications > 0)
    std::snprintf(what, sizeof what, "shot: %d nodes x %.3g steps of %.3g s, each with %.3g applications of the split damping stage",
                  m.num_nodes, c.steps, c.step, c.stage_applications);
  else
    std::snprintf(what, sizeof what, "shot: %d nodes x %.3g steps of %.3g s", m.num_nodes, c.steps, c.step);
  c.what = what;
  // The largest factor against the default shot.
  const NetShotConfig d;
  const NetModel md = BuildNetModel(d.net, d.gravity);
  const double h_default = AutoFixedStep(md, d.solver.explicit_scheme);
  const double r_duration = cfg.duration / d.duration, r_nodes = double(m.num_nodes) / md.num_nodes,
               r_step = h_default / h_max, r_output = h_max / c.step;
  c.factor = "duration";
  c.value = FormatValue(cfg.duration);
  double r = r_duration;
  if (r_nodes > r) {
    r = r_nodes;
    c.factor = "net.nodes_per_side";
    c.value = std::to_string(cfg.net.nodes_per_side);
  }
  if (r_step > r) {
    r = r_step;
    c.factor = cfg.solver.fixed_step.is_auto ? "net" : "solver.fixed_step";
    c.value = FormatValue(h_max);
  }
  if (r_output > r) {
    r = r_output;
    c.factor = "output.rate_hz";
    c.value = FormatValue(cfg.output.rate_hz);
  }
  if (stage_factor > r) {
    c.factor = "solver.damping";
    c.value = cfg.solver.damping;
  }
  return c;
}

void CheckQuietShotCost(const NetShotConfig& cfg, const ShotCostKeys& keys) {
  if (cfg.solver.timeout > 0) return;
  const ShotCost c = EstimateShotCost(cfg);
  if (!c.predictable || !(c.cpu_seconds > kQuietShotLimit)) return;
  std::string key = c.factor, value = c.value, what = c.what;
  if (c.factor == "duration") {
    key = keys.duration;
  } else if (c.factor == "output.rate_hz") {
    key = keys.output_rate;
  } else if (!keys.net.empty()) {
    key = keys.net;
    what += " (its " + c.factor + " = " + c.value + ")";
    value = keys.net_value;
  } else if (c.factor == "net" || c.factor == "solver.damping") {
    // The auto step: named by the key that sets its stability limit, as the step's floor does; the
    // split stage's work: by the key that sets its damping ratio zeta (damping or stiffness).
    const bool stage = c.factor == "solver.damping";
    const StepCause cause = ExplicitStepCause(cfg, stage);
    key = cause.keys[0].name;
    value = cause.keys[0].value;
    what += stage ? " (the split damping stage's work: " + key + " " + cause.why + ")"
                  : " (the auto step, the stability limit: " + key + " " + cause.why + ")";
  }
  char cost[300];
  std::snprintf(cost, sizeof cost,
                ": about %.0f s of CPU, above the --quiet limit of %.0f s (the default shot, 1 s in air, takes ~0.25 s); lower it, "
                "or set solver.timeout (a wall limit) or drop --quiet (the estimate and progress are shown) to run it",
                c.cpu_seconds, kQuietShotLimit);
  throw ConfigError(key, value, "makes a large " + what + cost);
}

}  // namespace netcatch
