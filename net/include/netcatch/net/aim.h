// netcatch/net/aim.h — where a shot's net goes, for aiming (issue 14, D2): the path of the net's
// centre along the gun axis, its time of arrival and its offset from the axis at each range, and
// the target position that puts a target on that path at a chosen range (`netcatch shoot --aim R`,
// the capture maps of `netcatch shoot map`).
//
// The net's centre is the centre of mass of the knot grid (the netting, eq. (1) masses; the four
// corner masses excluded): after the folded launch the netting stays bunched round it while the
// corner masses spread the edges, so it is the point a target must be at to be wrapped (README
// "What the net does"). Range is the distance along the gun axis from the muzzle,
// (p - launch.muzzle_position) . axis. Offsets are in the shooter frame S of envelope.h: y_S =
// normalise(up x axis) (left of the axis), z_S = axis x y_S (up, for a level gun); the drop is -z_S.
// Without drag the netting's centre is close to ballistic (the whole net's centre of mass is exactly
// ballistic): the drop at range R is about g R^2 / (2 v^2) for a level shot at speed v.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "netcatch/net/net_config.h"
#include "netcatch/net/net_shot.h"

namespace netcatch {

/// The net centre's path over a shot's output times.
struct CentrePath {
  std::vector<double> t;               // s, output times
  std::vector<Eigen::Vector3d> p_W;    // m, world: the knot grid's centre of mass
  std::vector<double> range;           // m, along the gun axis from the muzzle
  double reach = 0;                    // m, the largest range over the window
  double reach_time = 0;               // s, when it is reached
};

/// The path of a shot (free flight or not: the path is what the trajectory holds).
CentrePath NetCentrePath(const NetShotResult& shot, const LaunchParams& launch);

/// Where the centre is when it first reaches a range.
struct CentreAtRange {
  bool reached = false;            // false: the range is beyond the reach (or <= the start's)
  double range = 0;                // m
  double t = 0;                    // s, time of arrival (linear between output times)
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();  // m, world
  Eigen::Vector3d p_S = Eigen::Vector3d::Zero();  // m, shooter frame (x_S = range)
  double lateral() const { return p_S.y(); }      // m, y_S
  double drop() const { return -p_S.z(); }        // m, below the axis along -z_S
};

/// The centre at its first arrival at `range` (m), interpolated linearly between output times.
CentreAtRange CentrePathAt(const CentrePath& path, const LaunchParams& launch, double range);

/// The initial position (world, m) of a target moving with constant velocity v and acceleration a
/// (world; the kinematic path of shoot.h) that is at p_W at time t: p_W - v t - a t^2 / 2.
Eigen::Vector3d TargetStartFor(const Eigen::Vector3d& p_W, double t, const Eigen::Vector3d& v,
                               const Eigen::Vector3d& a);

}  // namespace netcatch
