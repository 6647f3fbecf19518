// Net-target penalty contact: broad phase, FCL mid/narrow phase (triangle candidates), exact
// signed closest-point geometry and the force model documented in contact.h.
//
// This is the only translation unit that includes FCL (STACK.md: ~3.5 s of compile per TU);
// only the headers actually used are included, not fcl/fcl.h.
#include "netcatch/net/contact.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>
#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_request.h>
#include <fcl/narrowphase/collision_result.h>

#include "netcatch/net/mesh_sdf.h"

namespace netcatch {
namespace {

using Eigen::Vector3d;
// OBBRSS, not AABB: for non-oriented BVs fcl::collide copies the whole BVHModel on every call.
using Bv = fcl::OBBRSSd;

// Triangles FCL may report per primitive. A thread (at most a few decimetres) against a vehicle
// mesh of ~1k triangles overlaps far fewer; if the cap is hit the nearest may be missed.
constexpr int kMaxTrianglesPerPrimitive = 256;
// Largest clearance (m) a thread probed untouched but not proven clear keeps (SdfThread).
constexpr double kUntouchedTrust = 1e-4;
// Samples along a thread for the centroid of its penetration profile (see contact.h).
constexpr int kThreadSamples = 17;
// The sdf probe's branch and bound (ProbeSegment), in grid cells: intervals narrower than
// kBoundWidth are not split, nor those that cannot hold phi_h below the smallest value found
// less kBoundTolerance.
constexpr double kBoundWidth = 2.0;
constexpr double kBoundTolerance = 1.0;
// A contact counts as pierced (ContactResult::pierced) when d >= R - this: the exact narrow phase
// gives phi = 0 (d = R exactly) for a segment cutting a face; 1 nm absorbs round-off.
constexpr double kPierceTolerance = 1e-9;  // m

double Clamp01(double x) { return x < 0 ? 0 : (x > 1 ? 1 : x); }

// Closest point on triangle abc to p (Ericson, Real-Time Collision Detection, 5.1.5).
Vector3d ClosestPointOnTriangle(const Vector3d& p, const Vector3d& a, const Vector3d& b,
                                const Vector3d& c) {
  const Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + (d1 / (d1 - d3)) * ab;
  const Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + (d2 / (d2 - d6)) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

// Closest points of segments p1-q1 (parameter s) and p2-q2 (parameter t) (Ericson 5.1.9).
void ClosestSegmentSegment(const Vector3d& p1, const Vector3d& q1, const Vector3d& p2,
                           const Vector3d& q2, double& s, double& t) {
  constexpr double kEps = 1e-300;
  const Vector3d d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  if (a <= kEps && e <= kEps) {
    s = t = 0;
    return;
  }
  if (a <= kEps) {
    s = 0;
    t = Clamp01(f / e);
    return;
  }
  const double c = d1.dot(r);
  if (e <= kEps) {
    t = 0;
    s = Clamp01(-c / a);
    return;
  }
  const double b = d1.dot(d2);
  const double denom = a * e - b * b;
  s = denom > 0 ? Clamp01((b * f - c * e) / denom) : 0;
  t = (b * s + f) / e;
  if (t < 0) {
    t = 0;
    s = Clamp01(-c / a);
  } else if (t > 1) {
    t = 1;
    s = Clamp01((b - c) / a);
  }
}

// Unsigned closest points between the segment a-b and one triangle.
struct Closest {
  double dist = std::numeric_limits<double>::infinity();
  double t = 0;  // along the segment
  Vector3d s, q; // on the segment, on the triangle
};

// What the sdf narrow phase finds for one thread (see ProbeSegment).
struct SegmentProbe {
  bool clear = true;     // proven: phi_h >= R + K * clearance on the whole segment
  double clearance = 0;  // m, how far either end may move before contact is possible
  double t = 0;          // refined position of the smallest phi_h along the segment
  double phi = 0;        // m, phi_h there
  double centroid = 0;   // centroid of the sampled penetration profile (t when no sample penetrates)
  int samples = 0;       // interpolations made
};

// The geometry of one contacting primitive (body frame), whichever narrow phase found it.
struct Geometry {
  double t = 0;      // contact point along a thread, [0, 1] (0 for a node)
  double t_deep = 0; // the axis point the depth is measured at (nearest the surface), [0, 1]
  double depth = 0;  // m, penetration d = R - phi (> 0)
  Vector3d s_T, q_T, n_T;  // application point on the axis, surface point, normal (mesh into net)
  int triangle = -1;       // nearest triangle (exact geometry), -1 from the field
};

}  // namespace

struct NetTargetContact::Impl {
  // Triangle tables in the body frame.
  std::vector<Vector3d> a, b, c, normal;  // normal: unit outward, zero for a degenerate triangle
  Vector3d box_min, box_max;              // mesh bounds (m, body)
  Vector3d sphere_center;                 // bounding sphere (m, body)
  double sphere_radius = 0;
  // Diagnosis (issue 11 D3): NETCATCH_CONTACT_DUMP=<depth, m> prints to stderr the deepest contact
  // of every Compute call deeper than that (one comparison per call when unset; DumpDeepest).
  double dump_depth = std::numeric_limits<double>::infinity();
  long dump_calls = 0;

  fcl::BVHModel<Bv> bvh;
  fcl::Capsuled capsule{1, 1};
  fcl::Sphered sphere{1};
  fcl::CollisionRequestd request{kMaxTrianglesPerPrimitive, false};
  fcl::CollisionResultd result;

  // Reused per call.
  std::vector<int> tris;  // candidate triangles of the current primitive
  std::vector<Closest> closest;
  std::vector<int> near;  // of `tris`, those within R of the thread's axis (for the sampling)

  // Candidate cache per primitive (threads first, then nodes): the triangles FCL found for a
  // query primitive inflated by the skin, and the body-frame end points it was made at. While
  // neither end point has moved by more than the skin, the current primitive lies inside the
  // query one, so its triangles are a subset of the cached list (exact, not a heuristic).
  std::vector<std::vector<int>> cache_tris;
  std::vector<Vector3d> cache_a, cache_b;
  std::vector<char> cache_valid;

