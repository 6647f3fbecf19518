// The capture verdict. See capture.h.
#include "netcatch/net/capture.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace netcatch {

const char* OutcomeName(CaptureVerdict::Outcome o) {
  switch (o) {
    case CaptureVerdict::Outcome::kCaptured: return "captured";
    case CaptureVerdict::Outcome::kGrazed: return "grazed";
    case CaptureVerdict::Outcome::kMissed: return "missed";
  }
  return "?";
}

nlohmann::json CaptureVerdict::ToJson() const {
  return {{"outcome", OutcomeName(outcome)},
          {"first_contact_time", first_contact_time},
          {"contact_time", contact_time},
          {"contact_held", contact_held},
          {"enclosure_depth", enclosure_depth},
          {"approach_axis", {approach_axis.x(), approach_axis.y(), approach_axis.z()}},
          {"final_contacts", final_contacts},
          {"window_end", window_end},
          {"note", note}};
}

namespace {
double Cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}
// Distance from the origin to segment ab.
double SegmentDistance(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d d = b - a;
  const double len2 = d.squaredNorm();
  const double t = len2 > 0 ? std::clamp(-a.dot(d) / len2, 0.0, 1.0) : 0.0;
  return (a + t * d).norm();
}
}  // namespace

double SignedDepthInHull2D(std::vector<Eigen::Vector2d> pts) {
  if (pts.empty()) return -std::numeric_limits<double>::infinity();
  // Andrew's monotone chain: counter-clockwise hull without collinear points.
  std::sort(pts.begin(), pts.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  std::vector<Eigen::Vector2d> h(2 * pts.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    while (k >= 2 && Cross(h[k - 2], h[k - 1], pts[i]) <= 0) --k;
    h[k++] = pts[i];
  }
  for (std::size_t i = pts.size() - 1, lo = k + 1; i-- > 0;) {
    while (k >= lo && Cross(h[k - 2], h[k - 1], pts[i]) <= 0) --k;
    h[k++] = pts[i];
  }
  h.resize(k > 1 ? k - 1 : k);
  const std::size_t n = h.size();
  if (n == 1) return -h[0].norm();
  double dist = std::numeric_limits<double>::infinity();
  bool inside = n >= 3;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& a = h[i];
    const Eigen::Vector2d& b = h[(i + 1) % n];
    dist = std::min(dist, SegmentDistance(a, b));
    if (Cross(a, b, Eigen::Vector2d::Zero()) <= 0) inside = false;  // origin right of a CCW edge
  }
  return inside ? dist : -dist;
}

CaptureVerdict EvaluateCapture(const CaptureEvidence& e, const CaptureParams& p) {
  CaptureVerdict v;
  v.first_contact_time = e.first_contact_time;
  const std::size_t n = e.t.size();
  if (n == 0) return v;
  const bool any_contact = e.first_contact_time >= 0 ||
                           std::any_of(e.num_contacts.begin(), e.num_contacts.end(), [](int c) { return c > 0; });
  // The judgement time: the last output time at or before first contact + judge_delay.
  std::size_t kj = n - 1;
  if (e.first_contact_time >= 0) {
    const double tj = e.first_contact_time + p.judge_delay;
    while (kj > 0 && e.t[kj] > tj + 1e-12) --kj;
  }
  v.window_end = e.t[kj];
  for (std::size_t k = 1; k <= kj; ++k)
    if (e.num_contacts[k] > 0) v.contact_time += e.t[k] - e.t[k - 1];
  v.final_contacts = e.num_contacts[kj];
  if (!any_contact) {
    v.outcome = CaptureVerdict::Outcome::kMissed;
    return v;
  }
  // 1. Contact at every output time of [t_j - hold_time, t_j].
  v.contact_held = true;
  for (std::size_t k = kj + 1; k-- > 0 && e.t[k] >= v.window_end - p.hold_time - 1e-12;)
    if (e.num_contacts[k] <= 0) v.contact_held = false;
  // 2. Enclosure along the approach axis at t_j.
  v.approach_axis = e.approach_axis;
  Eigen::Vector3d a = e.approach_axis;
  if (a.norm() < 1e-12) a = Eigen::Vector3d::UnitX();
  a.normalize();
  const Eigen::Vector3d helper = std::fabs(a.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
  const Eigen::Vector3d e1 = helper.cross(a).normalized();
  const Eigen::Vector3d e2 = a.cross(e1);
  const double* nodes = e.nodes + kj * 3 * static_cast<std::size_t>(e.num_nodes);
  std::vector<Eigen::Vector2d> pts(e.num_nodes);
  for (int i = 0; i < e.num_nodes; ++i) {
    const Eigen::Vector3d d = Eigen::Map<const Eigen::Vector3d>(nodes + 3 * i) - e.target[kj];
    pts[i] = Eigen::Vector2d(d.dot(e1), d.dot(e2));
  }
  v.enclosure_depth = SignedDepthInHull2D(std::move(pts));
  v.outcome = v.contact_held && v.enclosure_depth >= p.enclosure_margin ? CaptureVerdict::Outcome::kCaptured
                                                                        : CaptureVerdict::Outcome::kGrazed;
  return v;
}

}  // namespace netcatch
