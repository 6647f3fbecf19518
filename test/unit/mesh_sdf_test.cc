// net/mesh_sdf: the signed distance field of the target mesh (issue 11) against independent truth:
//  * its exact reference distance equals FCL's point-mesh distance outside the mesh, and its sign
//    equals the generalised winding number's inside/outside (solid angles, no normals used);
//  * the interpolant stays within the proved bound (sqrt(3)/2) h of the exact distance everywhere
//    in the band, and within the measured bound stated below near the surface;
//  * the interpolant's Lipschitz bound (mesh_sdf.h) holds on random pairs;
//  * thin parts are kept: the 4 mm rotor discs and the 12 mm arms are inside (phi_h < 0) on
//    their mid-planes, and a thread or knot thrown at one at 26 m/s bounces back off it (never
//    crosses its mid-plane), with the same rebound as the exact (FCL) narrow phase;
//  * bad input: an open mesh, an inside-out shell, a grid too large.
#include "netcatch/net/mesh_sdf.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/distance.h>

#include "netcatch/core/config.h"
#include "netcatch/core/mesh.h"
#include "netcatch/net/contact.h"
#include "netcatch/net/net_model.h"

namespace netcatch {
namespace {

using Eigen::Vector3d;

const TriangleMesh& Mavic() {
  static const TriangleMesh m = LoadMesh(DataDir() + "/meshes/target_mavic.obj");
  return m;
}

// The default cell and the band the contact uses for the default net (corner sphere 16.5 mm + 4 h).
const double kCell = ContactParams{}.sdf_cell;
const double kBand = 0.0165 + 4 * kCell;

const MeshSdf& Field() {
  static const auto f = MeshSdf::Shared(Mavic(), kCell, kBand);
  return *f;
}

// Generalised winding number of a closed shell set at p: sum of signed solid angles / 4 pi
// (van Oosterom and Strackee's triangle solid angle). About 1 inside a shell, 0 outside, so the
// union is "inside" when the sum is >= 0.5.
double WindingNumber(const TriangleMesh& m, const Vector3d& p) {
  double total = 0;
  for (const auto& t : m.triangles) {
    const Vector3d a = m.vertices[t[0]] - p, b = m.vertices[t[1]] - p, c = m.vertices[t[2]] - p;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    const double num = a.dot(b.cross(c));
    const double den = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
    total += 2 * std::atan2(num, den);
  }
  return total / (4 * M_PI);
}

// Points drawn uniformly in the mesh box grown by `grow` (seeded).
std::vector<Vector3d> Points(int n, double grow, unsigned seed) {
  const AxisAlignedBox box = Bounds(Mavic());
  std::mt19937_64 rng(seed);
  std::vector<Vector3d> out;
  for (int k = 0; k < n; ++k) {
    Vector3d p;
    for (int d = 0; d < 3; ++d)
      p[d] = std::uniform_real_distribution<double>(box.min[d] - grow, box.max[d] + grow)(rng);
    out.push_back(p);
  }
  return out;
}

TEST(MeshSdf, MavicShellsAndGrid) {
  const MeshSdf& f = Field();
  // body, gimbal, 4 arms, 4 motors, 4 rotor discs (data/meshes/README.md)
  EXPECT_EQ(f.num_shells(), 14);
  const auto n = f.dims();
  std::printf("[ sdf ] cell %.2f mm, band %.1f mm: %d x %d x %d nodes (%.1f MB), built in %.2f s\n", 1e3 * f.cell(),
              1e3 * f.band(), n[0], n[1], n[2], 4e-6 * n[0] * n[1] * n[2], f.build_seconds());
}

TEST(MeshSdf, ExactDistanceIsFclDistanceAndSignIsWindingNumber) {
  const TriangleMesh& m = Mavic();
  const MeshSdf& f = Field();
  fcl::BVHModel<fcl::OBBRSSd> bvh;
  std::vector<fcl::Vector3d> pts(m.vertices.begin(), m.vertices.end());
  std::vector<fcl::Triangle> tris;
  for (const auto& t : m.triangles) tris.emplace_back(t[0], t[1], t[2]);
  bvh.beginModel();
  bvh.addSubModel(pts, tris);
  bvh.endModel();
  constexpr double kProbe = 1e-7;  // m, radius of the probing sphere
  fcl::Sphered probe(kProbe);
  fcl::DistanceRequestd req;
  req.gjk_solver_type = fcl::GST_INDEP;
  int outside = 0, inside = 0;
  double max_dev = 0;
  for (const Vector3d& p : Points(3000, 0.02, 11)) {
    const double phi = f.ExactDistance(p);
    const bool in_winding = WindingNumber(m, p) >= 0.5;
    if (std::abs(phi) > 1e-6) {
      EXPECT_EQ(phi < 0, in_winding) << p.transpose() << " phi " << phi;
    }
    if (phi > 1e-5) {
      fcl::DistanceResultd res;
      fcl::Transform3d tf = fcl::Transform3d::Identity();
      tf.translation() = p;
      fcl::distance(&bvh, fcl::Transform3d::Identity(), &probe, tf, req, res);
      max_dev = std::max(max_dev, std::abs(res.min_distance + kProbe - phi));
      ++outside;
    } else if (phi < -1e-5) {
      ++inside;
    }
  }
  std::printf("[ sdf ] exact vs FCL distance: %d outside points, largest |difference| %.3g m; %d inside\n", outside,
              max_dev, inside);
  EXPECT_GT(outside, 1000);
  EXPECT_GT(inside, 50);
  EXPECT_LT(max_dev, 1e-9);
}

// The interpolant against the exact (clamped) distance: the proved bound everywhere in the grid,
// and the bound stated for the contact near the surface (|phi| < 16.5 mm, the largest contact
// radius), measured here: mean and 99th percentile printed.
TEST(MeshSdf, InterpolantWithinItsBounds) {
  const MeshSdf& f = Field();
  const double proved = 0.5 * std::sqrt(3.0) * f.cell();
  std::vector<double> near;
  double worst = 0;
  for (const Vector3d& p : Points(20000, 0.02, 12)) {
    const double exact = std::clamp(f.ExactDistance(p), -f.band(), f.band());
    const double e = std::abs(f.Distance(p) - exact);
    worst = std::max(worst, e);
    EXPECT_LE(e, proved * (1 + 1e-6) + 1e-7) << p.transpose();
    if (std::abs(exact) < 0.0165) near.push_back(e);
  }
  std::sort(near.begin(), near.end());
  ASSERT_GT(near.size(), 2000u);
  const double p99 = near[near.size() * 99 / 100], mx = near.back();
  double mean = 0;
  for (double e : near) mean += e;
  mean /= static_cast<double>(near.size());
  std::printf("[ sdf ] |phi_h - phi| near the surface (%zu points): mean %.1f um, 99%% %.1f um, max %.1f um "
              "(proved bound %.1f um); anywhere: max %.1f um\n",
              near.size(), 1e6 * mean, 1e6 * p99, 1e6 * mx, 1e6 * proved, 1e6 * worst);
  // Stated bound (mesh_sdf.h, measured): 99 % of the near-surface points within 0.25 h, all within 0.6 h.
  EXPECT_LE(p99, 0.25 * f.cell());
  EXPECT_LE(mx, 0.6 * f.cell());
}

TEST(MeshSdf, InterpolantLipschitz) {
  const MeshSdf& f = Field();
  const std::vector<Vector3d> a = Points(5000, 0.02, 13);
  std::mt19937_64 rng(14);
  std::normal_distribution<double> g(0.0, 0.003);
  for (const Vector3d& p : a) {
    const Vector3d q = p + Vector3d(g(rng), g(rng), g(rng));
    EXPECT_LE(std::abs(f.Distance(p) - f.Distance(q)), MeshSdf::kSlope * (p - q).lpNorm<1>() + 1e-9);
  }
  // The gradient is the interpolant's derivative (central differences inside a cell).
  Vector3d grad;
  const Vector3d p(0.1203, 0.0011, 0.0307);
  f.Distance(p, &grad);
  for (int d = 0; d < 3; ++d) {
    const Vector3d e = 1e-7 * Vector3d::Unit(d);
    EXPECT_NEAR(grad[d], (f.Distance(p + e) - f.Distance(p - e)) / 2e-7, 1e-5);
  }
}

// The thin parts on their mid-planes: rotor disc (z 40..44 mm) 40 mm off its axis, and an arm
// (z 6..18 mm) between the body and its motor. Inside, with the gradient pointing out through the
// nearer face on both sides, as the exact distance does.
TEST(MeshSdf, ThinPartsAreKept) {
  const MeshSdf& f = Field();
  const Vector3d disc(0.142, 0.062, 0.042), arm(0.0831, 0.0499, 0.012);
  for (const auto& [p, half] : {std::pair<Vector3d, double>{disc, 0.002}, {arm, 0.006}}) {
    EXPECT_NEAR(f.ExactDistance(p), -half, 1e-6) << p.transpose();
    EXPECT_LT(f.Distance(p), -half + 0.5 * std::sqrt(3.0) * f.cell()) << p.transpose();
    EXPECT_LT(f.Distance(p), 0.0);
    for (double s : {-1.0, 1.0}) {
      Vector3d g;
      const Vector3d q = p + s * 0.6 * half * Vector3d::UnitZ();
      f.Distance(q, &g);
      EXPECT_GT(s * g.z(), 0.5) << "gradient at " << q.transpose() << ": " << g.transpose();
      EXPECT_LT(f.Distance(q), 0.0);
    }
  }
}

// A free thread (two knots, no tension) or a free knot thrown at a thin part at 26 m/s along
// `dir`, integrated by symplectic Euler at h w = 0.1 with the contact forces only, for 3 ms, at
// contact frequency w (penetration ~ u / w).
struct Throw {
  double max_depth = 0;       // m, largest penetration seen
  double min_progress = 1e9;  // m, smallest clearance of the mid-plane along -dir (< 0: crossed)
  Vector3d v_end;             // m/s, mean velocity at the end
};

Throw ThrowAt(const std::string& narrow_phase, const Vector3d& a0, const Vector3d& b0, const Vector3d& dir,
              double mid_plane, bool thread, double w, double stiffness_mass) {
  NetModel net;
  net.num_nodes = 2;
  net.thread_radius = 0.0005;
  net.mass = {2e-4, 2e-4};
  net.inv_mass = {5e3, 5e3};
  if (thread) {
    net.ti = {0};
    net.tj = {1};
  }
  ContactParams p;
  p.narrow_phase = narrow_phase;
  p.sdf_cell = kCell;
  p.node_spheres = !thread;
  p.frequency = w;
  p.stiffness_mass = stiffness_mass;
  NetTargetContact contact(net, Mavic(), p);
  std::vector<double> r = {a0.x(), a0.y(), a0.z(), b0.x(), b0.y(), b0.z()}, v(6), f(6);
  for (int i = 0; i < 2; ++i)
    for (int d = 0; d < 3; ++d) v[3 * i + d] = 26.0 * dir[d];
  const double h = 0.1 / p.frequency;
  Throw out;
  for (int k = 0; k < static_cast<int>(3e-3 / h); ++k) {
    std::fill(f.begin(), f.end(), 0.0);
    const ContactResult c = contact.Compute(r.data(), v.data(), RigidPose{}, f.data());
    out.max_depth = std::max(out.max_depth, c.max_penetration);
    for (int i = 0; i < 6; ++i) {
      v[i] += h * f[i] * net.inv_mass[i / 3];
      r[i] += h * v[i];
    }
    for (int i = 0; i < 2; ++i)
      out.min_progress = std::min(out.min_progress, mid_plane - Vector3d(r[3 * i], r[3 * i + 1], r[3 * i + 2]).dot(dir));
  }
  out.v_end = 0.5 * (Vector3d(v[0], v[1], v[2]) + Vector3d(v[3], v[4], v[5]));
  return out;
}

TEST(MeshSdf, NoThreadPassesThroughAThinPartAt26MetresPerSecond) {
  struct Case {
    const char* name;
    Vector3d a, b, dir;
    Vector3d plane;  // a point of the part's mid-plane (normal dir)
    bool thread;
  };
  // The exposed middle of the front-left arm (0.59 of the way from its root to the motor, 5.9 mm
  // from the body's side, 20.5 mm from the motor's axis) and the arm's horizontal normal.
  const Vector3d axis = Vector3d(0.042, 0.027, 0).normalized();
  const Vector3d arm = Vector3d(0.060, 0.035, 0.012) + 0.59 * 0.0499 * axis;
  const Vector3d side = Vector3d::UnitZ().cross(axis);  // away from the body
  const Vector3d side0 = arm + 0.0175 * side;
  const Case cases[] = {
      {"thread onto a rotor disc from above", {0.142, 0.032, 0.055}, {0.142, 0.092, 0.055}, -Vector3d::UnitZ(),
       {0, 0, 0.042}, true},
      {"thread onto a rotor disc from below", {0.142, 0.032, 0.030}, {0.142, 0.092, 0.030}, Vector3d::UnitZ(),
       {0, 0, 0.042}, true},
      {"thread onto an arm's side", {side0.x(), side0.y(), 0.002}, {side0.x(), side0.y(), 0.022}, -side, arm, true},
      {"knot onto an arm from below", {arm.x(), arm.y(), -0.002}, {arm.x(), arm.y(), -0.002}, Vector3d::UnitZ(), arm,
       false},
      {"knot onto a rotor disc from above", {0.142, 0.062, 0.055}, {0.142, 0.062, 0.055}, -Vector3d::UnitZ(),
       {0, 0, 0.042}, false},
  };
  // At 5000 rad/s (the default until 2026-12-24) with the law of its time (the stiffened skin off)
  // the throws go deepest (> 2 mm into a 4 mm disc): the hard case for the grid's thin parts; at
  // the default contact (20000, the skin on) ~0.7 mm.
  for (const double w : {5000.0, ContactParams{}.frequency})
    for (const Case& c : cases) {
      const double m_k = w == 5000.0 ? 0.0 : ContactParams{}.stiffness_mass;
      const Throw sdf = ThrowAt("sdf", c.a, c.b, c.dir, c.plane.dot(c.dir), c.thread, w, m_k);
      const Throw fcl = ThrowAt("fcl", c.a, c.b, c.dir, c.plane.dot(c.dir), c.thread, w, m_k);
      std::printf("[ sdf ] w %g, %s: max depth %.2f mm (fcl %.2f), closest to the mid-plane %.2f mm (fcl %.2f), "
                  "rebound %.2f m/s (fcl %.2f)\n",
                  w, c.name, 1e3 * sdf.max_depth, 1e3 * fcl.max_depth, 1e3 * sdf.min_progress, 1e3 * fcl.min_progress,
                  -sdf.v_end.dot(c.dir), -fcl.v_end.dot(c.dir));
      EXPECT_GT(sdf.min_progress, 0.0) << c.name << ": crossed the mid-plane";
      EXPECT_GT(fcl.min_progress, 0.0) << c.name << ": crossed the mid-plane (fcl)";
      if (w == 5000.0) {
        EXPECT_GT(fcl.max_depth, 0.002) << c.name << ": the throw must hit hard";
      }
      EXPECT_GT(fcl.max_depth, 0.2 * 26.0 / w) << c.name << ": the throw must reach the skin's depth u / w";
      EXPECT_LT(sdf.v_end.dot(c.dir), -1.0) << c.name << ": must bounce back";
      // The same rebound as the exact narrow phase (the impulse of the impact) within 1 %.
      EXPECT_NEAR(sdf.v_end.dot(c.dir), fcl.v_end.dot(c.dir), 0.01 * std::abs(fcl.v_end.dot(c.dir))) << c.name;
    }
}

TEST(MeshSdf, BadInput) {
  TriangleMesh open;
  open.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  open.triangles = {{0, 1, 2}};
  EXPECT_THROW(MeshSdf(open, 0.01, 0.05), std::invalid_argument);
  TriangleMesh flipped = Mavic();
  for (std::size_t k = 0; k < 12; ++k) std::swap(flipped.triangles[k][1], flipped.triangles[k][2]);  // the body box
  EXPECT_THROW(MeshSdf(flipped, 0.002, 0.05), std::invalid_argument);
  EXPECT_LT(ShellVolumes(flipped).front(), 0.0);
  EXPECT_THROW(MeshSdf(Mavic(), 1e-5, 0.05), std::invalid_argument);  // far too many nodes
  // Through the contact: a too-fine cell is a ConfigError naming contact.sdf_cell.
  NetModel net;
  net.num_nodes = 1;
  net.thread_radius = 0.0005;
  net.mass = {1e-3};
  net.inv_mass = {1e3};
  ContactParams p;
  p.narrow_phase = "sdf";
  p.sdf_cell = 1e-5;
  try {
    NetTargetContact c(net, Mavic(), p);
    ADD_FAILURE() << "no ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "contact.sdf_cell");
  }
}

}  // namespace
}  // namespace netcatch