  // Clearance per primitive: a lower bound of (distance to the cached triangles) - R at the
  // body-frame end points clear_a/b. While the cached list is valid and neither end point has
  // moved by the clearance, every point of the axis is still farther than R from every
  // triangle it could touch (a segment point moves at most as far as its farther end point):
  // no contact, exactly, without looking at a triangle. -1: unknown.
  std::vector<double> clearance;
  std::vector<Vector3d> clear_a, clear_b;

  // Per-triangle bounding spheres (centroid, radius): a cheap lower bound of a primitive's
  // distance to a triangle, so exact closest points are computed only for those within R.
  std::vector<Vector3d> tri_center;
  std::vector<double> tri_radius;
  std::vector<int> kept;

  // The sdf narrow phase (contact.narrow_phase: sdf): the field, shared between all contacts on
  // the same mesh and cell, and the body-frame node positions of the current call.
  std::shared_ptr<const MeshSdf> sdf;
  std::vector<Vector3d> body;
  std::vector<long> body_stamp;  // body[i] is current when body_stamp[i] == stamp
  long stamp = 0;


  // Thread a-b (body frame) against the field with contact radius R. phi_h is sampled at
  // t_q = q / 16 (the exact path's profile samples) by bisection: an interval [q0, q1] whose lower
  // bound min(phi_h(t_q0), phi_h(t_q1)) - slope (q1 - q0) / 2 reaches R is split, one that stays
  // clear of R is not (none of its points penetrates, so its unsampled profile samples are zero).
  // slope bounds |d phi_h| per unit of q: kSlope |b - a|_1 / 16 (mesh_sdf.h). No interval left
  // at width 1 reaching R: the thread is clear, with the smallest lower bound giving the
  // clearance. Otherwise the deepest point is searched by branch and bound in every interval left
  // reaching R (below), then refined by a golden-section search next to the smallest value found.
  SegmentProbe ProbeSegment(const Vector3d& a_T, const Vector3d& b_T, double R) const {
    constexpr int Q = kThreadSamples - 1;
    const MeshSdf& f = *sdf;
    const Vector3d d = b_T - a_T;
    double ph[kThreadSamples];
    bool have[kThreadSamples] = {};
    SegmentProbe out;
    auto at = [&](int q) {
      if (!have[q]) {
        ph[q] = f.Distance(a_T + (static_cast<double>(q) / Q) * d);
        have[q] = true;
        ++out.samples;
      }
      return ph[q];
    };
    const double slope = MeshSdf::kSlope * d.lpNorm<1>() / Q;
    double lower = std::numeric_limits<double>::infinity();
    int hot[Q];  // the unit intervals [q, q + 1] whose bound reaches R
    int num_hot = 0;
    int stack[2 * (Q + 1)];
    int top = 0;
    stack[top++] = 0;
    stack[top++] = Q;
    while (top > 0) {
      const int q1 = stack[--top], q0 = stack[--top];
      const double lb = std::min(at(q0), at(q1)) - slope * 0.5 * (q1 - q0);
      if (lb >= R) {
        lower = std::min(lower, lb);
      } else if (q1 - q0 == 1) {
        hot[num_hot++] = q0;
      } else {
        const int m = (q0 + q1) / 2;
        stack[top++] = q0;
        stack[top++] = m;
        stack[top++] = m;
        stack[top++] = q1;
      }
    }
    if (num_hot == 0) {
      out.clearance = (lower - R) / MeshSdf::kLipschitz;
      return out;
    }
    out.clear = false;
    auto eval = [&](double t) {
      ++out.samples;
      return f.Distance(a_T + t * d);
    };
    // The deepest point is searched in every hot interval, not only next to the deepest profile
    // sample (issue 11: a 0.3 m corner thread resting lightly on the body near one end while a
    // rotor disc or an arm crossed it between two samples 19 mm apart elsewhere was reported
    // 0.2 mm deep; the crossing showed only once a sample fell inside, as a jump to d = R in one
    // step, and the thread had passed through). Branch and bound on phi_h's Lipschitz bound
    // (Piyavskii's one-dimensional global minimisation, Zh. Vychisl. Mat. 12, 1972): an interval is
    // bisected while its lower bound lies below the smallest value found less kBoundTolerance
    // cells and it is wider than kBoundWidth cells, so the reported minimum is within one cell of
    // phi_h's true minimum over the segment except inside intervals of kBoundWidth cells (a
    // 4 mm disc crossed by the axis holds a chord of >= 4 mm: at 2 cells of 1 mm a sample lies
    // inside it).
    double t_best = 0, phi_best = std::numeric_limits<double>::infinity(), w_best = 1.0 / Q;
    for (int q = 0; q <= Q; ++q)
      if (have[q] && ph[q] < phi_best) phi_best = ph[q], t_best = static_cast<double>(q) / Q;
    {
      const double h = f.cell(), len = d.norm();
      const double slope_t = slope * Q;  // per unit of t
      const double w_min = len > 0 ? kBoundWidth * h / len : 1.0, tol = kBoundTolerance * h;
      struct Interval { double t0, t1, f0, f1; };
      constexpr int kStack = 64;
      Interval iv[kStack];
      int n = 0;
      for (int k = 0; k < num_hot; ++k) {
        const int q = hot[k];
        iv[n++] = {static_cast<double>(q) / Q, static_cast<double>(q + 1) / Q, ph[q], ph[q + 1]};
      }
      while (n > 0) {
        const Interval c = iv[--n];
        const double w = c.t1 - c.t0;
        const double lb = std::min(c.f0, c.f1) - slope_t * 0.5 * w;
        if (lb >= R || lb >= phi_best - tol || w <= w_min) continue;
        const double tm = 0.5 * (c.t0 + c.t1), fm = eval(tm);
        if (fm < phi_best) phi_best = fm, t_best = tm, w_best = 0.5 * w;
        if (n + 2 > kStack) continue;  // (depth-first: at most num_hot + log2(1 / (Q w_min)) entries)
        iv[n++] = {c.t0, tm, c.f0, fm};
        iv[n++] = {tm, c.t1, fm, c.f1};
      }
    }
    // Golden-section search for the smallest sgn * phi_h over [t_c - w, t_c + w] (within [0, 1]).
    auto refine = [&](double t_c, double w, double phi_c, double sgn, double* t_out, double* phi_out) {
      constexpr double kInvPhi = 0.6180339887498949;
      double lo = std::max(0.0, t_c - w), hi = std::min(1.0, t_c + w);
      double x1 = hi - kInvPhi * (hi - lo), x2 = lo + kInvPhi * (hi - lo);
      double f1 = sgn * eval(x1), f2 = sgn * eval(x2);
      for (int it = 0; it < 8; ++it) {
        if (f1 < f2) {
          hi = x2;
          x2 = x1;
          f2 = f1;
          x1 = hi - kInvPhi * (hi - lo);
          f1 = sgn * eval(x1);
        } else {
          lo = x1;
          x1 = x2;
          f1 = f2;
          x2 = lo + kInvPhi * (hi - lo);
          f2 = sgn * eval(x2);
        }
      }
      *t_out = t_c;
      *phi_out = phi_c;
      if (sgn * *phi_out > f1) *t_out = x1, *phi_out = sgn * f1;
      if (sgn * *phi_out > f2) *t_out = x2, *phi_out = sgn * f2;
    };
    // The exact path's segment distance (contact.h): the signed distance of the axis point
    // nearest the surface — the nearest point when the thread is outside, 0 where it crosses the
    // surface, the shallowest point when it lies wholly inside.
    int shallowest = -1;
    bool outside_sample = phi_best >= 0;
    for (int q = 0; q <= Q; ++q) {
      if (!have[q]) {
        outside_sample = true;  // in a cleared interval: phi_h >= R there
        continue;
      }
      if (shallowest < 0 || ph[q] > ph[shallowest]) shallowest = q;
      outside_sample = outside_sample || ph[q] >= 0;
    }
    double t_min, phi_min;
    refine(t_best, w_best, phi_best, 1.0, &t_min, &phi_min);
    if (phi_min >= 0) {
      out.t = t_min;
      out.phi = phi_min;
    } else if (outside_sample) {
      // Crossing: bisect for phi_h = 0 between the deepest point and the nearest sample outside.
      int q_out = -1;
      double gap = 2;
      for (int q = 0; q <= Q; ++q)
        if ((!have[q] || ph[q] >= 0) && std::abs(static_cast<double>(q) / Q - t_min) < gap)
          q_out = q, gap = std::abs(static_cast<double>(q) / Q - t_min);
      double t_in = t_min, t_o = static_cast<double>(q_out) / Q;
      for (int it = 0; it < 12; ++it) {
        const double tm = 0.5 * (t_in + t_o);
        (eval(tm) < 0 ? t_in : t_o) = tm;
      }
      out.t = 0.5 * (t_in + t_o);
      out.phi = 0;
    } else {
      refine(static_cast<double>(shallowest) / Q, 1.0 / Q, ph[shallowest], -1.0, &out.t, &out.phi);
    }
    double wsum = 0, wt = 0;
    for (int q = 0; q <= Q; ++q)
      if (have[q] && ph[q] < R) {
        wsum += R - ph[q];
        wt += (R - ph[q]) * static_cast<double>(q) / Q;
      }
    out.centroid = wsum > 0 ? wt / wsum : out.t;
    return out;
  }

