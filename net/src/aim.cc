// The net centre's path along the gun axis (aim.h).
#include "netcatch/net/aim.h"

#include "netcatch/net/envelope.h"

namespace netcatch {

CentrePath NetCentrePath(const NetShotResult& shot, const LaunchParams& launch) {
  const NetModel& m = shot.model;
  const Eigen::Vector3d axis = ShooterFrame(launch).col(0);
  const Eigen::Vector3d o(launch.muzzle_position[0], launch.muzzle_position[1], launch.muzzle_position[2]);
  double grid_mass = 0;
  for (int i = 0; i < m.num_knots; ++i) grid_mass += m.mass[i];
  CentrePath path;
  const std::size_t T = shot.trajectory.t.size();
  path.t = shot.trajectory.t;
  path.p_W.reserve(T);
  path.range.reserve(T);
  for (std::size_t k = 0; k < T; ++k) {
    const double* r = shot.trajectory.at(k);
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int i = 0; i < m.num_knots; ++i) c += m.mass[i] * Eigen::Vector3d(r[3 * i], r[3 * i + 1], r[3 * i + 2]);
    c /= grid_mass;
    path.p_W.push_back(c);
    path.range.push_back((c - o).dot(axis));
    if (k == 0 || path.range.back() > path.reach) {
      path.reach = path.range.back();
      path.reach_time = path.t[k];
    }
  }
  return path;
}

CentreAtRange CentrePathAt(const CentrePath& path, const LaunchParams& launch, double range) {
  CentreAtRange c;
  c.range = range;
  for (std::size_t k = 1; k < path.t.size(); ++k) {
    const double r0 = path.range[k - 1], r1 = path.range[k];
    if (!(r0 < range && r1 >= range)) continue;
    const double f = (range - r0) / (r1 - r0);
    c.reached = true;
    c.t = path.t[k - 1] + f * (path.t[k] - path.t[k - 1]);
    c.p_W = path.p_W[k - 1] + f * (path.p_W[k] - path.p_W[k - 1]);
    const Eigen::Vector3d o(launch.muzzle_position[0], launch.muzzle_position[1], launch.muzzle_position[2]);
    c.p_S = ShooterFrame(launch).transpose() * (c.p_W - o);
    break;
  }
  return c;
}

Eigen::Vector3d TargetStartFor(const Eigen::Vector3d& p_W, double t, const Eigen::Vector3d& v,
                               const Eigen::Vector3d& a) {
  return p_W - v * t - 0.5 * a * t * t;
}

}  // namespace netcatch
