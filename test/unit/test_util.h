// Shared helpers of the unit tests: small nets, states built on purpose, energy and momentum.
#pragma once

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "netcatch/core/config.h"
#include "netcatch/net/net_config.h"
#include "netcatch/net/net_dynamics.h"
#include "netcatch/net/net_model.h"
#include "netcatch/net/net_shot.h"

namespace netcatch::test {

/// A config built from the in-class defaults plus key=value overrides (through the schema).
inline NetShotConfig Config(const std::vector<std::string>& sets) {
  YAML::Node root(YAML::NodeType::Map);
  ApplyOverrides(root, sets);
  return ReadConfig<NetShotConfig>(root);
}

inline double Norm3(const double* a) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }

/// Total linear momentum of state s (6N).
inline std::array<double, 3> Momentum(const NetModel& m, const double* s) {
  const int N = m.num_nodes;
  std::array<double, 3> p{0, 0, 0};
  for (int n = 0; n < N; ++n)
    for (int d = 0; d < 3; ++d) p[d] += m.mass[n] * s[3 * N + 3 * n + d];
  return p;
}

/// Centre of mass of positions r (3N).
inline std::array<double, 3> CentreOfMass(const NetModel& m, const double* r) {
  std::array<double, 3> c{0, 0, 0};
  const double M = m.total_mass();
  for (int n = 0; n < m.num_nodes; ++n)
    for (int d = 0; d < 3; ++d) c[d] += m.mass[n] * r[3 * n + d] / M;
  return c;
}

/// Kinetic + elastic energy (J) of state s: 0.5 sum m v^2 + sum 0.5 k (l - l0)_+^2.
inline double MechanicalEnergy(const NetModel& m, const double* s) {
  const int N = m.num_nodes;
  double e = 0;
  for (int n = 0; n < N; ++n) {
    const double* v = s + 3 * N + 3 * n;
    e += 0.5 * m.mass[n] * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  }
  for (int t = 0; t < m.num_threads(); ++t) {
    double d[3];
    for (int k = 0; k < 3; ++k) d[k] = s[3 * m.tj[t] + k] - s[3 * m.ti[t] + k];
    const double l = Norm3(d);
    if (l > m.l0[t]) e += 0.5 * m.k[t] * (l - m.l0[t]) * (l - m.l0[t]);
  }
  return e;
}

}  // namespace netcatch::test