  // Outward unit normal of the field at p_T: its normalised gradient (the direction from the
  // bounding sphere's centre where the gradient vanishes, e.g. on a medial plane).
  Vector3d FieldNormal(const Vector3d& p_T, double* phi) const {
    Vector3d g;
    *phi = sdf->Distance(p_T, &g);
    const double len = g.norm();
    if (len > 1e-3) return g / len;
    const Vector3d r = p_T - sphere_center;
    return r.norm() > 0 ? Vector3d(r.normalized()) : Vector3d::UnitZ();
  }

  bool CacheCovers(int prim, const Vector3d& a_T, const Vector3d& b_T, double skin) const {
    return cache_valid[prim] && (a_T - cache_a[prim]).squaredNorm() <= skin * skin &&
           (b_T - cache_b[prim]).squaredNorm() <= skin * skin;
  }
  // The primitive (axis a-b, body frame) is still proven clear by its last clearance: it has not
  // moved that far and, for the exact geometry's clearance (a bound over the cached candidates),
  // the candidate list still covers it (the field's needs nothing more: phi_h is Lipschitz).
  bool Cleared(int prim, const Vector3d& a_T, const Vector3d& b_T, double skin) const {
    const double c2 = clearance[prim] * clearance[prim];
    return clearance[prim] > 0 && (a_T - clear_a[prim]).squaredNorm() < c2 &&
           (b_T - clear_b[prim]).squaredNorm() < c2 && (sdf || CacheCovers(prim, a_T, b_T, skin));
  }
  void SetClearance(int prim, const Vector3d& a_T, const Vector3d& b_T, double value) {
    clearance[prim] = value;
    clear_a[prim] = a_T;
    clear_b[prim] = b_T;
  }

  // The narrow phase of thread j (axis a-b, contact radius R): true with its geometry in g when it
  // penetrates. fcl: exact closest points on the FCL candidates; sdf: the field.
  bool Thread(int j, const Vector3d& a_T, const Vector3d& b_T, double R, double skin, ContactResult& res,
              Geometry* g) {
    if (Cleared(j, a_T, b_T, skin)) {
      ++res.clearance_skips;
      return false;
    }
    return sdf ? SdfThread(j, a_T, b_T, R, res, g) : ExactThread(j, a_T, b_T, R, skin, res, g);
  }
  // The same for node sphere `prim` (= num_threads + node) at p of radius Ri.
  bool Node(int prim, const Vector3d& p_T, double Ri, double skin, ContactResult& res, Geometry* g) {
    if (Cleared(prim, p_T, p_T, skin)) {
      ++res.clearance_skips;
      return false;
    }
    return sdf ? SdfNode(prim, p_T, Ri, res, g) : ExactNode(prim, p_T, Ri, skin, res, g);
  }

