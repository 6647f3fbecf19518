#include "netcatch/net/net_model.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "netcatch/net/fixed_step.h"
#include "netcatch/net/shot_cost.h"
#include "netcatch/net/split_damping.h"

namespace netcatch {

double NetModel::total_mass() const {
  double s = 0;
  for (double x : mass) s += x;
  return s;
}

namespace {
std::string Num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}

// The explicit step's floor (issue 13, fixed_step.h kMinExplicitStep): a fixed step below it, or
// an auto step (the stability limit, fixed_step.h) that parameters no net has push below it, is
// refused naming the keys that set it. fuzz_cli.py hung on net.first_natural_frequency 1e-9 (a step
// of 1.4e-17 s), net.corner_thread_length 1e-9 (1.1e-11 s), net.damping_ratio 50000 (1.2e-9 s).
//
// solver.damping split (split_damping.h) takes the undamped step whatever the damping, and pays for
// the damping in its stage instead: 2 s x repeats applications of C per step, each ~half a step's
// work (shot_cost.h kSplitStageApplicationCost), s <= 64 and repeats ~ zeta_max / 4,000 beyond
// zeta_max ~ 4,000 (CountSplitStages). The floor counts that work: a step of h with A applications
// costs 1 + 0.5 A steps, so it is refused when h / (1 + 0.5 A) < kMinExplicitStep, the same 1e8
// steps' work per simulated second. On the physical net (data/nets/default.yaml since 2026-12-25)
// net.first_natural_frequency 1e-9 left the step at 7.6e-5 s with 1.6e8 repeats (2.1e10
// applications per step), and net.corner_thread_length 1e-9 put the step at 1.03e-8 s, just above
// the floor, with 1,900 applications: fuzz_cli.py cases #4192 and #5904 hung (> 30 s for 0.01 s of
// flight). The physical default itself: h 7.6e-5 s, 6 applications, 4 steps' work per step.
void CheckExplicitStep(const NetShotConfig& c) {
  const bool fixed = c.solver.method == "explicit" || c.solver.method == "bullet";
  if (!fixed) return;
  const std::string floor = Num(kMinExplicitStep) + " s (" + Num(1 / kMinExplicitStep) +
                            " steps per simulated second)";
  // The keys that set the step or the stage's work (shot_cost.h ExplicitStepCause), the one changed
  // from its default first.
  auto cause_text = [&](bool split_stage, std::string* key, std::string* value) {
    const StepCause cause = ExplicitStepCause(c, split_stage);
    const auto& keys = cause.keys;
    std::string others;
    for (std::size_t i = 1; i < keys.size(); ++i) others += (i > 1 ? ", " : "") + keys[i].name + " = " + keys[i].value;
    *key = keys[0].name;
    *value = keys[0].value;
    return "(with " + others + ") " + cause.why;
  };
  if (!c.solver.fixed_step.is_auto) {
    if (!(c.solver.fixed_step.value >= kMinExplicitStep))
      throw ConfigError("solver.fixed_step", FormatValue(c.solver.fixed_step.value),
                        "must be >= the explicit step's floor " + floor + ", or auto (the stability limit)");
  } else {
    if (c.solver.method != "explicit") return;  // bullet's auto step is a constant 0.5 ms
    const NetModel m = BuildNetModel(c.net, c.gravity);
    const double h = AutoFixedStep(m, c.solver.explicit_scheme, UsesSplitDamping(c.solver));
    if (!(h >= kMinExplicitStep)) {
      std::string key, value;
      const std::string why = cause_text(false, &key, &value);
      throw ConfigError(key, value,
                        why + ", which puts the explicit step (the stability limit) at " + Num(h) +
                            " s, below its floor " + floor + ": no net has such values; change them, or use a CVODE "
                            "solver.method");
    }
  }
  if (!UsesSplitDamping(c.solver)) return;
  double h = 0;
  const SplitStageCount stage = SplitStageWork(c, &h);
  const double per_step = 1 + kSplitStageApplicationCost * stage.applications;  // plain steps' work
  const double h_equivalent = h / per_step;
  if (h_equivalent >= kMinExplicitStep) return;
  const std::string stage_text =
      "makes solver.damping split's stage apply the dashpot " + Num(stage.applications) + " times per step of " +
      Num(h) + " s (2 x " + std::to_string(stage.stages) + " Chebyshev stages x " + Num(stage.repeats) +
      " repeats, split_damping.h), the work of " + Num(per_step) + " steps: as costly as explicit steps of " +
      Num(h_equivalent) + " s, below the explicit step's floor " + floor;
  if (!c.solver.fixed_step.is_auto) {
    // A fixed step above the stability limit (where the shot is not stable anyway) is the fault
    // before the net's parameters: the stage's X = h lambda_max grows with it.
    const double h_auto = AutoFixedStep(BuildNetModel(c.net, c.gravity), c.solver.explicit_scheme, true);
    if (!(c.solver.fixed_step.value <= h_auto))
      throw ConfigError("solver.fixed_step", FormatValue(c.solver.fixed_step.value),
                        "is above the stability limit " + Num(h_auto) + " s and " + stage_text +
                            ": lower it (or auto), or use solver.damping force");
    // A short fixed step on a net whose auto step passes (e.g. the floor's own 1e-8 s, whose stage
    // adds 2 applications a step): the step is the fault, not the net.
    NetShotConfig a = c;
    a.solver.fixed_step = AutoDouble::Auto();
    double h_a = 0;
    const SplitStageCount at_auto = SplitStageWork(a, &h_a);
    if (h_a / (1 + kSplitStageApplicationCost * at_auto.applications) >= kMinExplicitStep)
      throw ConfigError("solver.fixed_step", FormatValue(c.solver.fixed_step.value),
                        "(the step of the split damping stage too) " + stage_text + ": raise it to about " +
                            Num(kMinExplicitStep * per_step) + " s or more, or auto (" + Num(h_a) + " s here)");
  }
  std::string key, value;
  const std::string why = cause_text(true, &key, &value);
  throw ConfigError(key, value,
                    why + ", which " + stage_text + ": no net has such values; change them, or use a CVODE "
                          "solver.method");
}
}  // namespace

