// netcatch/net/net_shot.h — one free-flight net shot: build the model, launch it, integrate with the
// chosen method (CVODE BDF+KLU / BDF+dense / BDF+SPGMR / Adams, a fixed-step explicit scheme, or
// the Bullet soft-body peer), record every node at the output times, and end with a RunStatus.
// A failure keeps the partial trajectory.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "netcatch/core/cvode_integrator.h"
#include "netcatch/core/status.h"
#include "netcatch/net/net_config.h"
#include "netcatch/net/net_model.h"

namespace netcatch {

/// Node positions at the output times.
struct NetTrajectory {
  int num_nodes = 0;
  std::vector<double> t;          // s, output times (t = 0 first)
  std::vector<double> positions;  // m, world, [t.size()][num_nodes][3]
  const double* at(std::size_t k) const { return positions.data() + k * 3 * num_nodes; }
  void Append(double time, const double* r) {
    t.push_back(time);
    positions.insert(positions.end(), r, r + 3 * num_nodes);
  }
};

/// Integrator statistics. CVODE fields are 0 where a method has no such thing.
struct SolverStats {
  std::string method;
  CvodeStats cvode;
  long steps = 0;      // time steps taken
  long rhs_evals = 0;  // right-hand-side evaluations (incl. difference quotients)
  long jac_evals = 0;
  double fixed_step = 0;  // s, explicit / bullet
  nlohmann::json ToJson() const;
};

struct NetShotResult {
  NetModel model;
  NetTrajectory trajectory;
  SolverStats stats;
  RunStatus status;
  double wall_seconds = 0;  // integration only
};

/// CVODE options from the solver keys for a state whose first n_net entries are the net's [r; v]
/// (atol_velocity applies to the net's velocities; any further entries, e.g. a target's, get atol).
CvodeOptions NetCvodeOptions(const SolverParams& s, std::int64_t n_net, std::int64_t n_total);

/// Output times 0, 1/rate, ..., up to duration (duration itself included).
std::vector<double> OutputTimes(double duration, double rate_hz);

/// Called after each output time with the fraction done; return false to stop (status timeout).
using ProgressFn = std::function<bool(double fraction)>;

/// Sampling callback of DriveCvode: output k (>= 1) at time t (s) with CVODE's state y there;
/// return false to stop the run (status timeout; the caller writes the message).
using CvodeSampler = std::function<bool(std::size_t k, double t, const double* y)>;

/// The one CVODE advance-and-record loop (free flight and shots at a target): from times.front()
/// (already recorded by the caller) advances `cv` to each later output time and hands the state
/// to `sample`. Stops at the first CVODE failure (status integrator_failure with CVODE's flag and
/// message), at a blown-up state (any of its n entries non-finite or beyond state_bound.h's 1e6 m or m/s; non_finite, saying when) or when `sample` returns false
/// (timeout). status.t_reached is the time CVODE reached.
RunStatus DriveCvode(CvodeIntegrator& cv, std::int64_t n, const std::vector<double>& times,
                     const CvodeSampler& sample);

/// Runs the shot. Never throws for run failures (they become the status); throws ConfigError for
/// combinations the chosen method cannot represent.
NetShotResult SimulateNet(const NetShotConfig& cfg, const ProgressFn& progress = {});

/// Same, from an explicit initial state s0 = [r; v] (6N) of the configured net.
NetShotResult SimulateNetFrom(const NetShotConfig& cfg, const std::vector<double>& s0,
                              const ProgressFn& progress = {});

/// Corner-mass positions at output k as 12 numbers (c0 xyz, ..., c3 xyz).
std::vector<double> CornerRow(const NetShotResult& r, std::size_t k);

/// Writes config.resolved.yaml, corners.csv, opening.csv (the opening metrics of opening.h, one
/// row per output time), nodes.npz (if cfg.output.nodes) and stats.json (with the opening summary
/// under "opening") into dir (created if needed). `extra` entries are added to stats.json.
void WriteNetShot(const std::string& dir, const NetShotConfig& cfg, const std::string& resolved_yaml,
                  const NetShotResult& r, const nlohmann::json& extra = nlohmann::json::object());

/// Largest corner distance (m) between two runs over their common output times t <= t_max.
double MaxCornerDistance(const NetShotResult& a, const NetShotResult& b, double t_max = 1e300);

}  // namespace netcatch