  bool ExactThread(int j, const Vector3d& a_T, const Vector3d& b_T, double R, double skin, ContactResult& res,
                   Geometry* g) {
    const Vector3d d_T = b_T - a_T;
    if (Candidates(j, a_T, b_T, R, skin)) ++res.narrow_phase_tests; else ++res.cache_hits;
    double lower = Prefilter(a_T, b_T, R);
    closest.clear();
    near.clear();
    for (int k : tris) {
      closest.push_back(SegmentTriangle(a_T, b_T, k));
      if (closest.back().dist < R) near.push_back(k);
      lower = std::min(lower, closest.back().dist);
    }
    if (near.empty()) {
      SetClearance(j, a_T, b_T, lower - R);
      return false;
    }
    clearance[j] = -1;
    const int m = Nearest();
    const Closest& cl = closest[m];
    double phi;
    Vector3d n_T;
    Signed(cl, tris[m], phi, n_T);
    const double depth = R - phi;
    if (depth <= 0) return false;
    // Contact position: centroid of the sampled penetration profile (even loading of a thread
    // lying flat), the exact closest point when no sample penetrates.
    double t = cl.t, wsum = 0, wt = 0;
    for (int q = 0; q < kThreadSamples; ++q) {
      const double tq = static_cast<double>(q) / (kThreadSamples - 1);
      const double dq = R - SignedDistanceToNear(a_T + tq * d_T);
      if (dq > 0) {
        wsum += dq;
        wt += dq * tq;
      }
    }
    if (wsum > 0) t = wt / wsum;
    g->t = t;
    g->t_deep = cl.t;
    g->triangle = tris[m];
    g->depth = depth;
    g->s_T = a_T + t * d_T;
    // The application point moves along the axis; keep the normal offset of the nearest pair.
    g->q_T = cl.q + (g->s_T - cl.s);
    g->n_T = n_T;
    return true;
  }

  bool ExactNode(int prim, const Vector3d& p_T, double Ri, double skin, ContactResult& res, Geometry* g) {
    if (Candidates(prim, p_T, p_T, Ri, skin)) ++res.narrow_phase_tests; else ++res.cache_hits;
    const double lower = Prefilter(p_T, p_T, Ri);
    if (tris.empty()) {
      SetClearance(prim, p_T, p_T, lower - Ri);
      return false;
    }
    closest.clear();
    for (int k : tris) closest.push_back(PointTriangle(p_T, k));
    const int m = Nearest();
    const Closest& cl = closest[m];
    if (cl.dist >= Ri) {  // also when inside: deeper than R is out of reach (contact.h)
      SetClearance(prim, p_T, p_T, std::min(lower, cl.dist) - Ri);
      return false;
    }
    clearance[prim] = -1;
    double phi;
    Vector3d n_T;
    Signed(cl, tris[m], phi, n_T);
    const double depth = Ri - phi;
    if (depth <= 0) return false;
    g->t = 0;
    g->triangle = tris[m];
    g->depth = depth;
    g->s_T = p_T;
    g->q_T = cl.q;
    g->n_T = n_T;
    return true;
  }

  // The sdf narrow phase (mesh_sdf.h): the geometry is the field's phi_h; a primitive's clearance
  // (phi_h - R) / K bounds how far it may move before it can touch (K the field's Lipschitz
  // constant), so one that has not moved that far costs no interpolation.
  bool SdfThread(int j, const Vector3d& a_T, const Vector3d& b_T, double R, ContactResult& res, Geometry* g) {
    ++res.narrow_phase_tests;
    const SegmentProbe pr = ProbeSegment(a_T, b_T, R);
    res.field_samples += pr.samples;
    if (pr.clear) {
      SetClearance(j, a_T, b_T, pr.clearance);
      return false;
    }
    const double depth = R - pr.phi;
    if (depth <= 0) {
      // Untouched, but not proven clear: the bound could not close every interval, yet the probe's
      // minimum (the deepest profile sample, refined) stays above R. The thread keeps the clearance
      // that minimum gives, (phi - R) / K, capped at kUntouchedTrust = 0.1 mm. While neither end
      // moves that far, phi_h at each point of the axis stays above its value at the old point
      // minus K x the move, so every profile sample stays >= R, the deepest one included. What the
      // skip can hide is a dip between samples that the probe would have refined once the deepest
      // sample moved next to it: the cap bounds that delay to 0.1 mm of motion relative to the
      // target (0.1 ms at 1 m/s, 1/50 of an output step), and the extra depth at first sight to
      // K x 0.1 mm = 0.17 mm (3 % of the 5.5 mm skin). Measured on the held centred capture
      // (sdf/multirate, 20000 rad/s, to its verdict): such threads, lying 0.1-6 mm off the
      // surface, took 72 % of the field samples; the skip cuts the shot's samples by 44 %. Without
      // the cap (up to 3.5 mm of motion unseen) or with a 0.5 mm cap, the sdf/substep centred capture
      // and its 1e-9 launch twins grazed on 2 of 4 (a lightly resting net loses its last contacts at
      // an output time); 0.1 and 0.25 mm kept all 4 captured, as without the skip (issue-11 notes).
      SetClearance(j, a_T, b_T, std::min((pr.phi - R) / MeshSdf::kLipschitz, kUntouchedTrust));
      return false;
    }
    clearance[j] = -1;
    const Vector3d d_T = b_T - a_T;
    const Vector3d s_min = a_T + pr.t * d_T;
    double phi_n;
    const Vector3d n_T = FieldNormal(s_min, &phi_n);
    ++res.field_samples;
    g->t = pr.centroid;
    g->t_deep = pr.t;
    g->depth = depth;
    g->s_T = a_T + g->t * d_T;
    g->q_T = s_min - pr.phi * n_T + (g->s_T - s_min);
    g->n_T = n_T;
    return true;
  }

