// The signed distance field of a closed target mesh on a uniform grid. See mesh_sdf.h.
#include "netcatch/net/mesh_sdf.h"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>

#include <Eigen/Geometry>

namespace netcatch {
namespace {

using Eigen::Vector3d;

// Features of a triangle abc nearest to a point.
enum Feature { kFace = 0, kEdgeAB, kEdgeBC, kEdgeCA, kVertA, kVertB, kVertC };

// Closest point q on triangle abc to p and the feature it lies on (the Voronoi-region test of
// Ericson, Real-Time Collision Detection, 5.1.5).
Feature ClosestFeature(const Vector3d& p, const Vector3d& a, const Vector3d& b, const Vector3d& c, Vector3d& q) {
  const Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) {
    q = a;
    return kVertA;
  }
  const Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) {
    q = b;
    return kVertB;
  }
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    q = a + (d1 / (d1 - d3)) * ab;
    return kEdgeAB;
  }
  const Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) {
    q = c;
    return kVertC;
  }
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    q = a + (d2 / (d2 - d6)) * ac;
    return kEdgeCA;
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    q = b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
    return kEdgeBC;
  }
  const double denom = 1.0 / (va + vb + vc);
  q = a + ab * (vb * denom) + ac * (vc * denom);
  return kFace;
}

// Shells: triangles grouped by connected vertices (union-find), in order of first triangle.
std::vector<std::vector<int>> Shells(const TriangleMesh& mesh) {
  std::vector<int> parent(mesh.vertices.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const auto& t : mesh.triangles) {
    const int r0 = find(t[0]);
    parent[find(t[1])] = r0;
    parent[find(t[2])] = r0;
  }
  std::map<int, int> shell_of_root;
  std::vector<std::vector<int>> shells;
  for (std::size_t k = 0; k < mesh.triangles.size(); ++k) {
    const int root = find(mesh.triangles[k][0]);
    auto [it, fresh] = shell_of_root.emplace(root, static_cast<int>(shells.size()));
    if (fresh) shells.emplace_back();
    shells[it->second].push_back(static_cast<int>(k));
  }
  return shells;
}

struct GridDims {
  Vector3d origin;
  long n[3];
};

GridDims Dims(const TriangleMesh& mesh, double cell, double band) {
  const AxisAlignedBox box = Bounds(mesh);
  GridDims g;
  g.origin = box.min - Vector3d::Constant(band + cell);
  for (int d = 0; d < 3; ++d) {
    const double extent = box.max[d] - box.min[d] + 2 * (band + cell);
    g.n[d] = static_cast<long>(std::ceil(extent / cell - 1e-9)) + 1;
  }
  return g;
}

}  // namespace

std::vector<double> ShellVolumes(const TriangleMesh& mesh) {
  std::vector<double> out;
  for (const auto& shell : Shells(mesh)) {
    double six_v = 0;
    for (int k : shell) {
      const auto& t = mesh.triangles[k];
      six_v += mesh.vertices[t[0]].dot(mesh.vertices[t[1]].cross(mesh.vertices[t[2]]));
    }
    out.push_back(six_v / 6.0);
  }
  return out;
}

long MeshSdf::GridNodes(const TriangleMesh& mesh, double cell, double band) {
  if (!(cell > 0) || !(band > 0)) return 0;
  const GridDims g = Dims(mesh, cell, band);
  const double n = static_cast<double>(g.n[0]) * static_cast<double>(g.n[1]) * static_cast<double>(g.n[2]);
  return n > 9e18 ? std::numeric_limits<long>::max() : static_cast<long>(n);
}

