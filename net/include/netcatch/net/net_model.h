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

/// Initial state s = [r; v] (size 6N) of launch.model (issue 9). Every model stows the net the
/// same way (the knot grid scaled by fold_scale in the muzzle plane: every thread slack, so the
/// launch stores no elastic energy) and fires the corner masses the same way (corner_speed, tilted
/// by spread_angle_deg from the axis towards their diagonal); they differ in what the knots carry
/// out of the muzzle. shooter_velocity is added to every node in every model.
///   folded     every knot at speed * axis (DESIGN.md): the net is ejected with the corner masses
///              (a cup or wad pushing the folded net), the knots are dragged sideways only once the
///              corner threads and the grid go taut, so the net opens from its rim inwards and the
///              threads snap taut nearly together near full opening.
///   accordion  the net stowed in pleats folded along both grid axes (a concertina in each
///              direction). A concertina pulled out from its ends with a uniform tension along it
///              opens every pleat at the same rate, so the folds open self-similarly: each knot
///              gets, on top of the folded launch, the transverse velocity V_t q_i / |q_c| -- q_i
///              its offset from the axis in the muzzle plane, |q_c| = fold_scale side_length / sqrt 2
///              that of a grid corner, V_t = corner_speed sin(spread) the corner masses' transverse
///              speed -- so each grid corner leaves with its corner mass's transverse velocity and
///              the packed square grows as a square. This is the idealised limit of the tethered-net
///              launches that fire the bullets at a shooting angle with the net folded between them
///              (Zhang et al., Adv. Space Res. 68 (2021) 1960-1974); the velocity field is the
///              assumption, chosen because it keeps the grid unstretched until it is fully open
///              (no thread is taut before the corners are 1 / fold_scale times further out). The
///              transverse parts cancel pairwise (the grid is symmetric about the axis), so the
///              launch momentum is the folded launch's; the gun does more work (the knots' share
///              of 0.5 m V_t^2 |q_i|^2 / |q_c|^2).
///   packed     the net stowed in a canister at the muzzle and paid out by the corner masses alone
///              (hand-held and drone net guns: weights fired by compressed gas from barrels around
///              the canister; ESA's parabolic-flight nets were packed in cartons the same way). The
///              knots start at rest relative to the gun (shooter_velocity; launch.speed is not
///              used), as in the mass-spring deployment models that start the knots at rest
///              (Botta, Sharf and Misra 2016). Each knot leaves when a thread from a moving
///              neighbour goes taut: the pay-out sequence (corners first, the centre last) and the
///              velocity the chain gives each knot are not prescribed but come out of the thread
///              dynamics, eq. (3). The gun gives momentum to the corner masses only,
///              4 m_c corner_speed cos(spread) along the axis, so the net's centre flies slower
///              than in the folded launch at the same corner_speed (momentum shared with the net's
///              own mass; the snap-taut of each thread is an inelastic jerk that costs energy).
std::vector<double> LaunchState(const NetModel& m, const NetParams& p, const LaunchParams& l);

/// A conservative bound of the highest angular frequency of the linearised taut net,
/// sqrt(max_i (2 / m_i) sum_{threads of i} k_j) (Gershgorin), rad/s. Explicit steps use it.
/// `fastest_node` (optional) receives the node i of the maximum.
double MaxAngularFrequencyBound(const NetModel& m, int* fastest_node = nullptr);

}  // namespace netcatch
