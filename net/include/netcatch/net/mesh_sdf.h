// netcatch/net/mesh_sdf.h — the signed distance field of a closed target mesh on a uniform grid,
// built once per mesh: the narrow phase of `contact.narrow_phase: sdf` (contact.h).
//
// The field. The mesh is read as the union of its closed shells (connected components; the
// vehicle meshes are unions of overlapping primitives, data/meshes/README.md), and
//     phi(x) = min over shells s of phi_s(x),    phi_s the signed distance to shell s (> 0 outside),
// the CSG union: exact outside the mesh; inside, the depth below the shell the point is deepest
// in (never more than the true depth, and with the right sign where shells overlap, where the
// nearest-triangle sign of the exact path can see an inner face, contact.h "Limits").
// Grid nodes x_ijk = origin + h (i, j, k), h = `contact.sdf_cell`, cover the mesh's box grown by
// band + h on every side; each stores phi(x_ijk) clamped to [-band, band] (float). Clamping and the
// min keep phi 1-Lipschitz, which the bounds below use. Storage (issue 11, speed): the cells in
// bricks of 4^3, each brick holding its own 5^3 nodes (faces shared with a neighbour repeated) so
// that a cell's 8 corners lie within 32 floats (2-3 cache lines; in one x-y-z array they were 4
// lines up to nx ny floats apart), a brick whose 125 values are one float (the clamped +-band away
// from the surface) pointing to one shared copy. The values are the grid's: Distance returns the
// same bits. Measured on the Mavic at h = 1 mm (2026-12-25): 97,004 of 200,291 bricks stored,
// 48.5 MB against the plain grid's 36.6 MB; on the sdf/analytic centred capture's contact queries
// (callgrind, cache simulation) 20 % fewer L1 data misses (13.6 M against 17.0 M) for 1.3 % more
// instructions.
//
// Build (once per mesh, cell and band; MeshSdf::Shared caches it for the process): per shell,
// in blocks of 8^3 nodes, the triangles whose exact distance from the block's centre is below
// band + the block's half diagonal rho are the block's candidates (dropping those farther than
// the nearest + 2 rho, which cannot be any node's nearest), sorted by that distance; each node
// takes its nearest triangle point and feature (face, edge or vertex) among them, stopping at the
// first candidate whose bound dist(centre) - |node - centre| cannot beat the nearest so far (the
// distance is 1-Lipschitz), so the result is the exact nearest. The sign is that of
// (x - q) . n_feature with angle-weighted pseudo-normals (Baerentzen and Aanaes, "Signed distance
// computation using the angle weighted pseudonormal", IEEE TVCG 11(3), 2005: exact for a closed,
// consistently oriented shell). Nodes farther than `band` from every triangle of the shell take
// the sign of the previous node along their x row (a segment of length h < band with an end
// farther than band from the surface cannot cross it); each row starts outside the shell's box,
// i.e. outside. (The idea of bounding per block and sweeping signs along rows is common in SDF
// bakers; nothing is copied.)
// Query (what MuJoCo does for its mesh SDFs, engine_collision_sdf.c: trilinear interpolation of
// the cell's corner values, the gradient from the analytic derivative of the weights; its
// octree is adaptive, this grid is uniform): phi_h(x) = sum_c w_c(x) phi(x_c) over the 8 corners of
// the cell holding x; outside the grid phi_h = band.
// Bounds used by the contact (proved, not measured):
//   * |phi_h - phi| <= (sqrt(3)/2) h  (|phi_h(x) - phi(x)| <= sum_c w_c |x - x_c| since phi is
//     1-Lipschitz), 0 where the 8 corner values come from one plane (a face away from its edges);
//   * phi_h is Lipschitz with |d phi_h / d u| <= |u|_1 <= sqrt(3) |u| along any direction u (each
//     partial derivative is a convex combination of node differences / h, each in [-1, 1]).
// Measured against the exact distance (mesh_sdf_test): see there for the Mavic mesh's numbers.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "netcatch/core/mesh.h"

namespace netcatch {

/// Signed volumes (m^3) of the mesh's shells (connected components through shared vertices), in
/// order of their first triangle. Each is > 0 for a closed, outward-oriented shell.
std::vector<double> ShellVolumes(const TriangleMesh& mesh);

class MeshSdf {
 public:
  /// Bound of the interpolant's directional derivative per unit 1-norm of the direction (see above),
  /// with a margin for the float samples.
  static constexpr double kSlope = 1.0 + 1e-6;
  /// sqrt(3) (1 + 1e-6): the Lipschitz constant of phi_h in the Euclidean norm.
  static constexpr double kLipschitz = 1.7320508075688772 * (1.0 + 1e-6);
  /// Largest grid (nodes) a field may have (256 MiB of floats; stored in bricks, at most 1.95x that).
  static constexpr long kMaxNodes = 1L << 26;

  /// Builds the field of a closed, consistently outward-oriented mesh (each shell of positive
  /// volume) with cell h and band (m).
  /// @throws std::invalid_argument for an open, inconsistently oriented or inside-out mesh, a
  ///   non-positive cell, band <= 2 h, or a grid of more than kMaxNodes nodes (the message says so)
  MeshSdf(const TriangleMesh& mesh, double cell, double band);

