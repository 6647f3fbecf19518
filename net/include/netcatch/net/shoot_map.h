// netcatch/net/shoot_map.h — capture maps (issue 14, D1): where a net shot catches a target.
//
// At each range R of the grid (m along the gun axis) the net centre's free flight (aim.h) gives the
// aim point c(R), reached at t_R. A target is placed at every point c(R) + offset y_S + height z_S
// of the grid in the plane normal to the axis through c(R) (y_S left, z_S up for a level gun: the
// shooter frame of envelope.h) at the time t_R: a target moving with the config's target.velocity /
// acceleration starts at TargetStartFor(...), so it is there when the net's centre arrives. Every
// shot ends at its verdict (capture.stop_at_verdict forced true; a miss runs the whole duration).
//
// Perturbed twins (`perturb` K > 0): each grid point is shot K more times, twin k with the target
// moved by a uniform random point of the disc of radius `jitter` in the normal plane and the launch
// speeds (knots and corners) scaled by 1 + 1e-6 n, n standard normal, both from the seeded stream
// "shoot_map/<range>/<offset>/<height>/<k>" of the run seed (so a cell's twins do not depend on
// the grid around it, the number of jobs or the order shots finish in). The capture probability of
// a point is its captured share over the shot and its K twins; a point whose shots disagree is a
// boundary point ("flips").
//
// A point counts as captured when its capture probability is at least 0.5 (without twins: the
// shot captured). Distances are from the aim point in the normal plane, hypot(offset, height). The
// captured radius at a range is the distance of the farthest captured point that is nearer than
// every point that is not captured: every grid point within it is captured, and the nearest point
// that is not lies between it and the next grid ring (nearest_uncaptured). 0 when the grid point
// nearest the aim point is not captured; when every point is captured, flagged as a lower bound.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "netcatch/net/aim.h"
#include "netcatch/net/shoot.h"

namespace netcatch {

/// One axis of the grid: n evenly spaced values lo..hi (n = 1: lo alone, hi == lo).
struct GridAxis {
  double lo = 0, hi = 0;
  int n = 1;
  std::vector<double> Values() const;
};

/// Parses "LO:HI:N" (N >= 1 points, LO <= HI; N = 1 needs LO == HI) or a single number "V".
/// Throws ConfigError naming `flag` (e.g. "--range") with the text and what was expected;
/// `positive`: every value must be > 0.
GridAxis ParseGridAxis(const std::string& flag, const std::string& text, bool positive = false);

struct MapParams {
  GridAxis range;                 // m, along the gun axis (each > 0, within the net centre's reach)
  GridAxis offset;                // m, along y_S from the aim point
  GridAxis height{0, 0, 1};       // m, along z_S from the aim point
  int perturb = 0;                // K twins per point
  double jitter = 0.01;           // m, radius of the twins' target displacement disc
  int jobs = 1;                   // threads
  std::string flag_prefix = "--"; // errors name "<prefix>range" etc. (the CLI's flags; Python: "")
};

/// One grid point.
struct MapCell {
  double range = 0, offset = 0, height = 0;  // m
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();   // m, world: target centre when the net's centre arrives
  Eigen::Vector3d p0_W = Eigen::Vector3d::Zero();  // m, world: target.position (at launch)
  double t_arrival = 0;           // s, the net centre's arrival at the range
  CaptureVerdict verdict;         // of the shot itself (not a twin)
  std::string status;             // the shot's run status (complete | ...)
  double max_penetration = 0;     // m, the shot's deepest contact (ShotResult::max_penetration)
  long pierced_queries = 0;       // its contact queries where a thread's axis reached the target's surface
  int twins = 0, twins_captured = 0;
  double capture_probability = 0; // captured share of the shot and its twins
  bool flips() const { return twins > 0 && twins_captured != (verdict.captured() ? twins : 0); }
  bool counts_captured() const { return capture_probability >= 0.5; }
};

/// The summary of one range.
struct MapRange {
  double range = 0;               // m
  CentreAtRange aim;              // the aim point (net centre at the range)
  int cells = 0, captured = 0, grazed = 0, missed = 0, flips = 0;
  double captured_radius = 0;     // m (see the header comment)
  bool radius_is_lower_bound = false;  // every point captured
  bool any_within = false;        // the point nearest the aim point is captured
  double nearest_uncaptured = -1; // m, distance of the nearest point not captured (-1: none)
  double farthest_captured = -1;  // m, distance of the farthest captured point (-1: none)
};

struct MapResult {
  std::vector<MapCell> cells;     // range-major, then offset, then height
  std::vector<MapRange> ranges;
  CentrePath path;                // the free flight's centre path
  double reach = 0;               // m
  long shots = 0;                 // shots run (points x (1 + K))
  double wall_seconds = 0;        // the whole map
  double free_flight_seconds = 0; // the free flight (wall)
  double shot_cpu_seconds = 0;    // summed wall time of every shot (the jobs' work)
  double cpu_seconds = 0;         // process CPU time of the whole map (every thread; std::clock)
  double free_flight_cpu_seconds = 0;  // process CPU time of the free flight alone
};

/// Checks the grid against the net's reach (exit-2 errors, named by flag: "--range" beyond the
/// reach or not > 0) and runs the map. Throws ConfigError for bad input before any shot is run.
MapResult ShootMap(const ShootConfig& cfg, const TriangleMesh& mesh, const MapParams& p,
                   const ProgressFn& progress = {});

/// Writes config.resolved.yaml, map.csv (one row per point), ranges.csv (one row per range),
/// map.json (the grid, its frame, the ranges' summaries) and timing.json (wall-clock figures: the
/// only file that differs between two runs of the same map) into dir.
void WriteShootMap(const std::string& dir, const ShootConfig& cfg, const std::string& resolved_yaml,
                   const MapParams& p, const MapResult& r);

/// The columns of map.csv and ranges.csv, in order (documented in README "Capture maps").
const std::vector<std::string>& MapColumns();
const std::vector<std::string>& MapRangeColumns();

}  // namespace netcatch
