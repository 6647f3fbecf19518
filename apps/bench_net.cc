// `netcatch bench net`: what the full net costs. Figures are printed (and written as JSON with
// --json); nothing here is asserted — speed goals are shown, not tested.
//
//  1. RHS and Jacobian microseconds per call (median of repeated batches) on a mid-flight state.
//  2. Wall time for 1.0 s of the shot with each integrator, and its corner error against a
//     reference (RK4 at a quarter of its stability step), over the opening window t <= 0.25 s and
//     over the whole flight. The net's motion after opening is chaotic (threads snapping taut):
//     the bench also prints the predictability floor, the corner distance between the reference
//     and the same run with the launch speed changed by 1e-9 relative, and the reference's own
//     convergence (RK4 at half its step). Accuracy claims below the floor mean nothing.
//  3. Growth of wall time with Ns = 10, 19, 30, 45 for the fastest explicit method and the default.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>

#include <nlohmann/json.hpp>

#include "cli_util.h"
#include "commands.h"
#include "netcatch/core/config.h"
#include "netcatch/core/output.h"
#include "netcatch/net/fixed_step.h"
#include "netcatch/net/net_dynamics.h"
#include "netcatch/net/net_shot.h"

namespace netcatch::apps {
namespace {

using Clock = std::chrono::steady_clock;

struct MethodCase {
  std::string label;
  std::vector<std::string> sets;
};

std::string g_scenario = "net_default";

NetShotConfig DefaultShot(const std::vector<std::string>& sets) {
  const std::string path = g_scenario.find('/') != std::string::npos ? g_scenario
                                                                     : DataDir() + "/scenarios/" + g_scenario + ".yaml";
  std::vector<std::string> s = {"output.nodes=false"};
  s.insert(s.end(), sets.begin(), sets.end());
  return LoadConfig<NetShotConfig>(path, s);
}

}  // namespace

int RunBenchNet(const BenchNetArgs& a) {
  if (!a.json.empty() && !CheckOutFile("bench net", "--json", a.json)) return 2;
  nlohmann::json out;
  g_scenario = a.scenario;
  std::printf("scenario: %s\n", a.scenario.c_str());
  out["scenario"] = a.scenario;
  const double duration = a.quick ? 0.1 : 1.0;
  const std::string dur = "duration=" + FormatValue(duration);

  // 1. RHS / Jacobian cost on a mid-flight state (t = 0.2 s: the net open, threads taut and slack).
  {
    NetShotConfig cfg = DefaultShot({"duration=0.2", "solver.method=explicit"});
    NetShotResult r = SimulateNet(cfg);
    NetDynamics dyn(r.model);
    const int N = r.model.num_nodes;
    std::vector<double> y(6 * N), ydot(6 * N), jac(dyn.JacobianNnz());
    // Positions from the run; velocities by finite difference of the last two outputs.
    const std::size_t k = r.trajectory.t.size() - 1;
    const double dt = r.trajectory.t[k] - r.trajectory.t[k - 1];
    for (int i = 0; i < 3 * N; ++i) {
      y[i] = r.trajectory.at(k)[i];
      y[3 * N + i] = (r.trajectory.at(k)[i] - r.trajectory.at(k - 1)[i]) / dt;
    }
    int taut = 0;
    for (int t = 0; t < r.model.num_threads(); ++t) {
      const int i = r.model.ti[t], j = r.model.tj[t];
      double l2 = 0;
      for (int d = 0; d < 3; ++d) l2 += (y[3 * j + d] - y[3 * i + d]) * (y[3 * j + d] - y[3 * i + d]);
      taut += l2 > r.model.l0[t] * r.model.l0[t];
    }
    const int reps = a.quick ? 200 : 2000;
    std::vector<double> rhs_us, jac_us;
    for (int batch = 0; batch < 15; ++batch) {
      auto t0 = Clock::now();
      for (int q = 0; q < reps; ++q) dyn.Rhs(0, y.data(), ydot.data());
      rhs_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count() / reps);
      t0 = Clock::now();
      for (int q = 0; q < reps / 10; ++q) dyn.JacobianValues(0, y.data(), jac.data());
      jac_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count() / (reps / 10));
    }
    out["rhs_us"] = Median(rhs_us);
    out["jacobian_us"] = Median(jac_us);
    out["jacobian_nnz"] = dyn.JacobianNnz();
    out["taut_threads_at_0.2s"] = taut;
    std::printf("RHS      %8.2f us/call (median of 15 x %d; %d nodes, %d threads, %d taut at t = 0.2 s)\n",
                Median(rhs_us), reps, N, r.model.num_threads(), taut);
    std::printf("Jacobian %8.2f us/call (nnz %lld)\n", Median(jac_us), static_cast<long long>(dyn.JacobianNnz()));
  }

  // 2. Integrators on the default shot against a converged reference.
  const NetModel model0 = BuildNetModel(DefaultShot({}).net, DefaultShot({}).gravity);
  const double h_se = AutoFixedStep(model0, "symplectic-euler");
  const double h_rk = AutoFixedStep(model0, "rk4");
  std::printf("\nreference: RK4 at h = %.3g s (1/4 of its stability bound), checked against h/2\n", h_rk / 4);
  NetShotResult ref = SimulateNet(DefaultShot({dur, "solver.method=explicit", "solver.explicit_scheme=rk4",
                                               "solver.fixed_step=" + FormatValue(h_rk / 4)}));
  NetShotResult ref2 = SimulateNet(DefaultShot({dur, "solver.method=explicit", "solver.explicit_scheme=rk4",
                                                "solver.fixed_step=" + FormatValue(h_rk / 8)}));
  const NetShotConfig base = DefaultShot({});
  NetShotResult pert = SimulateNet(DefaultShot({dur, "solver.method=explicit", "solver.explicit_scheme=rk4",
                                                "solver.fixed_step=" + FormatValue(h_rk / 4),
                                                "launch.speed=" + FormatValue(base.launch.speed * (1 + 1e-9))}));
  const double window = std::min(0.25, duration);
  const double conv_w = MaxCornerDistance(ref, ref2, window), conv_all = MaxCornerDistance(ref, ref2);
  const double floor_w = MaxCornerDistance(ref, pert, window), floor_all = MaxCornerDistance(ref, pert);
  out["reference"] = {{"method", "explicit-rk4"}, {"h", h_rk / 4}, {"wall_s", ref.wall_seconds},
                      {"window_s", window},
                      {"convergence_window_m", conv_w}, {"convergence_all_m", conv_all},
                      {"predictability_floor_window_m", floor_w}, {"predictability_floor_all_m", floor_all}};
  std::printf("reference vs RK4 at h/2:         %6.2f mm (t <= %.2f s)  %6.2f mm (whole flight)\n", conv_w * 1e3,
              window, conv_all * 1e3);
  std::printf("predictability floor (dv0 1e-9): %6.2f mm (t <= %.2f s)  %6.2f mm (whole flight)\n\n", floor_w * 1e3,
              window, floor_all * 1e3);

  const std::vector<MethodCase> cases = {
      {"explicit-se@1.0", {"solver.method=explicit", "solver.fixed_step=" + FormatValue(h_se)}},
      {"explicit-se@0.8", {"solver.method=explicit", "solver.fixed_step=" + FormatValue(0.8 * h_se)}},
      {"explicit-se@1.3", {"solver.method=explicit", "solver.fixed_step=" + FormatValue(1.3 * h_se)}},
      {"explicit-rk4@1.0", {"solver.method=explicit", "solver.explicit_scheme=rk4", "solver.fixed_step=" + FormatValue(h_rk)}},
      {"adams@1e-3", {"solver.method=adams", "solver.rtol=1e-3", "solver.atol=1e-6"}},
      {"adams@1e-4", {"solver.method=adams", "solver.rtol=1e-4", "solver.atol=1e-7"}},
      {"adams@1e-3,v1e-3", {"solver.method=adams", "solver.rtol=1e-3", "solver.atol=1e-6", "solver.atol_velocity=1e-3"}},
      {"adams@1e-3,v3e-4", {"solver.method=adams", "solver.rtol=1e-3", "solver.atol=1e-6", "solver.atol_velocity=3e-4"}},
      {"bdf-klu@1e-4", {"solver.method=bdf-klu", "solver.rtol=1e-4", "solver.atol=1e-7"}},
      {"bdf-klu@1e-6", {"solver.method=bdf-klu"}},
      {"bdf-klu@1e-3,v1e-3", {"solver.method=bdf-klu", "solver.rtol=1e-3", "solver.atol=1e-6", "solver.atol_velocity=1e-3"}},
      {"bdf-spgmr@1e-3", {"solver.method=bdf-spgmr", "solver.rtol=1e-3", "solver.atol=1e-6"}},
      {"bdf-spgmr-bj@1e-3", {"solver.method=bdf-spgmr", "solver.rtol=1e-3", "solver.atol=1e-6", "solver.preconditioner=block-jacobi"}},
      {"bdf-dense@1e-4", {"solver.method=bdf-dense", "solver.rtol=1e-4", "solver.atol=1e-7"}},
      {"bullet@1ms", {"solver.method=bullet", "solver.fixed_step=1e-3"}},
      {"bullet@0.5ms", {"solver.method=bullet", "solver.fixed_step=5e-4"}},
  };
  std::printf("%-20s %9s %8s %8s %6s %11s %11s  %s\n", "method", "wall_s", "steps", "rhs", "jac", "err_win_mm",
              "err_all_mm", "status");
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& c : cases) {
    if (!a.only.empty() && std::find(a.only.begin(), a.only.end(), c.label) == a.only.end()) continue;
    std::vector<std::string> sets = c.sets;
    sets.push_back(dur);
    sets.push_back("solver.timeout=" + FormatValue(a.timeout));
    NetShotResult r = SimulateNet(DefaultShot(sets));
    const double err = MaxCornerDistance(r, ref), err_w = MaxCornerDistance(r, ref, window);
    std::printf("%-20s %9.3f %8ld %8ld %6ld %11.2f %11.2f  %s%s\n", c.label.c_str(), r.wall_seconds, r.stats.steps,
                r.stats.rhs_evals, r.stats.jac_evals, err_w * 1e3, err * 1e3, r.status.name().c_str(),
                r.status.ok() ? "" : (" at t=" + std::to_string(r.status.t_reached)).c_str());
    std::fflush(stdout);
    rows.push_back({{"label", c.label}, {"wall_s", r.wall_seconds}, {"corner_err_window_m", err_w},
                    {"corner_err_m", err}, {"status", r.status.name()},
                    {"t_reached", r.status.t_reached}, {"stats", r.stats.ToJson()}});
  }
  out["integrators"] = rows;

  // 3. Growth with Ns.
  std::printf("\n%-6s %6s %14s %14s\n", "Ns", "N", "se@1.0 wall_s", "steps");
  nlohmann::json scale = nlohmann::json::array();
  for (int ns : {10, 19, 30, 45}) {
    NetShotConfig cfg = DefaultShot({dur, "solver.method=explicit", "net.nodes_per_side=" + std::to_string(ns)});
    NetShotResult r = SimulateNet(cfg);
    std::printf("%-6d %6d %14.3f %14ld  %s\n", ns, r.model.num_nodes, r.wall_seconds, r.stats.steps, r.status.name().c_str());
    scale.push_back({{"ns", ns}, {"nodes", r.model.num_nodes}, {"method", "explicit-se@1.0"}, {"wall_s", r.wall_seconds},
                     {"steps", r.stats.steps}});
  }
  out["scaling"] = scale;
  out["duration_s"] = duration;
  if (!a.json.empty() &&
      !WriteOutFile("bench net", "--json", a.json, [&](const std::string& path) { WriteJson(path, out); }))
    return 2;
  return 0;
}

}  // namespace netcatch::apps