void NetShotConfig::Validate() const {
  if (!(output.rate_hz * duration <= 1e7))
    throw ConfigError("output.rate_hz", FormatValue(output.rate_hz),
                      "gives more than 1e7 output rows for duration " + FormatValue(duration) + " s; lower it");
  // Size guard (issue 13): the run keeps every node's position at every output time in memory.
  // A mistyped size (net.nodes_per_side=1000, duration=1000) is refused here instead of running
  // out of memory after minutes.
  const double nodes = double(net.nodes_per_side) * net.nodes_per_side + 4;
  const double bytes = (std::floor(duration * output.rate_hz + 1e-9) + 2) * nodes * 3 * sizeof(double);
  constexpr double kMaxTrajectoryBytes = 4.0 * (1ull << 30);  // 4 GiB
  if (bytes > kMaxTrajectoryBytes) {
    const bool big_net = net.nodes_per_side > 100;
    char gb[32];
    std::snprintf(gb, sizeof gb, "%.1f", bytes / (1ull << 30));
    throw ConfigError(big_net ? "net.nodes_per_side" : "duration",
                      big_net ? std::to_string(net.nodes_per_side) : FormatValue(duration),
                      std::string("would keep ") + gb + " GiB of node positions in memory (" +
                          std::to_string(static_cast<long long>(nodes)) + " nodes x " +
                          std::to_string(static_cast<long long>(std::floor(duration * output.rate_hz)) + 1) +
                          " output rows at output.rate_hz " + FormatValue(output.rate_hz) +
                          "; the limit is 4 GiB): lower net.nodes_per_side, duration or output.rate_hz");
  }
  const double n = std::sqrt(launch.direction[0] * launch.direction[0] + launch.direction[1] * launch.direction[1] +
                             launch.direction[2] * launch.direction[2]);
  if (!(n > 1e-12)) throw ConfigError("launch.direction", FormatValue(launch.direction), "must not be the zero vector");
  CheckExplicitStep(*this);
  if (solver.method == "bullet" && net.drag_model == "paper" && net.drag_coefficient != 0)
    throw ConfigError("net.drag_model", "paper",
                      "cannot be represented by the Bullet backend (relative-velocity drag between nodes); "
                      "use drag_model air or none, or drag_coefficient 0, with solver.method bullet");
}

