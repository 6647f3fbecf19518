// netcatch/net/envelope.h — the fast flying-envelope model of the paper (section V-D).
//
// Only the 4 corner masses are tracked. In the shooter frame S — inertial, fixed at the launch
// instant: origin at the muzzle, x_S along the launch axis, y_S = u = normalise(up x axis),
// z_S = w = axis x u (the folded-launch basis of DESIGN.md) — their trajectories c_i(t) sweep the
// flying envelope surface: at each time the net spans the quadrilateral c0 c1 c2 c3.
//
// Static test (the paper's): the envelope is decomposed into two convex sets,
//   A = convex hull of the corners over [0, t_close]   (the whole useful flight),
//   B = convex hull of the muzzle and the corners over [0, t_open]   (the net not yet open),
// and a target is capturable when it is inside A and outside B. t_open / t_close: the first and
// the last time the quadrilateral's area is at least `open_fraction` of its largest area.
//
// Time-of-flight test (netcatch's variant): the target moves as p(t) = p0 + v t in S during the
// flight; it is capturable when, within [t_open, t_close], the net's quadrilateral plane passes
// the target (its signed distance changes sign) at a point inside the quadrilateral.
//
// Tables add two tests of the net itself (envelope_table.h, issue 10): `rim`, the target inside
// the edge knots' polygon where the corner plane passes it, and `sheet`, inside the whole knot
// sheet's reach there. Why the second: the edge loop recoils through the net's centre in the last
// third of [t_open, t_close] (the drag-free default: every ray within ~0.1 m of the centre at
// 0.40 s, while the cloth still spans 0.2-0.6 m round it), so the rim test holds at targets the
// full net still wraps; the sheet's reach equals the loop's radius while the net is flat and open.
//
// Both are point-in-convex tests on precomputed data: no allocation, well under a microsecond.
// The corner tracks come from the full net (CornerTrackFromShot); lookup tables over launch
// conditions are built from them (issue 3).
#pragma once

#include <array>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "netcatch/net/net_config.h"
#include "netcatch/net/net_shot.h"

namespace netcatch {

/// Corner-mass positions in the shooter frame S at times since launch.
struct CornerTrack {
  std::vector<double> t;                           // s since launch, increasing
  std::vector<std::array<Eigen::Vector3d, 4>> c;   // m, in S; c0..c3 round the net
};

/// The rotation from S to world: columns x_S, y_S, z_S (the launch basis).
Eigen::Matrix3d ShooterFrame(const LaunchParams& launch);

/// Corner track of a full-net shot, in S (origin at launch.muzzle_position, inertial).
CornerTrack CornerTrackFromShot(const NetShotResult& shot, const LaunchParams& launch);

/// Area of the corner quadrilateral c0 c1 c2 c3 (corners in order round the net): half the norm of
/// the cross product of its diagonals (exact for a planar quadrilateral; for a warped one, the area
/// of its projection on the plane normal to that cross product). t_open / t_close use it.
inline double QuadArea(const std::array<Eigen::Vector3d, 4>& c) {
  return 0.5 * (c[2] - c[0]).cross(c[3] - c[1]).norm();
}

/// Point p inside the convex quadrilateral c (p on its plane; corners in order round it): every
/// edge's cross product with p one way along the diagonals' normal (a zero one counts as inside).
/// The time-of-flight test's crossing point (envelope.cc, envelope_table.cc).
inline bool InsideQuad(const std::array<Eigen::Vector3d, 4>& c, const Eigen::Vector3d& p) {
  const Eigen::Vector3d nrm = (c[2] - c[0]).cross(c[3] - c[1]);
  int sign = 0;
  for (int i = 0; i < 4; ++i) {
    const double s = (c[(i + 1) % 4] - c[i]).cross(p - c[i]).dot(nrm);
    const int sg = s > 0 ? 1 : (s < 0 ? -1 : 0);
    if (sg == 0) continue;
    if (sign == 0) sign = sg;
    if (sg != sign) return false;
  }
  return true;
}

/// A convex polytope as halfspaces n . x <= d (n unit).
class ConvexPolytope {
 public:
  /// Convex hull of points (at least 4, not coplanar). Throws std::invalid_argument otherwise.
  static ConvexPolytope Hull(const std::vector<Eigen::Vector3d>& points);
  bool Contains(const Eigen::Vector3d& p, double margin = 0) const;
  std::size_t num_faces() const { return d_.size(); }

 private:
  std::vector<Eigen::Vector3d> n_;
  std::vector<double> d_;
};

struct EnvelopeParams {
  double open_fraction = 0.5;  // - , quadrilateral area / its maximum that counts as open
  int hull_samples = 48;       // - , corner-track times used for each convex hull
};

class EnvelopeModel {
 public:
  EnvelopeModel(const CornerTrack& track, const EnvelopeParams& params = {});

  /// The paper's static test: p (m, in S) inside A and outside B.
  bool CapturableStatic(const Eigen::Vector3d& p_S) const;
  /// Time-of-flight test: target at p0 (m, in S) at launch moving at v (m/s, in S).
  /// Returns the flight time of the crossing (s) or a negative number when not capturable.
  double CaptureTimeOfFlight(const Eigen::Vector3d& p0_S, const Eigen::Vector3d& v_S) const;

  double t_open() const { return t_open_; }
  double t_close() const { return t_close_; }
  const ConvexPolytope& A() const { return A_; }
  const ConvexPolytope& B() const { return B_; }

 private:
  CornerTrack track_;
  std::size_t k_open_ = 0, k_close_ = 0;
  double t_open_ = 0, t_close_ = 0;
  ConvexPolytope A_, B_;
  std::vector<Eigen::Vector3d> normal_;  // the net's plane at each sample: unit normal (+x_S) ...
  std::vector<double> offset_;           // ... and n . centre
};

/// The stretch [lo, hi] (m) of ranges x in 0..30 m, sampled every 5 cm, at which the static test
/// holds for the point point_S(x) (m, in S); lo = hi = -1 when none. The gun axis is
/// point_S(x) = (x, 0, 0) (CapturableSpanOnAxis); aim.h's net centre path is another.
template <class F>
void CapturableSpan(const EnvelopeModel& env, F&& point_S, double& lo, double& hi) {
  lo = hi = -1;
  for (int k = 0; k <= 600; ++k) {
    const double x = 0.05 * k;
    if (env.CapturableStatic(point_S(x))) {
      if (lo < 0) lo = x;
      hi = x;
    }
  }
}

/// CapturableSpan on the launch axis itself. For reports and formation design.
inline void CapturableSpanOnAxis(const EnvelopeModel& env, double& lo, double& hi) {
  CapturableSpan(env, [](double x) { return Eigen::Vector3d(x, 0, 0); }, lo, hi);
}

/// The dwell before firing: fire once the target has been capturable for `dwell` seconds
/// without interruption (paper: 0.5 s).
class FireDecision {
 public:
  explicit FireDecision(double dwell = 0.5) : dwell_(dwell) {}
  /// Feeds the test result at time t (s, increasing); returns true when the net should be fired.
  bool Update(double t, bool capturable);
  void Reset() { since_ = -1; }

 private:
  double dwell_;
  double since_ = -1;  // time capturability began, or -1
};

}  // namespace netcatch
