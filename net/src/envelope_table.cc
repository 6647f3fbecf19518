// Envelope lookup tables: build from the full net, write/load, interpolate. See envelope_table.h.
#include "netcatch/net/envelope_table.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <numbers>
#include <set>
#include <sstream>
#include <stdexcept>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "netcatch/core/output.h"
#include "netcatch/net/net_shot.h"
#include "netcatch/net/opening.h"

namespace netcatch {

using Eigen::Vector3d;

namespace {

const char* const kAxisNames[EnvelopeTable::kAxes] = {"shooter_vx", "shooter_vy", "shooter_vz", "wind_x",
                                                      "axis_pitch_deg"};

// Keys a table's data does not depend on (the axes are stored; the rest are per-run settings).
bool HashExcluded(const std::string& key) {
  static const std::set<std::string> excluded = {
      "table.shooter_vx", "table.shooter_vy", "table.shooter_vz", "table.wind_x", "table.capture_fraction",
      "table.capture_fraction_times", "table.capture_fractions", "table.axis_pitch_deg", "table.rim_angles",
      "table.rim_margin",
      "launch.muzzle_position", "launch.direction", "launch.shooter_velocity", "net.wind", "seed",
      "solver.timeout", "output.nodes"};
  return excluded.count(key) > 0;
}

std::vector<FlatField> HashedFields(const EnvelopeBuildConfig& cfg) {
  std::vector<FlatField> rows;
  Flattener flat(rows);
  const_cast<EnvelopeBuildConfig&>(cfg).Visit(flat);
  std::vector<FlatField> kept;
  for (auto& r : rows)
    // launch.model (issue 9) at its default "folded" is the launch every table was built with before
    // the key existed: left out of the hash so those tables stay valid; any other model is hashed.
    // The same for solver.damping (issue 9) at its default "force".
    if (!HashExcluded(r.key) && !(r.key == "launch.model" && r.value == "folded") &&
        !(r.key == "solver.damping" && r.value == "force"))
      kept.push_back(r);
  return kept;
}

std::array<double, EnvelopeTable::kAxes> AxisValues(const LaunchConditions& c) {
  return {c.shooter_vx, c.shooter_vy, c.shooter_vz, c.wind_x, c.axis_pitch_deg};
}

// The grid cell of launch conditions x (EnvelopeTable::Interpolate) with V varying axes known at
// compile time: its 2^V nodes and multilinear weights. Per varying axis the lower node and the
// fraction, clamped at the grid's ends; bit b of corner m says whether varying axis b is at its
// upper node, and weight m = ((1 * x_0) * x_1) * ... with x_b = fr_b or 1 - fr_b, built prefix by
// prefix (the same products in the same order as one product per corner, with half the
// multiplications).
template <int B, int V>
void ExpandCell(const std::array<int, EnvelopeTable::kAxes>& vary_axis,
                const std::array<int, EnvelopeTable::kAxes>& stride, const std::array<double, EnvelopeTable::kAxes>& fr,
                int* node, double* wt) {
  if constexpr (B < V) {
    constexpr int n = 1 << B;  // (compile-time trip counts: every loop unrolls)
    const int st = stride[vary_axis[B]];
    const double up = fr[B], down = 1 - fr[B];
    for (int m = 0; m < n; ++m) {
      node[m + n] = node[m] + st;
      wt[m + n] = wt[m] * up;
      wt[m] = wt[m] * down;
    }
    ExpandCell<B + 1, V>(vary_axis, stride, fr, node, wt);
  }
}

template <int V>
void CellOf(const std::array<std::vector<double>, EnvelopeTable::kAxes>& axes,
            const std::array<int, EnvelopeTable::kAxes>& vary_axis, const std::array<int, EnvelopeTable::kAxes>& stride,
            const std::array<double, EnvelopeTable::kAxes>& x, int* node, double* wt) {
  int base = 0;
  std::array<double, EnvelopeTable::kAxes> fr{};
  for (int b = 0; b < V; ++b) {
    const int a = vary_axis[b];
    const auto& ax = axes[a];
    const int n = static_cast<int>(ax.size());
    int lo = 0;
    if (x[a] <= ax.front()) {
      fr[b] = 0;
    } else if (x[a] >= ax.back()) {
      lo = n - 2;
      fr[b] = 1;
    } else {
      // the last node at or below x (as upper_bound - 1; the axes are short)
      while (ax[lo + 1] <= x[a]) ++lo;
      fr[b] = (x[a] - ax[lo]) / (ax[lo + 1] - ax[lo]);
    }
    base += lo * stride[a];
  }
  node[0] = base;
  wt[0] = 1;
  ExpandCell<0, V>(vary_axis, stride, fr, node, wt);
}

// The grid's axes with an empty axis_pitch_deg resolved to the mount's pitch (a level pursuer).
std::array<std::vector<double>, EnvelopeTable::kAxes> ResolvedAxes(const EnvelopeTableSpec& t) {
  return {t.shooter_vx, t.shooter_vy, t.shooter_vz, t.wind_x,
          t.axis_pitch_deg.empty() ? std::vector<double>{t.mount_pitch_deg} : t.axis_pitch_deg};
}

// The corner quad's plane frame at one sample: centroid, unit normal along +x_S, e0 towards
// corner 0 in the plane, e1 = n x e0 (the rim's polar frame; envelope_table.h).
struct QuadFrame {
  Vector3d c, n, e0, e1;
};
// The frame in two halves (the decisions need only the first when bounds decide them): the
// centroid and unit normal ...
void FramePlane(const std::array<Vector3d, 4>& q, QuadFrame& f) {
  f.c = 0.25 * (q[0] + q[1] + q[2] + q[3]);
  f.n = (q[2] - q[0]).cross(q[3] - q[1]);
  if (f.n.x() < 0) f.n = -f.n;
  // (each squared norm once: norm() is sqrt(squaredNorm()) and normalized() divides by the same
  // sqrt, Eigen/src/Core/Dot.h, so the frame is bit for bit the one of norm() / normalized())
  const double zn = f.n.squaredNorm();
  f.n = zn > 0 ? Vector3d(f.n / std::sqrt(zn)) : Vector3d::UnitX();
}
// ... and the in-plane axes.
void FrameAxes(const std::array<Vector3d, 4>& q, QuadFrame& f) {
  Vector3d e = q[0] - f.c;
  e -= e.dot(f.n) * f.n;
  double ze = e.squaredNorm();
  if (std::sqrt(ze) < 1e-12) {
    e = f.n.unitOrthogonal();
    ze = e.squaredNorm();
  }
  f.e0 = ze > 0 ? Vector3d(e / std::sqrt(ze)) : e;
  f.e1 = f.n.cross(f.e0);
}
QuadFrame FrameOf(const std::array<Vector3d, 4>& q) {
  QuadFrame f;
  FramePlane(q, f);
  FrameAxes(q, f);
  return f;
}

// The rim's radii along `rays` directions from the frame's centre: the nearest crossing of the
// closed polygon `pts` (in S) projected on the plane, 0 where a ray meets none.
void RimRadii(const QuadFrame& f, const std::vector<Vector3d>& pts, int rays, double* out) {
  const std::size_t m = pts.size();
  std::vector<Eigen::Vector2d> p(m);
  for (std::size_t i = 0; i < m; ++i) p[i] = {(pts[i] - f.c).dot(f.e0), (pts[i] - f.c).dot(f.e1)};
  for (int j = 0; j < rays; ++j) {
    const double th = 2 * std::numbers::pi * j / rays;
    const Eigen::Vector2d d(std::cos(th), std::sin(th));
    double best = INFINITY;
    for (std::size_t i = 0; i < m; ++i) {
      const Eigen::Vector2d a = p[i], e = p[(i + 1) % m] - p[i];
      const double den = d.x() * e.y() - d.y() * e.x();  // d x e
      if (std::abs(den) < 1e-15) continue;
      // r d = a + s e  ->  r = (a x e) / (d x e), s = (a x d) / (d x e)
      const double r = (a.x() * e.y() - a.y() * e.x()) / den, s = (a.x() * d.y() - a.y() * d.x()) / den;
      if (r > 0 && s >= 0 && s <= 1) best = std::min(best, r);
    }
    out[j] = std::isfinite(best) ? best : 0.0;
  }
}

// The knot sheet's reach along `rays` directions from the frame's centre (envelope_table.h: the
// sheet): every mesh cell (knots (a, b), (a+1, b), (a+1, b+1), (a, b+1)) projected on the plane
// covers the stretch [r_lo, r_hi] of a ray between its outline's crossings (exact for a convex
// cell, its hull along the ray for a folded one); the reach is the end of the covered stretch
// that starts at the centre (0 when no cell covers the centre).
void SheetRadii(const QuadFrame& f, const double* x, int ns, int rays, double* out) {
  std::vector<Eigen::Vector2d> p(static_cast<std::size_t>(ns) * ns);
  for (int i = 0; i < ns * ns; ++i) {
    const Vector3d d = Vector3d(x[3 * i], x[3 * i + 1], x[3 * i + 2]) - f.c;
    p[i] = {d.dot(f.e0), d.dot(f.e1)};
  }
  std::vector<std::pair<double, double>> iv;
  iv.reserve(static_cast<std::size_t>(ns) * ns);
  for (int j = 0; j < rays; ++j) {
    const double th = 2 * std::numbers::pi * j / rays;
    const Eigen::Vector2d d(std::cos(th), std::sin(th));
    iv.clear();
    for (int a = 0; a + 1 < ns; ++a)
      for (int b = 0; b + 1 < ns; ++b) {
        const int q[4] = {a * ns + b, (a + 1) * ns + b, (a + 1) * ns + b + 1, a * ns + b + 1};
        double lo = INFINITY, hi = -INFINITY;
        for (int k = 0; k < 4; ++k) {
          const Eigen::Vector2d s0 = p[q[k]], e = p[q[(k + 1) % 4]] - p[q[k]];
          const double den = d.x() * e.y() - d.y() * e.x();
          if (std::abs(den) < 1e-15) continue;
          const double r = (s0.x() * e.y() - s0.y() * e.x()) / den, s = (s0.x() * d.y() - s0.y() * d.x()) / den;
          if (s >= 0 && s <= 1) {
            lo = std::min(lo, r);
            hi = std::max(hi, r);
          }
        }
        if (hi > lo && hi > 0) iv.push_back({lo, hi});
      }
    std::sort(iv.begin(), iv.end());
    double reach = 0;
    bool started = false;
    for (const auto& [lo, hi] : iv) {
      if (lo > reach + 1e-9) break;  // a gap (or, first, a centre no cell covers)
      if (!started && lo > 1e-9) break;
      started = true;
      reach = std::max(reach, hi);
    }
    out[j] = reach;
  }
}

}  // namespace

void EnvelopeBuildConfig::Validate() const {
  NetShotConfig::Validate();
  if (table.capture_fraction_times.size() != table.capture_fractions.size())
    throw ConfigError("table.capture_fractions", FormatValue(table.capture_fractions),
                      "as many values as table.capture_fraction_times (" +
                          std::to_string(table.capture_fraction_times.size()) + ")");
  for (std::size_t i = 1; i < table.capture_fraction_times.size(); ++i)
    if (!(table.capture_fraction_times[i] > table.capture_fraction_times[i - 1]))
      throw ConfigError("table.capture_fraction_times", FormatValue(table.capture_fraction_times),
                        "strictly increasing times");
  const auto axes = ResolvedAxes(table);
  for (double p : table.axis_pitch_deg)
    if (!(p > 0 && p < 89))
      throw ConfigError("table.axis_pitch_deg", FormatValue(table.axis_pitch_deg), "pitches in (0, 89) deg");
  if (table.rim_angles > 0 && table.rim_angles < 8)
    throw ConfigError("table.rim_angles", std::to_string(table.rim_angles), "0 (no rim) or at least 8 rays");
  for (int a = 0; a < EnvelopeTable::kAxes; ++a) {
    const auto& v = axes[a];
    const std::string key = std::string("table.") + kAxisNames[a];
    if (v.empty()) throw ConfigError(key, "[]", "at least one value");
    for (std::size_t i = 1; i < v.size(); ++i)
      if (!(v[i] > v[i - 1])) throw ConfigError(key, FormatValue(v), "strictly increasing values");
  }
}

const std::array<Vector3d, EnvelopeTable::kDirections>& EnvelopeTable::Directions() {
  static const std::array<Vector3d, kDirections> dirs = [] {
    std::array<Vector3d, kDirections> d;
    int n = 0;
    for (int x = -1; x <= 1; ++x)
      for (int y = -1; y <= 1; ++y)
        for (int z = -1; z <= 1; ++z)
          if (x || y || z) d[n++] = Vector3d(x, y, z).normalized();
    return d;
  }();
  return dirs;
}

LaunchParams TableLaunch(const EnvelopeBuildConfig& cfg, const LaunchConditions& c) {
  LaunchParams l = cfg.launch;
  const double p = c.axis_pitch_deg * std::numbers::pi / 180.0;
  l.muzzle_position = {0, 0, 0};
  l.direction = {std::cos(p), 0.0, -std::sin(p)};
  l.shooter_velocity = {c.shooter_vx, c.shooter_vy, c.shooter_vz};
  return l;
}

std::string EnvelopeTableHash(const EnvelopeBuildConfig& cfg) {
  std::uint64_t h = 1469598103934665603ULL;  // FNV-1a 64
  auto mix = [&](const std::string& s) {
    for (unsigned char ch : s) {
      h ^= ch;
      h *= 1099511628211ULL;
    }
  };
  mix("netcatch-envelope-table/" + std::to_string(EnvelopeTable::kFormatVersion) + "\n");
  for (const auto& r : HashedFields(cfg)) mix(r.key + "=" + r.value + "\n");
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

int EnvelopeTable::NumNodes(const EnvelopeBuildConfig& cfg) {
  int total = 1;
  for (const auto& a : ResolvedAxes(cfg.table)) total *= static_cast<int>(a.size());
  return total;
}

EnvelopeTable::Node EnvelopeTable::BuildNode(const EnvelopeBuildConfig& cfg, int node) {
  const auto axes = ResolvedAxes(cfg.table);
  const int total = NumNodes(cfg);
  if (node < 0 || node >= total)
    throw std::out_of_range("envelope table: node " + std::to_string(node) + " outside the grid's " +
                            std::to_string(total) + " nodes");
  // Row-major index -> per-axis indices (last axis fastest).
  std::array<int, kAxes> idx{};
  for (int a = kAxes - 1, rest = node; a >= 0; --a) {
    idx[a] = rest % static_cast<int>(axes[a].size());
    rest /= static_cast<int>(axes[a].size());
  }
  const LaunchConditions c{axes[0][idx[0]], axes[1][idx[1]], axes[2][idx[2]], axes[3][idx[3]], axes[4][idx[4]]};
  NetShotConfig shot = cfg;
  shot.launch = TableLaunch(cfg, c);
  shot.net.wind = {c.wind_x, 0.0, 0.0};
  shot.output.nodes = false;
  const NetShotResult r = SimulateNet(shot);
  if (!r.status.ok())
    throw std::runtime_error("envelope table: the shot at node " + std::to_string(node) + " ended with " +
                             r.status.name() + ": " + r.status.message);
  const CornerTrack track = CornerTrackFromShot(r, shot.launch);
  if (track.t.size() != OutputTimes(cfg.duration, cfg.output.rate_hz).size())
    throw std::runtime_error("envelope table: unexpected sample count");
  Node out;
  out.corners.reserve(track.c.size() * 12);
  for (const auto& q : track.c)
    for (const auto& p : q)
      for (int d = 0; d < 3; ++d) out.corners.push_back(p[d]);
  const int rays = cfg.table.rim_angles;
  if (rays > 0) {
    // The knot sheet's outer edge at every sample, in S (envelope_table.h: the rim).
    const std::vector<int> edge = EdgeLoop(r.model);
    const Eigen::Matrix3d R_WS = ShooterFrame(shot.launch);
    const Vector3d o(shot.launch.muzzle_position[0], shot.launch.muzzle_position[1], shot.launch.muzzle_position[2]);
    std::vector<Vector3d> pts(edge.size());
    std::vector<double> radii(rays);
    const int ns = r.model.ns;
    std::vector<double> knots(3 * static_cast<std::size_t>(ns) * ns);
    for (std::size_t k = 0; k < track.c.size(); ++k) {
      const double* x = r.trajectory.at(k);
      for (std::size_t i = 0; i < edge.size(); ++i)
        pts[i] = R_WS.transpose() * (Vector3d(x[3 * edge[i]], x[3 * edge[i] + 1], x[3 * edge[i] + 2]) - o);
      const QuadFrame fr = FrameOf(track.c[k]);
      RimRadii(fr, pts, rays, radii.data());
      out.rim.insert(out.rim.end(), radii.begin(), radii.end());
      // The sheet: every knot in S.
      for (int i = 0; i < ns * ns; ++i) {
        const Vector3d p = R_WS.transpose() * (Vector3d(x[3 * i], x[3 * i + 1], x[3 * i + 2]) - o);
        for (int d = 0; d < 3; ++d) knots[3 * i + d] = p[d];
      }
      SheetRadii(fr, knots.data(), ns, rays, radii.data());
      out.sheet.insert(out.sheet.end(), radii.begin(), radii.end());
    }
  }
  // t_open / t_close as in EnvelopeModel; the supports of A (corners over [0, t_close]) and B
  // (muzzle and corners over [0, t_open]).
  std::size_t k_max = 0;
  for (std::size_t k = 0; k < track.c.size(); ++k)
    if (QuadArea(track.c[k]) > QuadArea(track.c[k_max])) k_max = k;
  const double a_open = cfg.table.open_fraction * QuadArea(track.c[k_max]);
  std::size_t k_open = k_max, k_close = k_max;
  while (k_open > 0 && QuadArea(track.c[k_open - 1]) >= a_open) --k_open;
  while (k_close + 1 < track.c.size() && QuadArea(track.c[k_close + 1]) >= a_open) ++k_close;
  out.t_open = track.t[k_open];
  out.t_close = track.t[k_close];
  const auto& dirs = Directions();
  for (int n = 0; n < kDirections; ++n) {
    double hA = -1e300, hB = 0.0;  // B contains the muzzle (origin)
    for (std::size_t k = 0; k <= k_close; ++k)
      for (const auto& p : track.c[k]) {
        hA = std::max(hA, dirs[n].dot(p));
        if (k <= k_open) hB = std::max(hB, dirs[n].dot(p));
      }
    out.support_A[n] = hA;
    out.support_B[n] = hB;
  }
  return out;
}

EnvelopeTable EnvelopeTable::Assemble(const EnvelopeBuildConfig& cfg, const std::vector<Node>& nodes) {
  EnvelopeTable t;
  t.config_ = cfg;
  t.hash_ = EnvelopeTableHash(cfg);
  t.resolved_yaml_ = ToYaml(cfg);
  // solver.damping (issue 9) at its default "force" is left out of the table's config, as of its
  // hash: a table of the force law is written as before the key existed (the shipped files stay
  // current); reading a config without it gives the default.
  // ("  damping:" is solver.damping's line only: the other damping keys are damping_ratio.)
  if (cfg.solver.damping == "force") {
    const std::string line = "\n  damping: force\n";
    const std::size_t at = t.resolved_yaml_.find(line);
    if (at != std::string::npos) t.resolved_yaml_.erase(at + 1, line.size() - 1);
  }
  t.axes_ = ResolvedAxes(cfg.table);
  t.rim_angles_ = cfg.table.rim_angles;
  t.times_ = OutputTimes(cfg.duration, cfg.output.rate_hz);
  const std::size_t total = static_cast<std::size_t>(NumNodes(cfg)), ns = t.times_.size();
  if (nodes.size() != total)
    throw std::invalid_argument("envelope table: " + std::to_string(nodes.size()) + " nodes given, the grid has " +
                                std::to_string(total));
  for (std::size_t i = 0; i < total; ++i) {
    const Node& n = nodes[i];
    if (n.corners.size() != ns * 12 || n.rim.size() != ns * static_cast<std::size_t>(t.rim_angles_) ||
        n.sheet.size() != n.rim.size())
      throw std::invalid_argument("envelope table: node " + std::to_string(i) + " holds " +
                                  std::to_string(n.corners.size()) + " corner, " + std::to_string(n.rim.size()) +
                                  " rim and " + std::to_string(n.sheet.size()) + " sheet values, expected " +
                                  std::to_string(ns * 12) + ", " + std::to_string(ns * t.rim_angles_) + " and " +
                                  std::to_string(ns * t.rim_angles_));
    t.corners_.insert(t.corners_.end(), n.corners.begin(), n.corners.end());
    t.rim_.insert(t.rim_.end(), n.rim.begin(), n.rim.end());
    t.sheet_.insert(t.sheet_.end(), n.sheet.begin(), n.sheet.end());
    t.t_open_.push_back(n.t_open);
    t.t_close_.push_back(n.t_close);
    t.support_A_.insert(t.support_A_.end(), n.support_A.begin(), n.support_A.end());
    t.support_B_.insert(t.support_B_.end(), n.support_B.begin(), n.support_B.end());
  }
  t.has_sheet_ = t.rim_angles_ > 0;
  t.ComputePlanes();
  return t;
}

EnvelopeTable EnvelopeTable::Build(const EnvelopeBuildConfig& cfg, const std::function<void(int, int)>& progress) {
  const int total = NumNodes(cfg);
  std::vector<Node> nodes;
  nodes.reserve(total);
  for (int node = 0; node < total; ++node) {
    nodes.push_back(BuildNode(cfg, node));
    if (progress) progress(node + 1, total);
  }
  return Assemble(cfg, nodes);
}

void EnvelopeTable::ComputePlanes() {
  // The interpolation's index: strides of the row-major node order (last axis fastest) and the
  // axes with more than one node.
  int st = 1;
  for (int a = kAxes - 1; a >= 0; --a) {
    stride_[a] = st;
    st *= static_cast<int>(axes_[a].size());
  }
  varying_ = 0;
  for (int a = 0; a < kAxes; ++a)
    if (axes_[a].size() > 1) vary_axis_[varying_++] = a;
  const std::size_t ns = times_.size();
  // The cell's nodes m (bit b: varying axis b at its upper node) as offsets from its first node,
  // in nodes and in the elements of plane_, corners_, reach_ and ray_pairs_ (the crossing's rows).
  for (int a = 0; a < kAxes; ++a)
    inv_step_[a] = axes_[a].size() > 1 ? static_cast<double>(axes_[a].size() - 1) / (axes_[a].back() - axes_[a].front()) : 0.0;
  for (auto& o : cell_offsets_) o.fill(0);
  for (int m = 0; m < (1 << varying_); ++m) {
    std::ptrdiff_t off = 0;
    for (int b = 0; b < varying_; ++b)
      if ((m >> b) & 1) off += stride_[vary_axis_[b]];
    const std::ptrdiff_t per = off * static_cast<std::ptrdiff_t>(ns);
    cell_offsets_[0][m] = off;
    cell_offsets_[1][m] = 4 * per;
    cell_offsets_[2][m] = 12 * per;
    cell_offsets_[3][m] = 2 * per;
    cell_offsets_[4][m] = 2 * per * std::max(rim_angles_, 0);
  }
  plane_.assign(static_cast<std::size_t>(num_nodes()) * ns * 4, 0.0);
  for (int node = 0; node < num_nodes(); ++node)
    for (std::size_t k = 0; k < ns; ++k) {
      const double* c = corners_.data() + (node * ns + k) * 12;
      std::array<Vector3d, 4> q;
      for (int i = 0; i < 4; ++i) q[i] = Vector3d(c[3 * i], c[3 * i + 1], c[3 * i + 2]);
      Vector3d n = (q[2] - q[0]).cross(q[3] - q[1]);
      if (n.x() < 0) n = -n;
      const double len = n.norm();
      n = len > 0 ? Vector3d(n / len) : Vector3d::UnitX();
      double* p = plane_.data() + (node * ns + k) * 4;
      p[0] = n.x();
      p[1] = n.y();
      p[2] = n.z();
      p[3] = n.dot(0.25 * (q[0] + q[1] + q[2] + q[3]));
    }
  // The planes of every interpolation cell's 2^varying_ nodes side by side, per sample (the
  // crossing's distance: one contiguous block a sample), cells row-major over the varying axes.
  {
    const int N = 1 << varying_;
    std::size_t cells = 1;
    cell_stride_.fill(0);
    for (int b = varying_ - 1; b >= 0; --b) {
      cell_stride_[vary_axis_[b]] = static_cast<int>(cells);
      cells *= axes_[vary_axis_[b]].size() - 1;
    }
    plane_blocks_.assign(cells * ns * N * 4, 0.0);
    for (std::size_t cell = 0; cell < cells; ++cell) {
      std::ptrdiff_t node0 = 0;
      std::size_t rest = cell;
      for (int b = 0; b < varying_; ++b) {
        const int a = vary_axis_[b];
        const std::size_t lo = rest / static_cast<std::size_t>(cell_stride_[a]);
        rest %= static_cast<std::size_t>(cell_stride_[a]);
        node0 += static_cast<std::ptrdiff_t>(lo) * stride_[a];
      }
      for (std::size_t k = 0; k < ns; ++k)
        for (int m = 0; m < N; ++m)
          std::copy_n(plane_.data() + (static_cast<std::size_t>(node0 + cell_offsets_[0][m]) * ns + k) * 4, 4,
                      plane_blocks_.data() + ((cell * ns + k) * N + m) * 4);
    }
  }
  // Per sample step, over all nodes: how far the plane's normal turns and how little the plane
  // advances (the rim crossing's search, FallsEveryStep), as range tables: level j, entry k covers
  // the steps k .. k + 2^j - 1.
  step_max_ = 0;
  plane_reach_ = 0;
  std::vector<double> turn(ns, 0.0), advance(ns, 1e300);
  for (std::size_t k = 0; k + 1 < ns; ++k) {
    step_max_ = std::max(step_max_, times_[k + 1] - times_[k]);
    for (int node = 0; node < num_nodes(); ++node) {
      const double* p = plane_.data() + (node * ns + k) * 4;
      turn[k] = std::max(turn[k], std::sqrt((p[4] - p[0]) * (p[4] - p[0]) + (p[5] - p[1]) * (p[5] - p[1]) +
                                            (p[6] - p[2]) * (p[6] - p[2])));
      advance[k] = std::min(advance[k], p[7] - p[3]);
    }
  }
  step_turn_ = turn;
  step_advance_ = advance;
  for (std::size_t len = 2; len <= ns; len *= 2) {
    const std::size_t prev = step_turn_.size() - ns;
    for (std::size_t k = 0; k < ns; ++k) {
      const std::size_t k2 = std::min(ns - 1, k + len / 2);
      step_turn_.push_back(std::max(step_turn_[prev + k], step_turn_[prev + k2]));
      step_advance_.push_back(std::min(step_advance_[prev + k], step_advance_[prev + k2]));
    }
  }
  for (double x : plane_) plane_reach_ = std::max(plane_reach_, std::abs(x));
  // The planes at the last sample: a mean unit normal, the nodes' largest deviation from it and
  // their nearest offset (whether the net has passed a target by the end of the flight).
  end_normal_ = Vector3d::Zero();
  end_spread_ = 0;
  end_offset_ = 1e300;
  if (ns > 0 && num_nodes() > 0) {
    for (int node = 0; node < num_nodes(); ++node)
      end_normal_ += Eigen::Map<const Vector3d>(plane_.data() + (node * ns + ns - 1) * 4);
    end_normal_.normalize();
    for (int node = 0; node < num_nodes(); ++node) {
      const double* p = plane_.data() + (node * ns + ns - 1) * 4;
      end_spread_ = std::max(end_spread_, (Eigen::Map<const Vector3d>(p) - end_normal_).norm());
      end_offset_ = std::min(end_offset_, p[3]);
    }
  }
  // t_open over the nodes: where every interpolated t_open rounds to one sample, that sample.
  open_sample_ = -1;
  if (ns > 1 && num_nodes() > 0) {
    const auto [lo, hi] = std::minmax_element(t_open_.begin(), t_open_.end());
    const double dt = times_[1] - times_[0];
    const long k_lo = std::lround(*lo / dt * (1 - 1e-12)), k_hi = std::lround(*hi / dt * (1 + 1e-12));
    if (*lo >= 0 && k_lo == k_hi) open_sample_ = std::min(static_cast<long>(ns - 1), k_lo);
  }
  // Per node and sample k: the least and (negated) greatest radius over the rays at samples k and
  // k + 1 (the decision's bracket; k alone at the last sample), and per ray the radii at samples k
  // and k + 1 side by side (the decisions' loads; envelope_table.cc, RaysAt), rim and sheet; the
  // rays' directions (SectorOf), as the build's (RimRadii).
  ray_dir_.assign(2 * static_cast<std::size_t>(std::max(rim_angles_, 0)), 0.0);
  for (int j = 0; j < rim_angles_; ++j) {
    const double th = 2 * std::numbers::pi * j / rim_angles_;
    ray_dir_[2 * j] = std::cos(th);
    ray_dir_[2 * j + 1] = std::sin(th);
  }
  for (int w = 0; w < 2; ++w) {
    const std::vector<double>& radii = w == 0 ? rim_ : sheet_;
    reach_[w].clear();
    ray_pairs_[w].clear();
    if (rim_angles_ <= 0 || radii.empty()) continue;
    const std::size_t rays = static_cast<std::size_t>(rim_angles_), rows = radii.size() / rays;
    std::vector<double> lo(rows), hi(rows);
    for (std::size_t i = 0; i < rows; ++i) {
      const auto [l, h] = std::minmax_element(radii.begin() + i * rays, radii.begin() + (i + 1) * rays);
      lo[i] = *l;
      hi[i] = *h;
    }
    reach_[w].resize(2 * rows);
    ray_pairs_[w].resize(2 * rows * rays);
    for (std::size_t i = 0; i < rows; ++i) {
      const std::size_t next = (i + 1) % ns != 0 ? i + 1 : i;  // (i + 1 in the same node)
      reach_[w][2 * i] = std::min(lo[i], lo[next]);
      reach_[w][2 * i + 1] = -std::max(hi[i], hi[next]);
      for (std::size_t j = 0; j < rays; ++j) {
        ray_pairs_[w][2 * (i * rays + j)] = radii[i * rays + j];
        ray_pairs_[w][2 * (i * rays + j) + 1] = radii[next * rays + j];
      }
    }
  }
}

void EnvelopeTable::Write(const std::string& path) const {
  nlohmann::json j;
  j["format"] = "netcatch-envelope-table";
  j["version"] = kFormatVersion;
  j["hash"] = hash_;
  j["config"] = resolved_yaml_;
  nlohmann::json axes;
  // (a table without a pitch axis is written as before it existed: the shipped files stay current)
  const int written = config_.table.axis_pitch_deg.empty() ? kAxes - 1 : kAxes;
  for (int a = 0; a < written; ++a) axes[kAxisNames[a]] = axes_[a];
  j["axes"] = axes;
  j["axis_order"] = std::vector<std::string>(kAxisNames, kAxisNames + written);
  if (rim_angles_ > 0) j["rim_angles"] = rim_angles_;
  j["times"] = times_;
  nlohmann::json dirs = nlohmann::json::array();
  for (const auto& n : Directions()) dirs.push_back({n.x(), n.y(), n.z()});
  j["directions"] = dirs;
  nlohmann::json nodes = nlohmann::json::array();
  const std::size_t per = times_.size() * 12;
  for (int i = 0; i < num_nodes(); ++i) {
    nlohmann::json nd;
    nd["t_open"] = t_open_[i];
    nd["t_close"] = t_close_[i];
    nd["corners"] = std::vector<double>(corners_.begin() + i * per, corners_.begin() + (i + 1) * per);
    nd["support_A"] = std::vector<double>(support_A_.begin() + i * kDirections, support_A_.begin() + (i + 1) * kDirections);
    nd["support_B"] = std::vector<double>(support_B_.begin() + i * kDirections, support_B_.begin() + (i + 1) * kDirections);
    if (rim_angles_ > 0) {
      const std::size_t rn = times_.size() * rim_angles_;
      nd["rim"] = std::vector<double>(rim_.begin() + i * rn, rim_.begin() + (i + 1) * rn);
      if (has_sheet_) nd["sheet"] = std::vector<double>(sheet_.begin() + i * rn, sheet_.begin() + (i + 1) * rn);
    }
    nodes.push_back(nd);
  }
  j["nodes"] = nodes;
  WriteText(path, j.dump(1) + "\n");
}

EnvelopeTable EnvelopeTable::Load(const std::string& path, const EnvelopeBuildConfig* expected) {
  std::ifstream in(path);
  if (!in) throw ConfigError("envelope.table", path, "an existing envelope table file (netcatch envelope build)");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    throw ConfigError("envelope.table", path, std::string("a JSON envelope table: ") + e.what());
  }
  EnvelopeTable t;
  try {
    if (j.at("format") != "netcatch-envelope-table")
      throw ConfigError("envelope.table", path, "a netcatch envelope table (format netcatch-envelope-table)");
    if (j.at("version").get<int>() != kFormatVersion)
      throw ConfigError("envelope.table", path,
                        "table format version " + std::to_string(kFormatVersion) + " (this file has " +
                            std::to_string(j.at("version").get<int>()) + "; rebuild it)");
    t.resolved_yaml_ = j.at("config").get<std::string>();
    t.config_ = ReadConfig<EnvelopeBuildConfig>(YAML::Load(t.resolved_yaml_));
    t.hash_ = j.at("hash").get<std::string>();
    if (t.hash_ != EnvelopeTableHash(t.config_))
      throw ConfigError("envelope.table", path, "a consistent table (its hash does not match its own config)");
    for (int a = 0; a < kAxes; ++a)
      t.axes_[a] = (a == kAxes - 1 && !j.at("axes").contains(kAxisNames[a]))
                       ? std::vector<double>{t.config_.table.mount_pitch_deg}
                       : j.at("axes").at(kAxisNames[a]).get<std::vector<double>>();
    t.times_ = j.at("times").get<std::vector<double>>();
    t.rim_angles_ = j.value("rim_angles", 0);
    for (const auto& nd : j.at("nodes")) {
      t.t_open_.push_back(nd.at("t_open").get<double>());
      t.t_close_.push_back(nd.at("t_close").get<double>());
      const auto c = nd.at("corners").get<std::vector<double>>();
      const auto a = nd.at("support_A").get<std::vector<double>>();
      const auto b = nd.at("support_B").get<std::vector<double>>();
      if (c.size() != t.times_.size() * 12 || a.size() != kDirections || b.size() != kDirections)
        throw ConfigError("envelope.table", path, "a well-formed table (node array sizes)");
      t.corners_.insert(t.corners_.end(), c.begin(), c.end());
      t.support_A_.insert(t.support_A_.end(), a.begin(), a.end());
      t.support_B_.insert(t.support_B_.end(), b.begin(), b.end());
      if (t.rim_angles_ > 0) {
        const auto rim = nd.at("rim").get<std::vector<double>>();
        if (rim.size() != t.times_.size() * t.rim_angles_)
          throw ConfigError("envelope.table", path, "a well-formed table (rim array size)");
        t.rim_.insert(t.rim_.end(), rim.begin(), rim.end());
        // (tables written before the sheet existed have none: the sheet test is then refused)
        if (nd.contains("sheet")) {
          const auto sh = nd.at("sheet").get<std::vector<double>>();
          if (sh.size() != rim.size())
            throw ConfigError("envelope.table", path, "a well-formed table (sheet array size)");
          t.sheet_.insert(t.sheet_.end(), sh.begin(), sh.end());
        }
      }
    }
    std::size_t total = 1;
    for (const auto& ax : t.axes_) total *= ax.size();
    if (total != t.t_open_.size()) throw ConfigError("envelope.table", path, "a well-formed table (node count)");
    t.has_sheet_ = t.rim_angles_ > 0 && !t.sheet_.empty();
    if (t.has_sheet_ && t.sheet_.size() != t.rim_.size())
      throw ConfigError("envelope.table", path, "a well-formed table (a sheet on every node or on none)");
    t.ComputePlanes();
  } catch (const nlohmann::json::exception& e) {
    throw ConfigError("envelope.table", path, std::string("a well-formed envelope table: ") + e.what());
  }
  if (expected) {
    const std::string want = EnvelopeTableHash(*expected);
    if (want != t.hash_) {
      std::string diff;
      const auto mine = HashedFields(t.config_), theirs = HashedFields(*expected);
      for (const auto& a : theirs)
        for (const auto& b : mine)
          if (a.key == b.key && a.value != b.value)
            diff += (diff.empty() ? "" : ", ") + a.key + " = " + a.value + " (table: " + b.value + ")";
      throw ConfigError("envelope.table", path,
                        "a table built for these net and launch parameters (table hash " + t.hash_ + ", wanted " + want +
                            (diff.empty() ? "" : "; differing: " + diff) + "); rebuild it with netcatch envelope build");
    }
  }
  return t;
}

EnvelopeTable::Weights EnvelopeTable::Interpolate(const LaunchConditions& c) const {
  Weights w;
  w.n = 1 << varying_;
  const auto x = AxisValues(c);
  switch (varying_) {
    case 0: CellOf<0>(axes_, vary_axis_, stride_, x, w.node.data(), w.w.data()); break;
    case 1: CellOf<1>(axes_, vary_axis_, stride_, x, w.node.data(), w.w.data()); break;
    case 2: CellOf<2>(axes_, vary_axis_, stride_, x, w.node.data(), w.w.data()); break;
    case 3: CellOf<3>(axes_, vary_axis_, stride_, x, w.node.data(), w.w.data()); break;
    case 4: CellOf<4>(axes_, vary_axis_, stride_, x, w.node.data(), w.w.data()); break;
    default: CellOf<5>(axes_, vary_axis_, stride_, x, w.node.data(), w.w.data()); break;
  }
  return w;
}

bool EnvelopeTable::InGrid(const LaunchConditions& c) const {
  const auto x = AxisValues(c);
  for (int a = 0; a < kAxes; ++a)
    if (x[a] < axes_[a].front() - 1e-12 || x[a] > axes_[a].back() + 1e-12) return false;
  return true;
}

bool EnvelopeTable::CapturableStatic(const LaunchConditions& c, const Vector3d& p) const {
  const Weights w = Interpolate(c);
  const auto& dirs = Directions();
  // Outside B on some direction, and inside A on every direction.
  bool outside_B = false;
  for (int k = 0; k < kDirections && !outside_B; ++k) {
    double h = 0;
    for (int m = 0; m < w.n; ++m) h += w.w[m] * support_B_[w.node[m] * kDirections + k];
    outside_B = dirs[k].dot(p) > h;
  }
  if (!outside_B) return false;
  for (int k = 0; k < kDirections; ++k) {
    double h = 0;
    for (int m = 0; m < w.n; ++m) h += w.w[m] * support_A_[w.node[m] * kDirections + k];
    if (dirs[k].dot(p) > h) return false;
  }
  return true;
}

bool EnvelopeTable::InsideA(const LaunchConditions& c, const Vector3d& p) const {
  const Weights w = Interpolate(c);
  for (int k = 0; k < kDirections; ++k) {
    double h = 0;
    for (int m = 0; m < w.n; ++m) h += w.w[m] * support_A_[w.node[m] * kDirections + k];
    if (Directions()[k].dot(p) > h) return false;
  }
  return true;
}

bool EnvelopeTable::InsideB(const LaunchConditions& c, const Vector3d& p) const {
  const Weights w = Interpolate(c);
  for (int k = 0; k < kDirections; ++k) {
    double h = 0;
    for (int m = 0; m < w.n; ++m) h += w.w[m] * support_B_[w.node[m] * kDirections + k];
    if (Directions()[k].dot(p) > h) return false;
  }
  return true;
}

void EnvelopeTable::CornersAt(const Weights& w, std::size_t k, std::array<Vector3d, 4>& q) const {
  const std::size_t per = times_.size() * 12;
  for (auto& v : q) v.setZero();
  for (int m = 0; m < w.n; ++m) {
    const double* c = corners_.data() + w.node[m] * per + k * 12;
    for (int i = 0; i < 4; ++i) q[i] += w.w[m] * Vector3d(c[3 * i], c[3 * i + 1], c[3 * i + 2]);
  }
}

std::pair<double, double> EnvelopeTable::OpenCloseAt(const LaunchConditions& c) const {
  const Weights w = Interpolate(c);
  double o = 0, cl = 0;
  for (int m = 0; m < w.n; ++m) {
    o += w.w[m] * t_open_[w.node[m]];
    cl += w.w[m] * t_close_[w.node[m]];
  }
  return {o, cl};
}

double EnvelopeTable::CaptureFractionAt(double t) const {
  const auto& ts = config_.table.capture_fraction_times;
  const auto& ks = config_.table.capture_fractions;
  if (ks.empty()) return config_.table.capture_fraction;
  if (t <= ts.front()) return ks.front();
  if (t >= ts.back()) return ks.back();
  const std::size_t i = static_cast<std::size_t>(std::upper_bound(ts.begin(), ts.end(), t) - ts.begin()) - 1;
  const double f = (t - ts[i]) / (ts[i + 1] - ts[i]);
  return (1 - f) * ks[i] + f * ks[i + 1];
}

double EnvelopeTable::CaptureTimeOfFlight(const LaunchConditions& c, const Vector3d& p0, const Vector3d& v) const {
  return CaptureTimeOfFlight(c, p0, v, config_.table.capture_fraction, this);
}

double EnvelopeTable::CaptureTimeOfFlight(const LaunchConditions& c, const Vector3d& p0, const Vector3d& v,
                                          double kappa) const {
  return CaptureTimeOfFlight(c, p0, v, kappa, nullptr);
}

double EnvelopeTable::CaptureTimeOfFlight(const LaunchConditions& c, const Vector3d& p0, const Vector3d& v,
                                          double kappa_const, const EnvelopeTable* by_time) const {
  const Weights w = Interpolate(c);
  double to = 0, tc = 0;
  for (int m = 0; m < w.n; ++m) {
    to += w.w[m] * t_open_[w.node[m]];
    tc += w.w[m] * t_close_[w.node[m]];
  }
  const double dt = times_[1] - times_[0];
  const std::size_t ko = static_cast<std::size_t>(std::lround(to / dt));
  const std::size_t kc = std::min(times_.size() - 1, static_cast<std::size_t>(std::lround(tc / dt)));
  if (kc <= ko) return -1;
  // Signed distance of the target ahead of the net at sample k: the weighted mean of its distance
  // from each node's plane (unit normal along +x_S through the quad's centroid, precomputed).
  const std::size_t ns = times_.size();
  auto dist = [&](std::size_t k) {
    const Vector3d x = p0 + v * times_[k];
    double s = 0;
    for (int m = 0; m < w.n; ++m) {
      const double* pl = plane_.data() + (w.node[m] * ns + k) * 4;
      s += w.w[m] * (pl[0] * x.x() + pl[1] * x.y() + pl[2] * x.z() - pl[3]);
    }
    return s;
  };
  // The net overtakes the target once (it flies at ~20 m/s, targets at <= 6 m/s): bisect for the
  // first sample at or behind the plane.
  const double d_open = dist(ko);
  if (d_open <= 0 || dist(kc) > 0) return -1;
  std::size_t a = ko, b = kc;  // dist(a) > 0 >= dist(b)
  double da = d_open, db = 0;
  while (b - a > 1) {
    const std::size_t mid = (a + b) / 2;
    const double dm = dist(mid);
    if (dm > 0) {
      a = mid;
      da = dm;
    } else {
      b = mid;
    }
  }
  db = dist(b);
  const double f = da / (da - db);
  const double t = times_[a] + f * (times_[b] - times_[a]);
  std::array<Vector3d, 4> qa, q;
  CornersAt(w, a, qa);
  CornersAt(w, b, q);
  std::array<Vector3d, 4> qt;
  Vector3d centre = Vector3d::Zero();
  for (int i = 0; i < 4; ++i) {
    qt[i] = (1 - f) * qa[i] + f * q[i];
    centre += 0.25 * qt[i];
  }
  const double kappa = by_time ? by_time->CaptureFractionAt(t) : kappa_const;
  for (int i = 0; i < 4; ++i) qt[i] = centre + kappa * (qt[i] - centre);
  return InsideQuad(qt, p0 + v * t) ? t : -1.0;
}

// The table's rows as the rim / sheet crossing reads them (a friend of EnvelopeTable: read in
// place, not copied into each decision's arguments). Layouts: corners_ [node][sample][12];
// times_; ray_dir_ [ray][2] (cos, sin of 2 pi j / rays); step_turn_ / step_advance_ (range
// tables, FallsEveryStep); axes_, inv_step_, cell_stride_ (CellWeights); plane_blocks_
// [cell][sample][m][4] (each cell's nodes' planes side by side); cell_offsets_ (the cell's nodes m
// as offsets from its first node: nodes, then elements of plane_, corners_, reach_, ray_pairs_).
struct EnvelopeTableRows {
  const EnvelopeTable* t;
  const double* corners() const { return t->corners_.data(); }
  const double* times() const { return t->times_.data(); }
  std::size_t ns() const { return t->times_.size(); }
  int rays() const { return t->rim_angles_; }
  const double* ray_dir() const { return t->ray_dir_.data(); }
  const double* turn() const { return t->step_turn_.data(); }
  const double* advance() const { return t->step_advance_.data(); }
  double step_max() const { return t->step_max_; }
  double plane_reach() const { return t->plane_reach_; }
  const Vector3d& end_normal() const { return t->end_normal_; }
  double end_spread() const { return t->end_spread_; }
  double end_offset() const { return t->end_offset_; }
  const std::array<std::vector<double>, EnvelopeTable::kAxes>* axes() const { return &t->axes_; }
  const double* inv_step() const { return t->inv_step_.data(); }
  const int* cell_stride() const { return t->cell_stride_.data(); }
  const double* plane_blocks() const { return t->plane_blocks_.data(); }
  const std::ptrdiff_t* cell_nodes() const { return t->cell_offsets_[0].data(); }
  const std::ptrdiff_t* cell_corners() const { return t->cell_offsets_[2].data(); }
  const std::ptrdiff_t* cell_reach() const { return t->cell_offsets_[3].data(); }
  const std::ptrdiff_t* cell_pairs() const { return t->cell_offsets_[4].data(); }
  const std::array<int, EnvelopeTable::kAxes>* vary_axis() const { return &t->vary_axis_; }
  const std::array<int, EnvelopeTable::kAxes>* stride() const { return &t->stride_; }
  const double* t_open() const { return t->t_open_.data(); }
  long open_sample() const { return t->open_sample_; }
};

namespace {
// The rim / sheet crossing with N interpolation nodes known at compile time (N = 2^varying axes):
// the loops over the nodes unroll and the per-node row pointers are taken once per decision.
// Since 2026-12-25 (sitting 12) not bit for bit the straightforward code (the reference of
// envelope_table_test.cc), but the same quantities summed in another order: the target's distance
// ahead of the net is the distance from the interpolated plane sum_m w_m (n_m, d_m) — one
// four-lane sum per sample — instead of the weighted sum of the 16 nodes' distances; the radius
// is (1 - g) R(j0) + g R(j1) with R(j) = sum_m w_m ((1 - f) r_m(a, j) + f r_m(b, j)). Equal in exact
// arithmetic (the distance is linear in the plane, the radius bilinear), so every value is the
// reference's within ~1e-15 relative, the search's bracket the same except where a distance at a
// sample is within that of 0 (then either bracket gives the same time), and a decision the same
// except where rho + margin - r is within rounding (EnvelopeTable.RimCrossingIsTheReferenceToRounding).
// One decision's arguments: the table's rows, the radii asked for and the decision's.
struct CrossingData : EnvelopeTableRows {
  const double* rim = nullptr;    // [node][sample][ray][2]: the rim's radius at samples k and k + 1 (or nullptr)
  const double* sheet = nullptr;  // likewise the sheet's (or nullptr)
  // A decision (decide_radii non-null, in the layout of `rim`): fire when rho + margin <= the
  // radius; reach: [node][sample][2] its least and (negated) greatest radius over the rays at
  // samples k and k + 1.
  const double* decide_radii = nullptr;
  const double* reach = nullptr;
  double margin = 0;
};

// The slack of every bound below: far above the rounding of the quantities bounded (sums of <= 32
// products of values <= |x|_max + |d|_max: ~1e-14 relative) and far below their scale (m).
double Slack(double scale) { return 1e-9 + 1e-12 * scale; }

// True when the target's distance ahead of the net's plane provably falls by more than its
// rounding error at every step from sample lo to hi. Per node m, with the sample's plane
// (n_m(k), d_m(k)) and the target at x(k) = p0 + v t_k (exact algebra):
//   t_m(k+1) - t_m(k) = (n_m(k+1) - n_m(k)) . x(k+1) + n_m(k) . (x(k+1) - x(k)) - (d_m(k+1) - d_m(k))
//                     <= turn |x|_max + |v| step_max - advance,
// with turn the largest and advance the least over the nodes and the steps lo..hi-1; the
// interpolated distance is a convex combination of the t_m.
bool FallsEveryStep(const CrossingData& d, std::size_t lo, std::size_t hi, const Vector3d& p0, const Vector3d& v) {
  // (|.|_1 >= |.|_2: no square roots)
  const double vn = v.lpNorm<1>();
  const double x_max = (p0.lpNorm<1>() + vn * d.times()[d.ns() - 1]) * (1 + 1e-12) + 1e-12;
  const std::size_t len = hi - lo, level = static_cast<std::size_t>(std::bit_width(len)) - 1;
  const std::size_t at = level * d.ns(), k2 = hi - (std::size_t{1} << level);
  const double turn = std::max(d.turn()[at + lo], d.turn()[at + k2]);
  const double advance = std::min(d.advance()[at + lo], d.advance()[at + k2]);
  const double drift = vn * d.step_max() * (1 + 1e-12) + 1e-12 * x_max + Slack(x_max + d.plane_reach());
  return turn * (1 + 1e-12) * x_max + drift < advance;  // (NaN: false)
}

// True when the target is provably behind every node's plane at the last sample (so the
// interpolated distance there is negative): t_m = n_m . x - d_m <= n . x + |n_m - n| |x| - d_min.
bool BehindAtEnd(const CrossingData& d, const Vector3d& p0, const Vector3d& v) {
  const Vector3d x = p0 + v * d.times()[d.ns() - 1];
  const double xn = x.lpNorm<1>();  // (>= |x|)
  return d.end_normal().dot(x) + d.end_spread() * (1 + 1e-12) * xn - d.end_offset() +
             Slack(xn + d.plane_reach()) < 0;  // (NaN: false)
}

// Lanes of two / four doubles (GCC / clang vector extensions): each lane's arithmetic is scalar
// IEEE; where the CPU lacks AVX the compiler splits the four-lane operations into SSE2 pairs (the
// same per-lane operations, hence the same bits on either path: no fused multiply-add, which
// target("avx") does not enable). Never passed by value across a call (the wrappers below are
// flattened): no ABI change.
using V2 = double __attribute__((vector_size(16)));
using V4 = double __attribute__((vector_size(32)));

// sum_m wt[m] row_m[0 .. 4 L) into acc (L four-lane groups: L independent sums), row_m = row0 + off[m].
template <int N, int L>
inline void WeightedRows(const double* row0, const std::ptrdiff_t* off, const double* wt, V4* acc) {
  V4 s[L];
  for (int i = 0; i < L; ++i) s[i] = V4{0, 0, 0, 0};
#pragma GCC unroll 32
  for (int m = 0; m < N; ++m) {
    const V4 w = {wt[m], wt[m], wt[m], wt[m]};
    const double* r = row0 + off[m];
    for (int i = 0; i < L; ++i) {
      V4 x;
      std::memcpy(&x, r + 4 * i, sizeof x);
      s[i] += w * x;
    }
  }
  for (int i = 0; i < L; ++i) acc[i] = s[i];
}

// The radius along rays j0 and j1 at the crossing (fraction f of the way from sample a to a + 1):
// R(j) = sum_m wt[m] ((1 - f) r_m(a, j) + f r_m(a + 1, j)), from the pairs [sample k][ray][k, k + 1]
// of row_m = row0 + off[m] (sample a), two rays at a time (one four-lane product per node).
template <int N>
inline void RaysAt(const double* row0, const std::ptrdiff_t* off, const double* wt, int j0, int j1, double f,
                   double& r0, double& r1) {
  V4 s0 = {0, 0, 0, 0}, s1 = s0;
#pragma GCC unroll 32
  for (int m = 0; m < N; ++m) {
    const double* p = row0 + off[m];
    V2 x0, x1;
    std::memcpy(&x0, p + 2 * j0, sizeof x0);
    std::memcpy(&x1, p + 2 * j1, sizeof x1);
    const V4 x = __builtin_shufflevector(x0, x1, 0, 1, 2, 3);
    const V4 w = {wt[m], wt[m], wt[m], wt[m]};
    if (m & 1)
      s1 += w * x;
    else
      s0 += w * x;
  }
  const V4 r = s0 + s1;
  r0 = (1 - f) * r[0] + f * r[1];
  r1 = (1 - f) * r[2] + f * r[3];
}

// The ray sector of in-plane direction (u, s) without atan2: the j with 2 pi j / rays <= theta <
// 2 pi (j + 1) / rays (to rounding at the sector's edges), by halving over the half plane's rays
// (rays even; -1 when odd). In a half plane, sin(theta - a_j) = cos a_j s - sin a_j u >= 0 is
// theta >= a_j, monotone in j.
inline int SectorOf(const double* ray_dir, int rays, double u, double s) {
  if (rays % 2 != 0) return -1;
  int base = 0;
  if (s < 0 || (s == 0 && u < 0)) {
    u = -u;
    s = -s;
    base = rays / 2;
  }
  int lo = 0, hi = rays / 2;
  while (hi - lo > 1) {
    const int mid = (lo + hi) / 2;
    if (ray_dir[2 * mid] * s - ray_dir[2 * mid + 1] * u >= 0)
      lo = mid;
    else
      hi = mid;
  }
  return base + lo;
}

template <int N>
inline RimCrossing CrossingOf(const CrossingData& d, std::size_t node0, const double* block, const double* wt,
                              std::size_t ko, const Vector3d& p0, const Vector3d& v) {
  RimCrossing out;
  const std::size_t ns = d.ns(), ke = ns - 1;
  if (ke <= ko) return out;
  const std::size_t row0 = node0 * ns;  // (the cell's first node's sample 0)
  // Signed distance of the target ahead of the net's plane at sample k: its distance from the
  // interpolated plane sum_m w_m (n_m, d_m) (the weighted mean of its distances from the nodes'
  // planes, in exact arithmetic), from the cell's planes side by side (block: [sample][m][4]).
  const V4 x0 = {p0.x(), p0.y(), p0.z(), -1.0}, v4 = {v.x(), v.y(), v.z(), 0.0};
  auto dist = [&](std::size_t k) {
    const double* bk = block + 4 * N * k;
    V4 s0 = {0, 0, 0, 0}, s1 = s0;
#pragma GCC unroll 32
    for (int m = 0; m < N; ++m) {
      V4 x;
      std::memcpy(&x, bk + 4 * m, sizeof x);
      const V4 w = {wt[m], wt[m], wt[m], wt[m]};
      if (m & 1)
        s1 += w * x;
      else
        s0 += w * x;
    }
    const double t = d.times()[k];
    const V4 e = (s0 + s1) * (x0 + v4 * V4{t, t, t, t});  // (the target at t: (p0 + v t, -1))
    return (e[0] + e[1]) + (e[2] + e[3]);
  };
  // From t_open to the end of the flight (past t_close: the knot sheet, not the corners, says
  // where it still catches); the net overtakes the target once. The bracket [a, b] is the one of
  // a bisection for the first sample at or behind the plane (dist(a) > 0 >= dist(b), b = a + 1);
  // dist(b) is computed when needed (not at the flight's end when BehindAtEnd proves its sign).
  double da = dist(ko);
  if (da <= 0) return out;
  double db = NAN;
  bool db_known = false;
  if (!BehindAtEnd(d, p0, v)) {
    db = dist(ke);
    if (db > 0) return out;
    db_known = true;
  }
  std::size_t a = ko, b = ke;
  auto need_db = [&] {
    if (!db_known) db = dist(b), db_known = true;
  };
  auto bisect_once = [&] {
    const std::size_t mid = (a + b) / 2;
    const double dm = dist(mid);
    if (dm > 0) {
      a = mid;
      da = dm;
    } else {
      b = mid;
      db = dm;
      db_known = true;
    }
  };
  if (b - a > 1) bisect_once();
  // Where the distance provably falls at every step of [a, b] (early in the flight, before the net
  // collapses: its plane then advances ~0.14 m a sample and turns by < 1e-3), it changes sign
  // once there, so every bisection ends at that one sign change: found from the secant's guess
  // and a walk to it (2-3 distances instead of ~6 more halvings). Elsewhere: the bisection.
  if (b - a > 1 && std::isfinite(da) && FallsEveryStep(d, a, b, p0, v)) {
    need_db();
    if (std::isfinite(db)) {
      // (the secant of a distance that falls ever faster — the net gains speed along its axis —
      // lands 0-1 samples short of the sign change on the shipped tables: one sample is added, so
      // the walk goes either way)
      std::size_t k = a + 1 + static_cast<std::size_t>(static_cast<double>(b - a) * (da / (da - db)));
      k = std::min(std::max(k, a), b - 1);
      double dk = k == a ? da : dist(k), dk1 = k + 1 == b ? db : dist(k + 1);
      while (dk <= 0) {  // (k > a: dist(a) > 0)
        --k;
        dk1 = dk;
        dk = k == a ? da : dist(k);
      }
      while (dk1 > 0) {  // (k + 1 < b: dist(b) <= 0)
        ++k;
        dk = dk1;
        dk1 = k + 1 == b ? db : dist(k + 1);
      }
      a = k;
      da = dk;
      b = k + 1;
      db = dk1;
    }
  }
  while (b - a > 1) bisect_once();
  need_db();
  const double f = da / (da - db), t = d.times()[a] + f * (d.times()[b] - d.times()[a]);
  // The corners at samples a and b = a + 1 (contiguous per node: 24 coordinates, six lanes of
  // four), interpolated over the nodes, then in time.
  V4 cv[6];
  WeightedRows<N, 6>(d.corners() + 12 * (row0 + a), d.cell_corners(), wt, cv);
  double ca[24];
  std::memcpy(ca, cv, sizeof ca);
  std::array<Vector3d, 4> q;
  for (int i = 0; i < 4; ++i)
    for (int e = 0; e < 3; ++e) q[i][e] = (1 - f) * ca[3 * i + e] + f * ca[12 + 3 * i + e];
  QuadFrame fr;
  FramePlane(q, fr);
  const Vector3d off = p0 + v * t - fr.c;
  double rho_lo = 0, rho_hi = INFINITY;
  // A decision from bounds lo <= radius <= hi: 1 fire, 0 hold, -1 undecided (within rounding).
  auto by_bounds = [&](double lo, double hi) {
    const double slack = Slack(rho_hi + std::abs(d.margin) + std::abs(lo) + std::abs(hi));
    return rho_hi + d.margin + slack < lo ? 1 : rho_lo + d.margin - slack > hi ? 0 : -1;
  };
  if (d.decide_radii) {
    // A decision first from bounds: rho^2 = |off|^2 - (off . n)^2 up to ~1e-14 |off|^2 (e0, e1, n
    // orthonormal to rounding), and the radius, a convex combination of the cell's radii at
    // samples a and b, lies between their least and greatest over the rays.
    const double o2 = off.squaredNorm(), h = off.dot(fr.n), p2 = o2 - h * h;
    rho_lo = std::sqrt(std::max(0.0, p2 - 1e-10 * o2));
    rho_hi = std::sqrt(std::max(0.0, p2 + 1e-10 * o2));
    double r_lo = INFINITY, r_nhi = INFINITY;  // (least radius, least negated greatest)
    const double* r0 = d.reach + 2 * (row0 + a);  // (samples a, a + 1)
#pragma GCC unroll 32
    for (int m = 0; m < N; ++m) {
      const double* rr = r0 + d.cell_reach()[m];
      r_lo = std::min(r_lo, rr[0]);
      r_nhi = std::min(r_nhi, rr[1]);
    }
    if (const int by = by_bounds(r_lo, -r_nhi); by >= 0) {
      out.time = by ? t : -1.0;
      return out;
    }
  }
  FrameAxes(q, fr);
  const double u = off.dot(fr.e0), s = off.dot(fr.e1);
  const std::size_t pair_at = 2 * (row0 + a) * static_cast<std::size_t>(d.rays());
  int j_sec = -1;
  double rs0 = 0, rs1 = 0;
  if (d.decide_radii) {
    // Then from the target's ray sector (no atan2): the radius is linear in the angle between the
    // sector's two rays, so it lies between their radii (exactly, and to ~1e-15 where the
    // sector's edge is misjudged by rounding: the radius is continuous across a ray).
    j_sec = SectorOf(d.ray_dir(), d.rays(), u, s);
    if (j_sec >= 0) {
      RaysAt<N>(d.decide_radii + pair_at, d.cell_pairs(), wt, j_sec, (j_sec + 1) % d.rays(), f, rs0, rs1);
      if (const int by = by_bounds(std::min(rs0, rs1), std::max(rs0, rs1)); by >= 0) {
        out.time = by ? t : -1.0;
        return out;
      }
    }
  }
  double th = std::atan2(s, u);
  if (th < 0) th += 2 * std::numbers::pi;
  const double x = th / (2 * std::numbers::pi) * d.rays();
  const int j0 = std::min(d.rays() - 1, static_cast<int>(x)), j1 = (j0 + 1) % d.rays();
  const double g = x - j0;
  // The radius along the target's direction: linear in the angle between rays and in time between
  // samples, multilinear over the grid's nodes.
  auto radius = [&](const double* pairs) {
    double r0 = rs0, r1 = rs1;
    if (pairs != d.decide_radii || j0 != j_sec) RaysAt<N>(pairs + pair_at, d.cell_pairs(), wt, j0, j1, f, r0, r1);
    return (1 - g) * r0 + g * r1;
  };
  if (d.decide_radii) {
    // (rho's bounds decide against the exact radius unless it lies within rounding of it)
    const double r = radius(d.decide_radii), slack = Slack(rho_hi + std::abs(d.margin) + std::abs(r));
    const bool fire = rho_hi + d.margin + slack < r    ? true
                      : rho_lo + d.margin - slack > r  ? false
                                                       : std::hypot(u, s) + d.margin <= r;
    out.time = fire ? t : -1.0;
    return out;
  }
  out.time = t;
  out.rho = std::hypot(u, s);
  if (d.rim) out.rim = radius(d.rim);
  if (d.sheet) out.sheet = radius(d.sheet);
  return out;
}

// The cell of launch conditions x with V varying axes (as CellOf, without the nodes' indices:
// the crossing takes them from the cell's first node and the table's offsets): its first node and
// the same weights.
template <int V>
inline void CellWeights(const std::array<std::vector<double>, EnvelopeTable::kAxes>& axes,
                        const std::array<int, EnvelopeTable::kAxes>& vary_axis,
                        const std::array<int, EnvelopeTable::kAxes>& stride, const double* inv_step,
                        const int* cell_stride, const std::array<double, EnvelopeTable::kAxes>& x, std::size_t& node0,
                        std::size_t& cell, double* wt) {
  int base = 0, cb = 0;
  std::array<double, EnvelopeTable::kAxes> fr{};
#pragma GCC unroll 8
  for (int b = 0; b < V; ++b) {
    const int a = vary_axis[b];
    const double* ax = axes[a].data();
    const int n = static_cast<int>(axes[a].size());
    const double xa = x[a];
    int lo = 0;
    if (xa <= ax[0]) {
      fr[b] = 0;
    } else if (xa >= ax[n - 1]) {
      lo = n - 2;
      fr[b] = 1;
    } else {
      // the last node at or below x: guessed from the mean spacing (exact on an even axis), then
      // walked to (a node's own value decides, as CellOf's search)
      lo = std::min(n - 2, static_cast<int>((xa - ax[0]) * inv_step[a]));
      while (lo > 0 && ax[lo] > xa) --lo;
      while (ax[lo + 1] <= xa) ++lo;
      fr[b] = (xa - ax[lo]) / (ax[lo + 1] - ax[lo]);
    }
    base += lo * stride[a];
    cb += lo * cell_stride[a];
  }
  node0 = static_cast<std::size_t>(base);
  cell = static_cast<std::size_t>(cb);
  wt[0] = 1;
#pragma GCC unroll 8
  for (int b = 0; b < V; ++b) {
    const int n = 1 << b;
    const double up = fr[b], down = 1 - fr[b];
#pragma GCC unroll 32
    for (int m = 0; m < n; ++m) {
      wt[m + n] = wt[m] * up;
      wt[m] = wt[m] * down;
    }
  }
}

// The cell of launch conditions x (V varying axes), t_open's sample there, and the crossing.
template <int V>
inline RimCrossing CrossingIn(const CrossingData& d, const std::array<double, EnvelopeTable::kAxes>& x,
                              const Vector3d& p0, const Vector3d& v) {
  constexpr int N = 1 << V;
  std::size_t node0, cell;
  std::array<double, N> wt;
  CellWeights<V>(*d.axes(), *d.vary_axis(), *d.stride(), d.inv_step(), d.cell_stride(), x, node0, cell, wt.data());
  std::size_t ko;
  if (d.open_sample() >= 0 && std::isfinite(wt[0]) && std::isfinite(wt[N - 1])) {
    // (every weight is finite when the first and last are: all are products of the same factors)
    ko = static_cast<std::size_t>(d.open_sample());
  } else {
    double to = 0;
    for (int m = 0; m < N; ++m) to += wt[m] * d.t_open()[static_cast<std::ptrdiff_t>(node0) + d.cell_nodes()[m]];
    ko = std::min(d.ns() - 1, static_cast<std::size_t>(std::lround(to / (d.times()[1] - d.times()[0]))));
  }
  return CrossingOf<N>(d, node0, d.plane_blocks() + cell * d.ns() * N * 4, wt.data(), ko, p0, v);
}

// The whole decision compiled twice, everything inlined (flatten): with AVX's four lanes where the
// CPU has them, and for every x86-64 (SSE2: the four-lane operations in pairs).
using CrossingFn = RimCrossing (*)(const CrossingData&, const std::array<double, EnvelopeTable::kAxes>&,
                                   const Vector3d&, const Vector3d&);
template <int V>
__attribute__((flatten)) RimCrossing CrossingPlain(const CrossingData& d,
                                                   const std::array<double, EnvelopeTable::kAxes>& x,
                                                   const Vector3d& p0, const Vector3d& v) {
  return CrossingIn<V>(d, x, p0, v);
}
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
template <int V>
__attribute__((target("avx"), flatten)) RimCrossing CrossingAvx(const CrossingData& d,
                                                                const std::array<double, EnvelopeTable::kAxes>& x,
                                                                const Vector3d& p0, const Vector3d& v) {
  return CrossingIn<V>(d, x, p0, v);
}
// (NETCATCH_NO_AVX set: the SSE2 lanes, so that the tests also compare that path with the reference)
bool CpuHasAvx() {
  if (std::getenv("NETCATCH_NO_AVX") != nullptr) return false;
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx");
}
const bool kCpuHasAvx = CpuHasAvx();
const CrossingFn kCrossing[6] = {
    kCpuHasAvx ? CrossingAvx<0> : CrossingPlain<0>, kCpuHasAvx ? CrossingAvx<1> : CrossingPlain<1>,
    kCpuHasAvx ? CrossingAvx<2> : CrossingPlain<2>, kCpuHasAvx ? CrossingAvx<3> : CrossingPlain<3>,
    kCpuHasAvx ? CrossingAvx<4> : CrossingPlain<4>, kCpuHasAvx ? CrossingAvx<5> : CrossingPlain<5>};
#else
const CrossingFn kCrossing[6] = {CrossingPlain<0>, CrossingPlain<1>, CrossingPlain<2>,
                                 CrossingPlain<3>, CrossingPlain<4>, CrossingPlain<5>};
#endif
}  // namespace

RimCrossing EnvelopeTable::Crossing(const LaunchConditions& c, const Vector3d& p0, const Vector3d& v, bool want_rim,
                                    bool want_sheet, int decide, double margin) const {
  if (rim_angles_ <= 0) return {};
  CrossingData d;
  d.t = this;
  d.rim = want_rim ? ray_pairs_[0].data() : nullptr;
  d.sheet = want_sheet && has_sheet_ ? ray_pairs_[1].data() : nullptr;
  if (decide >= 0) {
    d.decide_radii = ray_pairs_[decide].data();
    d.reach = reach_[decide].data();
    d.margin = margin;
  }
  return kCrossing[std::min(varying_, 5)](d, AxisValues(c), p0, v);
}

bool EnvelopeTable::CornerSumsUseAvx() {
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
  return kCpuHasAvx;
#else
  return false;
#endif
}

RimCrossing EnvelopeTable::RimCrossingAt(const LaunchConditions& c, const Vector3d& p0, const Vector3d& v) const {
  return Crossing(c, p0, v, true, has_sheet_);
}

double EnvelopeTable::CaptureRim(const LaunchConditions& c, const Vector3d& p0, const Vector3d& v,
                                 double margin) const {
  return Crossing(c, p0, v, false, false, 0, margin).time;
}

double EnvelopeTable::CaptureSheet(const LaunchConditions& c, const Vector3d& p0, const Vector3d& v,
                                   double margin) const {
  if (!has_sheet_) return -1;
  return Crossing(c, p0, v, false, false, 1, margin).time;
}

CornerTrack EnvelopeTable::TrackAt(const LaunchConditions& c) const {
  const Weights w = Interpolate(c);
  CornerTrack tr;
  tr.t = times_;
  tr.c.resize(times_.size());
  for (std::size_t k = 0; k < times_.size(); ++k) CornersAt(w, k, tr.c[k]);
  return tr;
}

}  // namespace netcatch