NetModel BuildNetModel(const NetParams& p, const Vec3d& gravity) {
  NetModel m;
  const int ns = p.nodes_per_side;
  m.ns = ns;
  m.num_knots = ns * ns;
  m.num_nodes = ns * ns + 4;
  m.grid_l0 = p.side_length / (ns - 1);
  m.thread_radius = p.thread_radius;
  m.corner_radius = p.corner_radius;
  const double area = std::numbers::pi * p.thread_radius * p.thread_radius;  // m^2
  m.omega_n1 = p.first_natural_frequency.is_auto
                   ? (std::numbers::pi / m.grid_l0) * std::sqrt(p.young_modulus / p.thread_density)
                   : p.first_natural_frequency.value;
  m.gravity = gravity;

  auto add_thread = [&](int i, int j, double rest) {
    m.ti.push_back(i);
    m.tj.push_back(j);
    m.l0.push_back(rest);
    const double k = p.young_modulus * area / rest;  // eq. (3): k_j = E pi r^2 / l0_j
    m.k.push_back(k);
    m.c.push_back(2.0 * p.damping_ratio * k / m.omega_n1);  // eq. (3): c_j = 2 xi k_j / omega_n1
    m.thread_mass.push_back(p.thread_density * area * rest);
  };
  for (int a = 0; a < ns; ++a)
    for (int b = 0; b < ns; ++b) {
      if (b + 1 < ns) add_thread(m.knot(a, b), m.knot(a, b + 1), m.grid_l0);
      if (a + 1 < ns) add_thread(m.knot(a, b), m.knot(a + 1, b), m.grid_l0);
    }
  m.num_grid_threads = m.num_threads();
  m.grid_corner = {m.knot(0, 0), m.knot(0, ns - 1), m.knot(ns - 1, ns - 1), m.knot(ns - 1, 0)};
  for (int c = 0; c < 4; ++c) {
    m.corner_node[c] = m.num_knots + c;
    add_thread(m.grid_corner[c], m.corner_node[c], p.corner_thread_length);
  }

  // eq. (1): half of every adjacent thread's mass, plus the knot or the corner mass.
  const double m_knot = p.knot_density * area * p.knot_length;
  m.mass.assign(m.num_nodes, 0.0);
  for (int n = 0; n < m.num_knots; ++n) m.mass[n] = m_knot;
  for (int c = 0; c < 4; ++c) m.mass[m.corner_node[c]] = p.corner_mass;
  for (int t = 0; t < m.num_threads(); ++t) {
    m.mass[m.ti[t]] += 0.5 * m.thread_mass[t];
    m.mass[m.tj[t]] += 0.5 * m.thread_mass[t];
  }
  m.inv_mass.resize(m.num_nodes);
  for (int n = 0; n < m.num_nodes; ++n) m.inv_mass[n] = 1.0 / m.mass[n];

  m.drag = p.drag_model == "air" ? DragModel::kAir : p.drag_model == "none" ? DragModel::kNone : DragModel::kPaper;
  m.drag_coefficient = p.drag_coefficient;
  m.air_density = p.air_density;
  m.wind = p.wind;
  m.corner_drag_factor =
      0.5 * p.air_density * p.corner_drag_coefficient * std::numbers::pi * p.corner_radius * p.corner_radius;
  return m;
}