MeshSdf::MeshSdf(const TriangleMesh& mesh, double cell, double band) : h_(cell), inv_h_(1.0 / cell), band_(band) {
  const auto start = std::chrono::steady_clock::now();
  if (!(cell > 0) || !std::isfinite(cell)) throw std::invalid_argument("MeshSdf: the cell must be positive");
  if (!(band > 2 * cell)) throw std::invalid_argument("MeshSdf: the band must exceed two cells");
  if (mesh.triangles.empty() || !IsClosed(mesh) || !IsConsistentlyOriented(mesh))
    throw std::invalid_argument("MeshSdf: the mesh is not closed and consistently oriented");
  const long nodes = GridNodes(mesh, cell, band);
  if (nodes > kMaxNodes)
    throw std::invalid_argument("MeshSdf: a cell of " + std::to_string(cell) + " m gives " + std::to_string(nodes) +
                                " grid nodes over this mesh (at most " + std::to_string(kMaxNodes) + ")");
  const std::vector<std::vector<int>> shells = Shells(mesh);
  const std::vector<double> volumes = ShellVolumes(mesh);
  for (std::size_t s = 0; s < volumes.size(); ++s)
    if (!(volumes[s] > 0))
      throw std::invalid_argument("MeshSdf: shell " + std::to_string(s) + " has no positive volume (inside out or flat)");

  // Triangle tables with pseudo-normals: edges n_f1 + n_f2, vertices sum of angle * n_f.
  std::map<std::pair<int, int>, Vector3d> edge_normal;
  std::vector<Vector3d> vertex_normal(mesh.vertices.size(), Vector3d::Zero());
  std::vector<Vector3d> face_normal(mesh.triangles.size(), Vector3d::Zero());
  for (std::size_t k = 0; k < mesh.triangles.size(); ++k) {
    const auto& t = mesh.triangles[k];
    const Vector3d n = (mesh.vertices[t[1]] - mesh.vertices[t[0]]).cross(mesh.vertices[t[2]] - mesh.vertices[t[0]]);
    if (n.norm() == 0) continue;  // degenerate: its edges are covered by its neighbours
    face_normal[k] = n.normalized();
    for (int e = 0; e < 3; ++e) {
      const int i = t[e], j = t[(e + 1) % 3], l = t[(e + 2) % 3];
      // (emplace with an explicit zero: a default-constructed Eigen vector is uninitialised)
      auto it = edge_normal.emplace(std::make_pair(std::min(i, j), std::max(i, j)), Vector3d::Zero()).first;
      it->second += face_normal[k];
      const Vector3d u = mesh.vertices[j] - mesh.vertices[i], w = mesh.vertices[l] - mesh.vertices[i];
      const double angle = std::atan2(u.cross(w).norm(), u.dot(w));
      vertex_normal[i] += angle * face_normal[k];
    }
  }
  shell_begin_.push_back(0);
  for (const auto& shell : shells) {
    for (int k : shell) {
      if (face_normal[k].squaredNorm() == 0) continue;
      const auto& t = mesh.triangles[k];
      Tri tr;
      tr.a = mesh.vertices[t[0]];
      tr.b = mesh.vertices[t[1]];
      tr.c = mesh.vertices[t[2]];
      tr.n = face_normal[k];
      for (int e = 0; e < 3; ++e) {
        const int i = t[e], j = t[(e + 1) % 3];
        tr.e[e] = edge_normal.at({std::min(i, j), std::max(i, j)});
        tr.v[e] = vertex_normal[i];
      }
      tri_.push_back(tr);
    }
    shell_begin_.push_back(static_cast<int>(tri_.size()));
  }

  const GridDims g = Dims(mesh, cell, band);
  origin_ = g.origin;
  nx_ = static_cast<int>(g.n[0]);
  ny_ = static_cast<int>(g.n[1]);
  nz_ = static_cast<int>(g.n[2]);
  std::vector<float> phi(static_cast<std::size_t>(nodes), static_cast<float>(band));

  // Per shell: nearest triangle feature within the band, then the sign of the nodes farther than
  // the band by a sweep along x.
  std::vector<float> d2;
  std::vector<signed char> sign;
  std::vector<std::pair<double, int>> cand;
  const double band2 = band * band;
  for (int s = 0; s + 1 < static_cast<int>(shell_begin_.size()); ++s) {
    if (shell_begin_[s] == shell_begin_[s + 1]) continue;
    Vector3d lo = tri_[shell_begin_[s]].a, hi = lo;
    for (int k = shell_begin_[s]; k < shell_begin_[s + 1]; ++k)
      for (const Vector3d* p : {&tri_[k].a, &tri_[k].b, &tri_[k].c}) {
        lo = lo.cwiseMin(*p);
        hi = hi.cwiseMax(*p);
      }
    // Region: the nodes within band of the shell's box (inside the grid by construction).
    int r0[3], rn[3];
    for (int d = 0; d < 3; ++d) {
      const int n = d == 0 ? nx_ : (d == 1 ? ny_ : nz_);
      r0[d] = std::max(0, static_cast<int>(std::floor((lo[d] - band - origin_[d]) * inv_h_)));
      const int r1 = std::min(n - 1, static_cast<int>(std::ceil((hi[d] + band - origin_[d]) * inv_h_)));
      rn[d] = r1 - r0[d] + 1;
    }
    const std::size_t rsize = static_cast<std::size_t>(rn[0]) * rn[1] * rn[2];
    d2.assign(rsize, std::numeric_limits<float>::infinity());
    sign.assign(rsize, 0);
    auto rindex = [&](int i, int j, int k) { return (static_cast<std::size_t>(k) * rn[1] + j) * rn[0] + i; };
    // Blocks of kBlock^3 nodes: the triangles that can come within band of a node of the block
    // (exact distance from the block's centre below band + its half diagonal), in increasing
    // order of that distance; per node, triangles are taken in that order until the bound
    // dist(centre, T) - |node - centre| (1-Lipschitz) cannot beat the nearest so far.
    constexpr int kBlock = 8;
    for (int bk = 0; bk < rn[2]; bk += kBlock)
      for (int bj = 0; bj < rn[1]; bj += kBlock)
        for (int bi = 0; bi < rn[0]; bi += kBlock) {
          const int e[3] = {std::min(rn[0], bi + kBlock), std::min(rn[1], bj + kBlock), std::min(rn[2], bk + kBlock)};
          const Vector3d corner = origin_ + h_ * Vector3d(r0[0] + bi, r0[1] + bj, r0[2] + bk);
          const Vector3d span = h_ * Vector3d(e[0] - 1 - bi, e[1] - 1 - bj, e[2] - 1 - bk);
          const Vector3d centre = corner + 0.5 * span;
          const double rho = 0.5 * span.norm();
          cand.clear();
          double dmin = std::numeric_limits<double>::infinity();
          for (int t = shell_begin_[s]; t < shell_begin_[s + 1]; ++t) {
            const Tri& tr = tri_[t];
            Vector3d q;
            ClosestFeature(centre, tr.a, tr.b, tr.c, q);
            const double dc = (centre - q).norm();
            if (dc >= band + rho) continue;
            cand.emplace_back(dc, t);
            dmin = std::min(dmin, dc);
          }
          if (cand.empty()) continue;
          // A triangle farther than dmin + 2 rho from the centre is never the nearest in the block.
          cand.erase(std::remove_if(cand.begin(), cand.end(), [&](const auto& c) { return c.first > dmin + 2 * rho; }),
                     cand.end());
          std::sort(cand.begin(), cand.end());
          for (int k = bk; k < e[2]; ++k)
            for (int j = bj; j < e[1]; ++j)
              for (int i = bi; i < e[0]; ++i) {
                const Vector3d p = origin_ + h_ * Vector3d(r0[0] + i, r0[1] + j, r0[2] + k);
                const double off = (p - centre).norm();
                double best = band2;
                int best_t = -1;
                Feature best_f = kFace;
                Vector3d best_q;
                for (const auto& [dc, t] : cand) {
                  const double lb = dc - off;
                  if (lb > 0 && lb * lb >= best) break;
                  const Tri& tr = tri_[t];
                  const double plane = (p - tr.a).dot(tr.n);
                  if (plane * plane >= best) continue;
                  Vector3d q;
                  const Feature f = ClosestFeature(p, tr.a, tr.b, tr.c, q);
                  const double dd = (p - q).squaredNorm();
                  if (dd >= best) continue;
                  best = dd;
                  best_t = t;
                  best_f = f;
                  best_q = q;
                }
                if (best_t < 0) continue;
                const Tri& tr = tri_[best_t];
                const std::size_t r = rindex(i, j, k);
                d2[r] = static_cast<float>(best);
                const Vector3d& pn =
                    best_f == kFace ? tr.n : (best_f <= kEdgeCA ? tr.e[best_f - kEdgeAB] : tr.v[best_f - kVertA]);
                sign[r] = (p - best_q).dot(pn) >= 0 ? 1 : -1;
              }
        }
    // Sign of the nodes farther than band from the shell: along each row (x), the sign of the
    // previous node (they are h < band apart and one of them is farther than band from the
    // surface, so the segment between them does not cross it); a row starts outside the shell's
    // box (the region is the box grown by band), hence outside.
    for (int k = 0; k < rn[2]; ++k)
      for (int j = 0; j < rn[1]; ++j) {
        signed char last = 1;
        for (int i = 0; i < rn[0]; ++i) {
          signed char& sg = sign[rindex(i, j, k)];
          if (sg == 0) sg = last;
          last = sg;
        }
      }
    // The union: phi = min over shells.
    for (int k = 0; k < rn[2]; ++k)
      for (int j = 0; j < rn[1]; ++j)
        for (int i = 0; i < rn[0]; ++i) {
          const std::size_t r = rindex(i, j, k);
          const double v = sign[r] * std::min(std::sqrt(static_cast<double>(d2[r])), band);
          float& out = phi[(static_cast<std::size_t>(r0[2] + k) * ny_ + (r0[1] + j)) * nx_ + (r0[0] + i)];
          out = std::min(out, static_cast<float>(v));
        }
  }
  StoreBricks(phi);
  build_seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void MeshSdf::StoreBricks(const std::vector<float>& phi) {
  // The cells in bricks of kBrick^3, each brick stored as its (kBrick + 1)^3 nodes (the faces it
  // shares with its neighbours repeated), so the 8 corners of any cell lie in one brick within
  // kBrickNodes^2 + kBrickNodes + 2 floats of each other (mesh_sdf.h). A brick whose nodes are all
  // the same float (bit for bit: the clamped +-band away from the surface) points to one shared
  // copy. The values are the grid's: Distance returns the same bits as from the plain grid.
  xmax_ = nx_ - 1;
  ymax_ = ny_ - 1;
  zmax_ = nz_ - 1;
  nbx_ = (nx_ - 1 + kBrick - 1) / kBrick;
  nby_ = (ny_ - 1 + kBrick - 1) / kBrick;
  const int nbz = (nz_ - 1 + kBrick - 1) / kBrick;
  brick_.assign(static_cast<std::size_t>(nbx_) * nby_ * nbz, 0);
  // Reserved for the worst case (no brick uniform), filled brick by brick: the pages never
  // touched are never resident, and no reallocation copies the field.
  bricks_.clear();
  bricks_.reserve(brick_.size() * kBrickSize);
  std::map<std::uint32_t, std::int32_t> uniform;  // bit pattern -> offset of its shared brick
  float buf[kBrickSize];
  for (int bk = 0; bk < nbz; ++bk)
    for (int bj = 0; bj < nby_; ++bj)
      for (int bi = 0; bi < nbx_; ++bi) {
        for (int c = 0; c < kBrickNodes; ++c)
          for (int b = 0; b < kBrickNodes; ++b)
            for (int a = 0; a < kBrickNodes; ++a) {
              // Nodes past the grid's last (the last brick of a row may overhang) are never read.
              const int i = std::min(nx_ - 1, kBrick * bi + a), j = std::min(ny_ - 1, kBrick * bj + b),
                        k = std::min(nz_ - 1, kBrick * bk + c);
              buf[(c * kBrickNodes + b) * kBrickNodes + a] =
                  phi[(static_cast<std::size_t>(k) * ny_ + j) * nx_ + i];
            }
        std::uint32_t bits0;
        std::memcpy(&bits0, &buf[0], sizeof bits0);
        bool same = true;
        for (int q = 1; q < kBrickSize && same; ++q) same = std::memcmp(&buf[q], &buf[0], sizeof(float)) == 0;
        std::int32_t offset;  // (< 2^31: at most kMaxNodes / 64 bricks of the grid + their faces, x 125)
        if (same && uniform.count(bits0)) {
          offset = uniform[bits0];
        } else {
          offset = static_cast<std::int32_t>(bricks_.size());
          bricks_.insert(bricks_.end(), buf, buf + kBrickSize);
          if (same) uniform[bits0] = offset;
        }
        brick_[(static_cast<std::size_t>(bk) * nby_ + bj) * nbx_ + bi] = offset;
      }
}

double MeshSdf::ShellSigned(int s, const Vector3d& p) const {
  double best = std::numeric_limits<double>::infinity();
  int sign = 1;
  for (int t = shell_begin_[s]; t < shell_begin_[s + 1]; ++t) {
    const Tri& tr = tri_[t];
    Vector3d q;
    const Feature f = ClosestFeature(p, tr.a, tr.b, tr.c, q);
    const double dd = (p - q).squaredNorm();
    if (dd >= best) continue;
    best = dd;
    const Vector3d& pn = f == kFace ? tr.n : (f <= kEdgeCA ? tr.e[f - kEdgeAB] : tr.v[f - kVertA]);
    sign = (p - q).dot(pn) >= 0 ? 1 : -1;
  }
  return sign * std::sqrt(best);
}

double MeshSdf::ExactDistance(const Vector3d& p) const {
  double phi = std::numeric_limits<double>::infinity();
  for (int s = 0; s < num_shells(); ++s)
    if (shell_begin_[s] < shell_begin_[s + 1]) phi = std::min(phi, ShellSigned(s, p));
  return phi;
}

std::shared_ptr<const MeshSdf> MeshSdf::Shared(const TriangleMesh& mesh, double cell, double band) {
  struct Entry {
    TriangleMesh mesh;
    double cell, band;
    std::shared_ptr<const MeshSdf> sdf;
  };
  static std::mutex mutex;
  static std::vector<Entry> cache;
  constexpr std::size_t kMaxEntries = 4;
  const std::lock_guard<std::mutex> lock(mutex);
  for (const Entry& e : cache)
    if (e.cell == cell && e.band == band && e.mesh.triangles == mesh.triangles && e.mesh.vertices == mesh.vertices)
      return e.sdf;
  auto sdf = std::make_shared<const MeshSdf>(mesh, cell, band);
  if (cache.size() >= kMaxEntries) cache.erase(cache.begin());
  cache.push_back(Entry{mesh, cell, band, sdf});
  return sdf;
}

}  // namespace netcatch
