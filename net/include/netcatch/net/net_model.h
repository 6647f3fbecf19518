// netcatch/net/net_model.h — the immutable model of the full net (paper section V-C).
//
// Topology: knot (a, b), a, b in [0, Ns), is node a*Ns + b; its 4-neighbour threads have rest
// length l0 = side_length / (Ns - 1). Corner mass c (0..3) is node Ns^2 + c and hangs by a corner
// thread of its own rest length from grid corner kGridCorner(c):
//     c0 = (0, 0), c1 = (0, Ns-1), c2 = (Ns-1, Ns-1), c3 = (Ns-1, 0)   (going round the net).
// Threads 0 .. num_grid_threads-1 are grid threads, the last 4 are corner threads (thread
// num_grid_threads + c ends at corner mass c).
//
// Masses follow eq. (1): each thread's mass rho pi r^2 l0_j is split equally between its two end
// nodes; knots add m_knot = rho_knot pi r^2 l_knot; corner nodes add corner_mass.
// Stiffness and damping of eq. (3): k_j = E pi r^2 / l0_j, c_j = 2 xi k_j / omega_n1.
//
// The model is built once (BuildNetModel) and read by the right-hand side, the Jacobian and the
// Bullet backend; the mutable state lives in the integrators.
#pragma once

#include <array>
#include <vector>

#include "netcatch/core/config.h"
#include "netcatch/net/net_config.h"

namespace netcatch {

enum class DragModel { kPaper, kAir, kNone };

struct NetModel {
  int ns = 0;          // knots per side
  int num_knots = 0;   // ns^2
  int num_nodes = 0;   // ns^2 + 4
  int num_grid_threads = 0;

  // Threads (struct-of-arrays): end nodes, rest length (m), stiffness k (N/m), damping c (N s/m).
  std::vector<int> ti, tj;
  std::vector<double> l0, k, c;
  std::vector<double> thread_mass;   // kg, rho pi r^2 l0

  std::vector<double> mass;          // kg per node, eq. (1)
  std::vector<double> inv_mass;      // 1/kg
  std::array<int, 4> corner_node{};  // node index of corner mass c
  std::array<int, 4> grid_corner{};  // knot index the corner thread of c is tied to

  double grid_l0 = 0;                // m
  double omega_n1 = 0;               // rad/s used for c_j
  double thread_radius = 0;          // m
  double corner_radius = 0;          // m, radius of a corner mass (its sphere, for contact)

  // External forces.
  DragModel drag = DragModel::kPaper;
  double drag_coefficient = 0;       // C_d
  double air_density = 0;            // kg/m^3
  Vec3d wind{0, 0, 0};               // m/s
  double corner_drag_factor = 0;     // 0.5 rho C_d A of a corner sphere, kg/m
  Vec3d gravity{0, 0, -9.81};        // m/s^2

  int num_threads() const { return static_cast<int>(ti.size()); }
  int knot(int a, int b) const { return a * ns + b; }
  double total_mass() const;
};

/// Builds the model from validated parameters. Throws ConfigError for inconsistent ones.
NetModel BuildNetModel(const NetParams& p, const Vec3d& gravity);

/// Initial state s = [r; v] (size 6N) of the default folded launch (DESIGN.md).
std::vector<double> FoldedLaunchState(const NetModel& m, const NetParams& p, const LaunchParams& l);

/// A conservative bound of the highest angular frequency of the linearised taut net,
/// sqrt(max_i (2 / m_i) sum_{threads of i} k_j) (Gershgorin), rad/s. Explicit steps use it.
double MaxAngularFrequencyBound(const NetModel& m);

}  // namespace netcatch