namespace {
Vec3d Normalised(const Vec3d& v) {
  const double n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  return {v[0] / n, v[1] / n, v[2] / n};
}
Vec3d Cross(const Vec3d& a, const Vec3d& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
}  // namespace

std::vector<double> FoldedLaunchState(const NetModel& m, const NetParams& p, const LaunchParams& l) {
  const int N = m.num_nodes;
  const int ns = m.ns;
  std::vector<double> s(6 * N, 0.0);
  double* r = s.data();
  double* v = s.data() + 3 * N;
  const Vec3d axis = Normalised(l.direction);
  // u = normalise(up x axis), w = axis x u; up = z, or x when the axis is nearly vertical.
  const Vec3d up = std::fabs(axis[2]) > 0.99 ? Vec3d{1, 0, 0} : Vec3d{0, 0, 1};
  const Vec3d u = Normalised(Cross(up, axis));
  const Vec3d w = Cross(axis, u);
  const double half = 0.5 * l.fold_scale * p.side_length;
  auto spacing = [&](int idx) { return -half + 2.0 * half * idx / (ns - 1); };
  for (int a = 0; a < ns; ++a)
    for (int b = 0; b < ns; ++b) {
      const int n = m.knot(a, b);
      for (int d = 0; d < 3; ++d) {
        r[3 * n + d] = l.muzzle_position[d] + spacing(b) * u[d] + spacing(a) * w[d];
        v[3 * n + d] = l.speed * axis[d] + l.shooter_velocity[d];
      }
    }
  const double spread = l.spread_angle_deg * std::numbers::pi / 180.0;
  for (int c = 0; c < 4; ++c) {
    const int g = m.grid_corner[c];
    const int n = m.corner_node[c];
    Vec3d radial{};
    for (int d = 0; d < 3; ++d) radial[d] = r[3 * g + d] - l.muzzle_position[d];
    radial = Normalised(radial);
    for (int d = 0; d < 3; ++d) {
      r[3 * n + d] = r[3 * g + d] + l.fold_scale * p.corner_thread_length * radial[d];
      v[3 * n + d] = l.corner_speed * (std::cos(spread) * axis[d] + std::sin(spread) * radial[d]) + l.shooter_velocity[d];
    }
  }
  return s;
}

std::vector<double> LaunchState(const NetModel& m, const NetParams& p, const LaunchParams& l) {
  std::vector<double> s = FoldedLaunchState(m, p, l);
  if (l.model == "folded") return s;
  const int N = m.num_nodes;
  double* r = s.data();
  double* v = s.data() + 3 * N;
  if (l.model == "packed") {
    // Canister pay-out (net_model.h): the knots rest in the canister, i.e. move with the shooter;
    // only the corner masses are fired. The chain pay-out is left to the dynamics (every thread slack).
    for (int n = 0; n < m.num_knots; ++n)
      for (int d = 0; d < 3; ++d) v[3 * n + d] = l.shooter_velocity[d];
    return s;
  }
  if (l.model != "accordion") throw ConfigError("launch.model", l.model, "one of folded, accordion, packed");
  // Self-similar opening of the pleats (net_model.h): v_i += V_t q_i / |q_c|, q_i the knot's offset
  // from the muzzle in the muzzle plane (the folded grid lies in that plane, centred on the axis).
  const double spread = l.spread_angle_deg * std::numbers::pi / 180.0;
  const double v_t = l.corner_speed * std::sin(spread);
  const double q_corner = l.fold_scale * p.side_length / std::sqrt(2.0);
  for (int n = 0; n < m.num_knots; ++n)
    for (int d = 0; d < 3; ++d) v[3 * n + d] += v_t * (r[3 * n + d] - l.muzzle_position[d]) / q_corner;
  return s;
}

double MaxAngularFrequencyBound(const NetModel& m, int* fastest_node) {
  std::vector<double> ksum(m.num_nodes, 0.0);
  for (int t = 0; t < m.num_threads(); ++t) {
    ksum[m.ti[t]] += m.k[t];
    ksum[m.tj[t]] += m.k[t];
  }
  double lam = 0;
  int arg = 0;
  for (int n = 0; n < m.num_nodes; ++n)
    if (2.0 * ksum[n] * m.inv_mass[n] > lam) {
      lam = 2.0 * ksum[n] * m.inv_mass[n];
      arg = n;
    }
  if (fastest_node) *fastest_node = arg;
  return std::sqrt(lam);
}

}  // namespace netcatch