  bool SdfNode(int prim, const Vector3d& p_T, double Ri, ContactResult& res, Geometry* g) {
    ++res.narrow_phase_tests;
    ++res.field_samples;
    double phi;
    const Vector3d n_T = FieldNormal(p_T, &phi);
    if (phi >= Ri) {
      SetClearance(prim, p_T, p_T, (phi - Ri) / MeshSdf::kLipschitz);
      return false;
    }
    clearance[prim] = -1;
    g->t = 0;
    g->depth = Ri - phi;
    g->s_T = p_T;
    g->q_T = p_T - phi * n_T;
    g->n_T = n_T;
    return true;
  }
  // Keeps in `tris` the triangles whose bounding sphere comes within R of segment a-b (a point
  // when a == b); returns the lower bound of the distance to the dropped ones (inf if none).
  double Prefilter(const Vector3d& a_T, const Vector3d& b_T, double R) {
    const Vector3d d = b_T - a_T;
    const double len2 = d.squaredNorm();
    double lower = std::numeric_limits<double>::infinity();
    kept.clear();
    for (int k : tris) {
      const Vector3d& ck = tri_center[k];
      const double u = len2 > 0 ? Clamp01((ck - a_T).dot(d) / len2) : 0.0;
      const double lb = (a_T + u * d - ck).norm() - tri_radius[k];
      if (lb < R)
        kept.push_back(k);
      else
        lower = std::min(lower, lb);
    }
    tris.swap(kept);
    return lower;
  }

  Closest PointTriangle(const Vector3d& p, int k) const {
    Closest out;
    out.q = ClosestPointOnTriangle(p, a[k], b[k], c[k]);
    out.s = p;
    out.t = 0;
    out.dist = (p - out.q).norm();
    return out;
  }

  Closest SegmentTriangle(const Vector3d& p0, const Vector3d& p1, int k) const {
    const Vector3d& n = normal[k];
    // Does the segment pierce the triangle?
    const double s0 = (p0 - a[k]).dot(n), s1 = (p1 - a[k]).dot(n);
    if ((s0 <= 0 && s1 >= 0) || (s0 >= 0 && s1 <= 0)) {
      if (s0 != s1) {
        const double t = s0 / (s0 - s1);
        const Vector3d x = p0 + t * (p1 - p0);
        if ((b[k] - a[k]).cross(x - a[k]).dot(n) >= 0 && (c[k] - b[k]).cross(x - b[k]).dot(n) >= 0 &&
            (a[k] - c[k]).cross(x - c[k]).dot(n) >= 0) {
          Closest out;
          out.dist = 0;
          out.t = t;
          out.s = x;
          out.q = x;
          return out;
        }
      }
    }
    // Otherwise the closest pair involves an end point or a triangle edge.
    Closest best = PointTriangle(p0, k);
    Closest e1 = PointTriangle(p1, k);
    e1.t = 1;
    if (e1.dist < best.dist) best = e1;
    const Vector3d* v[3] = {&a[k], &b[k], &c[k]};
    for (int e = 0; e < 3; ++e) {
      double s, u;
      const Vector3d& ea = *v[e];
      const Vector3d& eb = *v[(e + 1) % 3];
      ClosestSegmentSegment(p0, p1, ea, eb, s, u);
      const Vector3d ps = p0 + s * (p1 - p0), pq = ea + u * (eb - ea);
      const double d = (ps - pq).norm();
      if (d < best.dist) {
        best.dist = d;
        best.t = s;
        best.s = ps;
        best.q = pq;
      }
    }
    return best;
  }

  // Picks the nearest of `closest` (one per entry of `tris`), ties going to the triangle whose
  // face normal best explains the offset (closest point inside the face, not on a shared edge).
  // Returns its position in `tris`, or -1 when there is none.
  int Nearest() const {
    int best = -1;
    double best_dist = 0, best_align = 0;
    for (std::size_t m = 0; m < closest.size(); ++m) {
      const Closest& cl = closest[m];
      const double align =
          cl.dist > 0 ? std::abs((cl.s - cl.q).dot(normal[tris[m]])) / cl.dist : 1.0;
      const double tol = 1e-12 * (1.0 + best_dist);
      if (best < 0 || cl.dist < best_dist - tol ||
          (cl.dist <= best_dist + tol && align > best_align)) {
        best = static_cast<int>(m);
        best_dist = cl.dist;
        best_align = align;
      }
    }
    return best;
  }

  // Signed distance phi (> 0 outside) and normal (mesh into net) from one closest pair.
  void Signed(const Closest& cl, int k, double& phi, Vector3d& n) const {
    const Vector3d dir = cl.s - cl.q;
    if (cl.dist > 1e-14) {
      const bool outside = dir.dot(normal[k]) >= 0;
      phi = outside ? cl.dist : -cl.dist;
      n = (outside ? 1.0 : -1.0) * dir / cl.dist;
    } else {
      phi = 0;
      n = normal[k];
    }
  }

  // Signed distance of point p to the triangles `near` (nearest one's sign).
  double SignedDistanceToNear(const Vector3d& p) const {
    double best = std::numeric_limits<double>::infinity(), best_align = 0, phi = best;
    for (int k : near) {
      const Closest cl = PointTriangle(p, k);
      const double align =
          cl.dist > 0 ? std::abs((cl.s - cl.q).dot(normal[k])) / cl.dist : 1.0;
      const double tol = 1e-12 * (1.0 + (std::isfinite(best) ? best : 0.0));
      if (cl.dist < best - tol || (cl.dist <= best + tol && align > best_align)) {
        best = cl.dist;
        best_align = align;
        Vector3d n;
        Signed(cl, k, phi, n);
      }
    }
    return phi;
  }

