// The flying-envelope model (paper section V-D). See envelope.h.
#include "netcatch/net/envelope.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Geometry>

namespace netcatch {

Eigen::Matrix3d ShooterFrame(const LaunchParams& l) {
  const Eigen::Vector3d axis = Eigen::Vector3d(l.direction[0], l.direction[1], l.direction[2]).normalized();
  const Eigen::Vector3d up = std::fabs(axis.z()) > 0.99 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d u = up.cross(axis).normalized();
  const Eigen::Vector3d w = axis.cross(u);
  Eigen::Matrix3d R;
  R.col(0) = axis;
  R.col(1) = u;
  R.col(2) = w;
  return R;
}

CornerTrack CornerTrackFromShot(const NetShotResult& shot, const LaunchParams& launch) {
  const Eigen::Matrix3d R_WS = ShooterFrame(launch);
  const Eigen::Vector3d o(launch.muzzle_position[0], launch.muzzle_position[1], launch.muzzle_position[2]);
  CornerTrack tr;
  for (std::size_t k = 0; k < shot.trajectory.t.size(); ++k) {
    const double* p = shot.trajectory.at(k);
    std::array<Eigen::Vector3d, 4> c;
    for (int i = 0; i < 4; ++i) {
      const int n = shot.model.corner_node[i];
      c[i] = R_WS.transpose() * (Eigen::Vector3d(p[3 * n], p[3 * n + 1], p[3 * n + 2]) - o);
    }
    tr.t.push_back(shot.trajectory.t[k]);
    tr.c.push_back(c);
  }
  return tr;
}

ConvexPolytope ConvexPolytope::Hull(const std::vector<Eigen::Vector3d>& pts) {
  // Brute force over point triples (the inputs are a few dozen points): a triple spans a face
  // plane when every point lies on one side of it. Duplicate planes are merged.
  const std::size_t n = pts.size();
  if (n < 4) throw std::invalid_argument("ConvexPolytope::Hull needs at least 4 points");
  double scale = 0;
  for (const auto& p : pts) scale = std::max(scale, (p - pts[0]).norm());
  const double eps = 1e-9 * std::max(scale, 1e-12);
  ConvexPolytope h;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j)
      for (std::size_t k = j + 1; k < n; ++k) {
        Eigen::Vector3d nn = (pts[j] - pts[i]).cross(pts[k] - pts[i]);
        const double len = nn.norm();
        if (len < 1e-12 * scale * scale) continue;
        nn /= len;
        double d = nn.dot(pts[i]);
        bool above = false, below = false;
        for (std::size_t q = 0; q < n && !(above && below); ++q) {
          const double s = nn.dot(pts[q]) - d;
          above = above || s > eps;
          below = below || s < -eps;
        }
        if (above && below) continue;
        if (above) {  // every point at or below -n: flip so the hull is n . x <= d
          nn = -nn;
          d = -d;
        }
        bool duplicate = false;
        for (std::size_t f = 0; f < h.n_.size() && !duplicate; ++f)
          duplicate = h.n_[f].dot(nn) > 1 - 1e-12 && std::fabs(h.d_[f] - d) < eps;
        if (!duplicate) {
          h.n_.push_back(nn);
          h.d_.push_back(d);
        }
      }
  if (h.n_.size() < 4) throw std::invalid_argument("ConvexPolytope::Hull: the points are coplanar");
  return h;
}

bool ConvexPolytope::Contains(const Eigen::Vector3d& p, double margin) const {
  for (std::size_t f = 0; f < n_.size(); ++f)
    if (n_[f].dot(p) > d_[f] + margin) return false;
  return true;
}