  /// The field of `mesh` for (cell, band) from a process-wide cache (built on first use; thread-safe).
  static std::shared_ptr<const MeshSdf> Shared(const TriangleMesh& mesh, double cell, double band);
  /// Number of grid nodes the field of `mesh` would have (to refuse a resolution before building).
  static long GridNodes(const TriangleMesh& mesh, double cell, double band);

  /// Interpolated signed distance phi_h (m) at p (mesh frame); with `gradient`, also d phi_h / dx.
  double Distance(const Eigen::Vector3d& p, Eigen::Vector3d* gradient = nullptr) const;

  /// The exact signed distance phi (unclamped) at p by brute force over the triangles, with the
  /// same shells, pseudo-normals and union as the build (tests and the build's reference).
  double ExactDistance(const Eigen::Vector3d& p) const;

  double cell() const { return h_; }
  double band() const { return band_; }
  const Eigen::Vector3d& origin() const { return origin_; }
  std::array<int, 3> dims() const { return {nx_, ny_, nz_}; }
  int num_shells() const { return static_cast<int>(shell_begin_.size()) - 1; }
  /// Wall seconds the build took.
  double build_seconds() const { return build_seconds_; }

 private:
  // Shell s holds triangles tri_[shell_begin_[s] .. shell_begin_[s + 1]).
  struct Tri {
    Eigen::Vector3d a, b, c;
    Eigen::Vector3d n;                 // unit face normal
    std::array<Eigen::Vector3d, 3> e;  // pseudo-normals of edges ab, bc, ca
    std::array<Eigen::Vector3d, 3> v;  // pseudo-normals of vertices a, b, c
  };
  double ShellSigned(int s, const Eigen::Vector3d& p) const;
  void StoreBricks(const std::vector<float>& phi);

  // Storage (issue 11, speed): the cells in bricks of kBrick^3 (StoreBricks).
  static constexpr int kBrick = 4;
  static constexpr int kBrickNodes = kBrick + 1;
  static constexpr int kBrickSize = kBrickNodes * kBrickNodes * kBrickNodes;

  double h_ = 0, inv_h_ = 0, band_ = 0;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  int nx_ = 0, ny_ = 0, nz_ = 0;
  double xmax_ = 0, ymax_ = 0, zmax_ = 0;  // nx_ - 1, ny_ - 1, nz_ - 1: the last cell's far side
  int nbx_ = 0, nby_ = 0;                  // bricks along x, y
  std::vector<std::int32_t> brick_;        // per brick (x fastest): offset of its nodes in bricks_
  std::vector<float> bricks_;              // (kBrick + 1)^3 nodes per stored brick, x fastest
  std::vector<Tri> tri_;
  std::vector<int> shell_begin_;
  double build_seconds_ = 0;
};

// Inline (issue 11): the contact's profile samples call it ~14 M times in a held capture to its verdict;
// inlined there (no call, no gradient branch) it takes 22 % fewer instructions (callgrind: the shot's
// stepping loop 4.86 G -> 4.54 G). The arithmetic is unchanged: the shot's outputs are byte-identical.
inline double MeshSdf::Distance(const Eigen::Vector3d& p, Eigen::Vector3d* gradient) const {
  const double x = (p[0] - origin_[0]) * inv_h_, y = (p[1] - origin_[1]) * inv_h_, z = (p[2] - origin_[2]) * inv_h_;
  if (!(x >= 0 && y >= 0 && z >= 0 && x < xmax_ && y < ymax_ && z < zmax_)) {
    if (gradient) gradient->setZero();
    return band_;
  }
  const int i = static_cast<int>(x), j = static_cast<int>(y), k = static_cast<int>(z);
  const double fx = x - i, fy = y - j, fz = z - k;
  // The cell's brick and its corner node in it (StoreBricks): i, j, k >= 0 here.
  constexpr unsigned sy = kBrickNodes, sz = kBrickNodes * kBrickNodes;
  const unsigned ui = static_cast<unsigned>(i), uj = static_cast<unsigned>(j), uk = static_cast<unsigned>(k);
  const float* c = bricks_.data() +
                   brick_[(static_cast<std::size_t>(uk / kBrick) * nby_ + uj / kBrick) * nbx_ + ui / kBrick] +
                   ((uk % kBrick) * sz + (uj % kBrick) * sy + ui % kBrick);
  const double c000 = c[0], c100 = c[1], c010 = c[sy], c110 = c[sy + 1];
  const double c001 = c[sz], c101 = c[sz + 1], c011 = c[sz + sy], c111 = c[sz + sy + 1];
  const double dx00 = c100 - c000, dx10 = c110 - c010, dx01 = c101 - c001, dx11 = c111 - c011;
  const double c00 = c000 + fx * dx00, c10 = c010 + fx * dx10, c01 = c001 + fx * dx01, c11 = c011 + fx * dx11;
  const double c0 = c00 + fy * (c10 - c00), c1 = c01 + fy * (c11 - c01);
  if (gradient) {
    const double gx0 = dx00 + fy * (dx10 - dx00), gx1 = dx01 + fy * (dx11 - dx01);
    (*gradient)[0] = (gx0 + fz * (gx1 - gx0)) * inv_h_;
    (*gradient)[1] = ((c10 - c00) + fz * ((c11 - c01) - (c10 - c00))) * inv_h_;
    (*gradient)[2] = (c1 - c0) * inv_h_;
  }
  return c0 + fz * (c1 - c0);
}

}  // namespace netcatch