  // Fills `tris` with the candidate triangles of primitive `prim` (body-frame axis a-b; a == b
  // for a sphere): from the cache when it still covers the primitive, else from fcl::collide with
  // the primitive inflated by `skin`. Returns true when FCL was called.
  bool Candidates(int prim, const Vector3d& a_T, const Vector3d& b_T, double R, double skin) {
    if (CacheCovers(prim, a_T, b_T, skin)) {
      tris.assign(cache_tris[prim].begin(), cache_tris[prim].end());
      return false;
    }
    const Vector3d d = b_T - a_T;
    const double len = d.norm();
    fcl::Transform3d tf = fcl::Transform3d::Identity();
    tf.translation() = 0.5 * (a_T + b_T);
    result.clear();
    if (len > 1e-12) {
      tf.linear() = Eigen::Quaterniond::FromTwoVectors(Vector3d::UnitZ(), d / len).toRotationMatrix();
      capsule.radius = R + skin;
      capsule.lz = len;
      capsule.computeLocalAABB();
      fcl::collide(&bvh, fcl::Transform3d::Identity(), &capsule, tf, request, result);
    } else {
      sphere.radius = R + skin;
      sphere.computeLocalAABB();
      fcl::collide(&bvh, fcl::Transform3d::Identity(), &sphere, tf, request, result);
    }
    tris.clear();
    clearance[prim] = -1;
    for (std::size_t m = 0; m < result.numContacts(); ++m) {
      const int k = static_cast<int>(result.getContact(m).b1);
      if (k >= 0 && k < static_cast<int>(normal.size()) && normal[k].squaredNorm() > 0)
        tris.push_back(k);
    }
    // A capped list may miss triangles: do not reuse it.
    cache_valid[prim] = skin > 0 && result.numContacts() < request.num_max_contacts;
    cache_a[prim] = a_T;
    cache_b[prim] = b_T;
    cache_tris[prim].assign(tris.begin(), tris.end());
    return true;
  }
};

NetTargetContact::NetTargetContact(const NetModel& net, const TriangleMesh& mesh,
                                   const ContactParams& params)
    : net_(&net), params_(params), radius_(net.thread_radius + params.thickness),
      impl_(std::make_unique<Impl>()) {
  if (mesh.triangles.empty()) throw std::invalid_argument("NetTargetContact: target mesh has no triangles");
  if (static_cast<int>(net.mass.size()) != net.num_nodes)
    throw std::invalid_argument("NetTargetContact: the net model has no node masses (needed by the contact law)");
  if (params.stiffness_mass > 0 && !(params.stiff_depth < radius_))
    throw ConfigError("contact.stiff_depth", FormatValue(params.stiff_depth),
                      "a depth below the contact radius R = net.thread_radius + contact.thickness = " +
                          FormatValue(radius_) + " m (the stiffened skin must start inside it)");
  node_radius_.assign(net.num_nodes, radius_);
  for (int c = 0; c < 4; ++c) {
    const int i = net.corner_node[c];
    if (net.num_nodes > net.num_knots && i >= 0 && i < net.num_nodes)
      node_radius_[i] = std::max(radius_, net.corner_radius + params.thickness);
  }
  const int nv = static_cast<int>(mesh.vertices.size());
  Impl& im = *impl_;
  if (const char* dump = std::getenv("NETCATCH_CONTACT_DUMP")) im.dump_depth = std::strtod(dump, nullptr);
  std::vector<fcl::Vector3d> points(mesh.vertices.begin(), mesh.vertices.end());
  std::vector<fcl::Triangle> triangles;
  triangles.reserve(mesh.triangles.size());
  for (const auto& t : mesh.triangles) {
    for (int i : t)
      if (i < 0 || i >= nv)
        throw std::invalid_argument("NetTargetContact: triangle index " + std::to_string(i) +
                                    " out of range [0, " + std::to_string(nv) + ")");
    const Vector3d &a = mesh.vertices[t[0]], &b = mesh.vertices[t[1]], &c = mesh.vertices[t[2]];
    Vector3d n = (b - a).cross(c - a);
    const double len = n.norm();
    n = len > 0 ? Vector3d(n / len) : Vector3d::Zero();
    im.a.push_back(a);
    im.b.push_back(b);
    im.c.push_back(c);
    im.normal.push_back(n);
    triangles.emplace_back(t[0], t[1], t[2]);
  }
  const AxisAlignedBox box = Bounds(mesh);
  im.box_min = box.min;
  im.box_max = box.max;
  im.sphere_center = 0.5 * (box.min + box.max);
  for (const auto& t : mesh.triangles)
    for (int i : t) im.sphere_radius = std::max(im.sphere_radius, (mesh.vertices[i] - im.sphere_center).norm());

  reach_ = im.sphere_radius + *std::max_element(node_radius_.begin(), node_radius_.end());
  im.bvh.beginModel(static_cast<int>(triangles.size()), nv);
  im.bvh.addSubModel(points, triangles);
  im.bvh.endModel();
  im.bvh.computeLocalAABB();
  im.tris.reserve(kMaxTrianglesPerPrimitive);
  im.closest.reserve(kMaxTrianglesPerPrimitive);
  im.near.reserve(kMaxTrianglesPerPrimitive);
  const int num_prims = net.num_threads() + net.num_nodes;
  im.cache_tris.resize(num_prims);
  im.cache_a.assign(num_prims, Vector3d::Zero());
  im.cache_b.assign(num_prims, Vector3d::Zero());
  im.cache_valid.assign(num_prims, 0);
  im.clearance.assign(num_prims, -1.0);
  im.clear_a.assign(num_prims, Vector3d::Zero());
  im.clear_b.assign(num_prims, Vector3d::Zero());
  for (std::size_t k = 0; k < im.a.size(); ++k) {
    const Vector3d ck = (im.a[k] + im.b[k] + im.c[k]) / 3.0;
    im.tri_center.push_back(ck);
    im.tri_radius.push_back(std::max({(im.a[k] - ck).norm(), (im.b[k] - ck).norm(), (im.c[k] - ck).norm()}));
  }
  im.kept.reserve(kMaxTrianglesPerPrimitive);
  im.result.clear();
  im.body.resize(net.num_nodes);
  im.body_stamp.assign(net.num_nodes, -1);
  if (params.narrow_phase == "sdf") {
    // The band holds every contact (the largest node radius) plus room for clearances.
    const double band = *std::max_element(node_radius_.begin(), node_radius_.end()) + 4 * params.sdf_cell;
    const long nodes = MeshSdf::GridNodes(mesh, params.sdf_cell, band);
    if (nodes > MeshSdf::kMaxNodes)
      throw ConfigError("contact.sdf_cell", FormatValue(params.sdf_cell),
                        "a cell giving at most " + std::to_string(MeshSdf::kMaxNodes) +
                            " distance-field nodes over the target mesh (this cell gives " + std::to_string(nodes) + ")");
    im.sdf = MeshSdf::Shared(mesh, params.sdf_cell, band);
  }
  contacts_.reserve(num_prims);  // Compute never allocates
}

NetTargetContact::~NetTargetContact() = default;
const Eigen::Vector3d& NetTargetContact::reach_center() const { return impl_->sphere_center; }
NetTargetContact::NetTargetContact(NetTargetContact&&) noexcept = default;
NetTargetContact& NetTargetContact::operator=(NetTargetContact&&) noexcept = default;

ContactResult NetTargetContact::Compute(const double* r, const double* v, const RigidPose& target,
                                        double* net_forces) {
  // Broad phase 1: the net's AABB against the target's bounding sphere (world).
  const Vector3d center_W = target.p_WT + target.R_WT * impl_->sphere_center;
  Vector3d lo = Eigen::Map<const Vector3d>(r), hi = lo;
  for (int i = 1; i < net_->num_nodes; ++i) {
    const Eigen::Map<const Vector3d> p(r + 3 * i);
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Vector3d gap = (lo - center_W).cwiseMax(center_W - hi).cwiseMax(0.0);
  if (gap.squaredNorm() > reach_ * reach_) {
    contacts_.clear();
    return ContactResult{};
  }
  return ComputeImpl(r, v, target, net_forces, nullptr, net_->num_threads(), nullptr,
                     params_.node_spheres ? net_->num_nodes : 0);
}

ContactResult NetTargetContact::ComputeSubset(const double* r, const double* v, const RigidPose& target,
                                              double* net_forces, const std::vector<int>& threads,
                                              const std::vector<int>& nodes) {
  return ComputeImpl(r, v, target, net_forces, threads.data(), static_cast<int>(threads.size()), nodes.data(),
                     params_.node_spheres ? static_cast<int>(nodes.size()) : 0);
}

void NetTargetContact::NearPrimitives(const double* r, const RigidPose& target, double margin,
                                      std::vector<int>* threads, std::vector<int>* nodes) const {
  const Impl& im = *impl_;
  const NetModel& net = *net_;
  threads->clear();
  nodes->clear();
  const Vector3d center_W = target.p_WT + target.R_WT * im.sphere_center;
  const double reach = reach_ + margin;
  const Eigen::Matrix3d R_TW = target.R_WT.transpose();
  auto outside_box = [&](const Vector3d& bmin, const Vector3d& bmax, double Rp) {
    return (bmin.array() > im.box_max.array() + Rp).any() || (bmax.array() < im.box_min.array() - Rp).any();
  };
  for (int j = 0; j < net.num_threads(); ++j) {
    const Eigen::Map<const Vector3d> a_W(r + 3 * net.ti[j]), b_W(r + 3 * net.tj[j]);
    const Vector3d ab = b_W - a_W;
    const double len2 = ab.squaredNorm();
    const double u = len2 > 0 ? Clamp01((center_W - a_W).dot(ab) / len2) : 0.0;
    if ((a_W + u * ab - center_W).squaredNorm() > reach * reach) continue;
    const Vector3d a_T = R_TW * (a_W - target.p_WT), b_T = R_TW * (b_W - target.p_WT);
    if (outside_box(a_T.cwiseMin(b_T), a_T.cwiseMax(b_T), radius_ + margin)) continue;
    threads->push_back(j);
  }
  if (!params_.node_spheres) return;
  for (int i = 0; i < net.num_nodes; ++i) {
    const Eigen::Map<const Vector3d> p_W(r + 3 * i);
    if ((p_W - center_W).squaredNorm() > reach * reach) continue;
    const Vector3d p_T = R_TW * (p_W - target.p_WT);
    if (outside_box(p_T, p_T, node_radius_[i] + margin)) continue;
    nodes->push_back(i);
  }
}

// Grid steps from knot i to the nearest corner knot (-1 for a corner mass itself).
static int CornerDistance(const NetModel& net, int i) {
  if (i >= net.num_knots) return -1;
  const int a = i / net.ns, b = i % net.ns, e = net.ns - 1;
  return std::min(a, e - a) + std::min(b, e - b);
}

static void DumpDeepest(const NetModel& net, const std::vector<NetContact>& contacts_, long calls, const double* r,
                        const double* v, const RigidPose& target, const ContactResult& res) {
  const NetContact* deep = nullptr;
  for (const NetContact& ct : contacts_)
    if (!deep || ct.depth > deep->depth) deep = &ct;
  if (!deep) return;
  auto tension = [&](int j) {
    const double len = (Eigen::Map<const Vector3d>(r + 3 * net.tj[j]) - Eigen::Map<const Vector3d>(r + 3 * net.ti[j])).norm();
    return std::max(0.0, net.k[j] * (len - net.l0[j]));
  };
  auto max_tension_at = [&](int i) {
    double tmax = 0;
    for (int j = 0; j < net.num_threads(); ++j)
      if (net.ti[j] == i || net.tj[j] == i) tmax = std::max(tmax, tension(j));
    return tmax;
  };
  const NetContact& ct = *deep;
  const int i = ct.node_i, j = ct.node_j;
  Vector3d v_net = Eigen::Map<const Vector3d>(v + 3 * i);
  if (j >= 0) v_net = (1 - ct.t) * v_net + ct.t * Eigen::Map<const Vector3d>(v + 3 * j);
  const Vector3d v_rel = v_net - (target.v_WT + target.w_WT.cross(ct.point_W - target.p_WT));
  std::fprintf(stderr,
               "contact_dump call %ld contacts %d pierced %d deepest %s %d nodes %d %d masses_g %.4g %.4g "
               "corner_dist %d %d t %.3f depth_mm %.4f m_eff_g %.4g fn_N %.5g vn_mps %.4g tension_N %.5g "
               "max_tension_at_ends_N %.5g %.5g\n",
               calls, res.num_contacts, res.pierced, ct.kind == NetContact::Kind::kThread ? "thread" : "node",
               ct.index, i, j, 1e3 * net.mass[i], j >= 0 ? 1e3 * net.mass[j] : 0.0, CornerDistance(net, i),
               j >= 0 ? CornerDistance(net, j) : -2, ct.t, 1e3 * ct.depth, 1e3 * ct.mass, ct.force_W.dot(ct.normal_W),
               v_rel.dot(ct.normal_W), ct.kind == NetContact::Kind::kThread ? tension(ct.index) : 0.0,
               max_tension_at(i), j >= 0 ? max_tension_at(j) : 0.0);
}

ContactResult NetTargetContact::ComputeImpl(const double* r, const double* v, const RigidPose& target,
                                            double* net_forces, const int* thread_list, int num_thread_list,
                                            const int* node_list, int num_node_list) {
  Impl& im = *impl_;
  const NetModel& net = *net_;
  const double R = radius_;
  ContactResult res;
  contacts_.clear();
  const Vector3d center_W = target.p_WT + target.R_WT * im.sphere_center;
  const double reach = reach_;
  const Eigen::Matrix3d R_TW = target.R_WT.transpose();
  ++im.stamp;
  // Body-frame node positions, each computed once per call (a knot ends up to 4 threads).
  auto body = [&](int i) -> const Vector3d& {
    if (im.body_stamp[i] != im.stamp) {
      im.body[i] = R_TW * (Eigen::Map<const Vector3d>(r + 3 * i) - target.p_WT);
      im.body_stamp[i] = im.stamp;
    }
    return im.body[i];
  };
  auto outside_box = [&](const Vector3d& bmin, const Vector3d& bmax, double Rp) {
    return (bmin.array() > im.box_max.array() + Rp).any() || (bmax.array() < im.box_min.array() - Rp).any();
  };

  // Applies the force model to one contact whose geometry (body frame) is known.
  auto apply = [&](NetContact& ct, const Geometry& g, const Vector3d& v_net) {
    ct.triangle = g.triangle;
    ct.depth = g.depth;
    ct.point_W = target.p_WT + target.R_WT * g.s_T;
    ct.surface_W = target.p_WT + target.R_WT * g.q_T;
    ct.normal_W = target.R_WT * g.n_T;
    const Vector3d arm = ct.point_W - target.p_WT;
    const Vector3d v_rel = v_net - (target.v_WT + target.w_WT.cross(arm));
    const double vn = v_rel.dot(ct.normal_W);
    const Vector3d vt = v_rel - vn * ct.normal_W;
    const double w = params_.frequency;
    double fn = ct.mass * w * (w * ct.depth + 2 * params_.damping_ratio * std::max(0.0, -vn));
    // The stiffened skin beyond d_s (header: m_k = max(m_eff, stiffness_mass)).
    if (ct.depth > params_.stiff_depth && params_.stiffness_mass > ct.mass)
      fn += (params_.stiffness_mass - ct.mass) * w * w * (ct.depth - params_.stiff_depth);
    const double vs = params_.friction_velocity;
    const Vector3d ft = (-params_.friction_coefficient * fn / std::sqrt(vt.squaredNorm() + vs * vs)) * vt;
    ct.force_W = fn * ct.normal_W + ft;
    res.force_W -= ct.force_W;
    res.torque_W -= arm.cross(ct.force_W);
    res.max_penetration = std::max(res.max_penetration, ct.depth);
    ++res.num_contacts;
  };

  // Threads: broad phase 2 (segment against the target's bounding sphere, world), broad phase 3
  // (the segment's box against the mesh box, body frame), then the narrow phase.
  const int nt = net.num_threads();
  for (int q = 0; q < num_thread_list; ++q) {
    const int j = thread_list ? thread_list[q] : q;
    const int i0 = net.ti[j], i1 = net.tj[j];
    const Eigen::Map<const Vector3d> a_W(r + 3 * i0), b_W(r + 3 * i1);
    const Vector3d ab = b_W - a_W;
    const double len2 = ab.squaredNorm();
    const double u = len2 > 0 ? Clamp01((center_W - a_W).dot(ab) / len2) : 0.0;
    if ((a_W + u * ab - center_W).squaredNorm() > reach * reach) continue;
    const Vector3d& a_T = body(i0);
    const Vector3d& b_T = body(i1);
    if (outside_box(a_T.cwiseMin(b_T), a_T.cwiseMax(b_T), R)) continue;
    ++res.broad_phase_candidates;
    Geometry g;
    if (!im.Thread(j, a_T, b_T, R, params_.candidate_skin, res, &g)) continue;
    NetContact ct;
    ct.kind = NetContact::Kind::kThread;
    ct.index = j;
    ct.node_i = i0;
    ct.node_j = i1;
    ct.t = g.t;
    ct.t_deep = g.t_deep;
    ct.mass = 1.0 / ((1 - g.t) * (1 - g.t) * net.inv_mass[i0] + g.t * g.t * net.inv_mass[i1]);
    const Vector3d v_net =
        (1 - g.t) * Eigen::Map<const Vector3d>(v + 3 * i0) + g.t * Eigen::Map<const Vector3d>(v + 3 * i1);
    apply(ct, g, v_net);
    if (g.depth >= R - kPierceTolerance) ++res.pierced;
    for (int x = 0; x < 3; ++x) {
      net_forces[3 * i0 + x] += (1 - g.t) * ct.force_W[x];
      net_forces[3 * i1 + x] += g.t * ct.force_W[x];
    }
    contacts_.push_back(ct);
  }

  // Node spheres: the same broad phase for a point.
  for (int q = 0; q < num_node_list; ++q) {
    const int i = node_list ? node_list[q] : q;
    const Eigen::Map<const Vector3d> p_W(r + 3 * i);
    if ((p_W - center_W).squaredNorm() > reach * reach) continue;
    const Vector3d& p_T = body(i);
    const double Ri = node_radius_[i];
    if (outside_box(p_T, p_T, Ri)) continue;
    ++res.broad_phase_candidates;
    Geometry g;
    if (!im.Node(nt + i, p_T, Ri, params_.candidate_skin, res, &g)) continue;
    NetContact ct;
    ct.kind = NetContact::Kind::kNode;
    ct.index = i;
    ct.node_i = i;
    ct.mass = net.mass[i];
    apply(ct, g, Eigen::Map<const Vector3d>(v + 3 * i));
    if (g.depth >= Ri - kPierceTolerance) ++res.pierced;
    for (int x = 0; x < 3; ++x) net_forces[3 * i + x] += ct.force_W[x];
    contacts_.push_back(ct);
  }
  ++im.dump_calls;
  if (res.max_penetration > im.dump_depth) DumpDeepest(net, contacts_, im.dump_calls, r, v, target, res);
  return res;
}

}  // namespace netcatch