namespace {

std::vector<Eigen::Vector3d> Sample(const CornerTrack& tr, std::size_t k0, std::size_t k1, int samples) {
  std::vector<Eigen::Vector3d> pts;
  const std::size_t span = k1 - k0;
  const int m = std::max(2, std::min<int>(samples, static_cast<int>(span) + 1));
  for (int s = 0; s < m; ++s) {
    const std::size_t k = k0 + static_cast<std::size_t>(std::llround(static_cast<double>(span) * s / (m - 1)));
    for (const auto& c : tr.c[k]) pts.push_back(c);
  }
  return pts;
}

}  // namespace

EnvelopeModel::EnvelopeModel(const CornerTrack& track, const EnvelopeParams& params) : track_(track) {
  if (track_.t.size() < 3) throw std::invalid_argument("EnvelopeModel needs a corner track of at least 3 samples");
  std::size_t k_max = 0;
  for (std::size_t k = 0; k < track_.t.size(); ++k)
    if (QuadArea(track_.c[k]) > QuadArea(track_.c[k_max])) k_max = k;
  const double a_open = params.open_fraction * QuadArea(track_.c[k_max]);
  k_open_ = k_max;
  while (k_open_ > 0 && QuadArea(track_.c[k_open_ - 1]) >= a_open) --k_open_;
  k_close_ = k_max;
  while (k_close_ + 1 < track_.t.size() && QuadArea(track_.c[k_close_ + 1]) >= a_open) ++k_close_;
  t_open_ = track_.t[k_open_];
  t_close_ = track_.t[k_close_];
  A_ = ConvexPolytope::Hull(Sample(track_, 0, k_close_, params.hull_samples));
  std::vector<Eigen::Vector3d> b = Sample(track_, 0, k_open_, params.hull_samples);
  b.push_back(Eigen::Vector3d::Zero());  // the muzzle
  B_ = ConvexPolytope::Hull(b);
  // The net's plane at each sample: normal along the diagonals' cross product, oriented along +x_S.
  for (const auto& c : track_.c) {
    Eigen::Vector3d nrm = (c[2] - c[0]).cross(c[3] - c[1]);
    if (nrm.x() < 0) nrm = -nrm;
    nrm = nrm.norm() > 0 ? Eigen::Vector3d(nrm.normalized()) : Eigen::Vector3d::UnitX();
    normal_.push_back(nrm);
    offset_.push_back(nrm.dot(0.25 * (c[0] + c[1] + c[2] + c[3])));
  }
}

bool EnvelopeModel::CapturableStatic(const Eigen::Vector3d& p) const { return A_.Contains(p) && !B_.Contains(p); }

double EnvelopeModel::CaptureTimeOfFlight(const Eigen::Vector3d& p0, const Eigen::Vector3d& v) const {
  // Signed distance of the target from the net's plane (positive ahead of the net, along the
  // plane normal oriented along +x_S), sampled at the track times of the capture window.
  // Planes precomputed at construction: distance = n . (p0 + v t) - n . centre.
  double prev = normal_[k_open_].dot(p0 + v * track_.t[k_open_]) - offset_[k_open_];
  for (std::size_t k = k_open_ + 1; k <= k_close_; ++k) {
    const double cur = normal_[k].dot(p0 + v * track_.t[k]) - offset_[k];
    if (prev > 0 && cur <= 0) {
      // Crossing between samples k-1 and k: interpolate the time, the quad and the target.
      const double a = prev / (prev - cur);
      const double t = track_.t[k - 1] + a * (track_.t[k] - track_.t[k - 1]);
      std::array<Eigen::Vector3d, 4> q;
      for (int i = 0; i < 4; ++i) q[i] = (1 - a) * track_.c[k - 1][i] + a * track_.c[k][i];
      return InsideQuad(q, p0 + v * t) ? t : -1.0;
    }
    prev = cur;
  }
  return -1.0;
}

bool FireDecision::Update(double t, bool capturable) {
  if (!capturable) {
    since_ = -1;
    return false;
  }
  if (since_ < 0) since_ = t;
  return t - since_ >= dwell_ - 1e-12;
}

}  // namespace netcatch
