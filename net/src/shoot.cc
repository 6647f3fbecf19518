// A net shot at a rigid target: net + contact + target as one ODE system. See shoot.h.
#include "netcatch/net/shoot.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <mutex>
#include <numeric>
#include <optional>
#include <queue>

#include <Eigen/Geometry>

#include "netcatch/core/output.h"
#include "netcatch/net/contact_oscillator.h"
#include "netcatch/net/fixed_step.h"
#include "netcatch/net/mass_split.h"
#include "netcatch/net/mesh_sdf.h"
#include "netcatch/net/net_dynamics.h"
#include "netcatch/net/split_damping.h"
#include "netcatch/core/state_bound.h"

namespace netcatch {

// The most pieces contact.stiff_step_fraction may split a near-target substep into (ConfigError
// beyond: 40 g on the default net's 0.154 g knots at the key 1.0 is 2, at 0.01 162).
constexpr double kMaxStiffPieces = 1000.0;

using Eigen::Matrix3d;
using Eigen::Vector3d;

namespace {

Vector3d V(const Vec3d& a) { return Vector3d(a[0], a[1], a[2]); }

// Rotation exp([phi]) for a rotation vector phi (rad).
Matrix3d ExpSO3(const Vector3d& phi) {
  const double a = phi.norm();
  if (a < 1e-300) return Matrix3d::Identity();
  return Eigen::AngleAxisd(a, phi / a).toRotationMatrix();
}

}  // namespace

void TargetPathAt(const std::vector<TargetPathSample>& path, double t, Vector3d& p, Vector3d& v, Vector3d& a) {
  auto parabola = [&](const TargetPathSample& s) {
    const double tau = t - s.t;
    p = s.p + s.v * tau + 0.5 * tau * tau * s.a;
    v = s.v + s.a * tau;
    a = s.a;
  };
  if (t <= path.front().t) return parabola(path.front());
  if (t >= path.back().t) return parabola(path.back());
  const auto it = std::upper_bound(path.begin(), path.end(), t,
                                   [](double x, const TargetPathSample& s) { return x < s.t; });
  const TargetPathSample &s0 = *(it - 1), &s1 = *it;
  const double h = s1.t - s0.t, u = (t - s0.t) / h, u2 = u * u, u3 = u2 * u;
  // Cubic Hermite basis and its derivative (d/dt = d/du / h).
  const double h00 = 2 * u3 - 3 * u2 + 1, h10 = u3 - 2 * u2 + u, h01 = -2 * u3 + 3 * u2, h11 = u3 - u2;
  const double d00 = 6 * u2 - 6 * u, d10 = 3 * u2 - 4 * u + 1, d01 = -6 * u2 + 6 * u, d11 = 3 * u2 - 2 * u;
  p = h00 * s0.p + h10 * h * s0.v + h01 * s1.p + h11 * h * s1.v;
  v = (d00 * s0.p + d01 * s1.p) / h + d10 * s0.v + d11 * s1.v;
  a = (1 - u) * s0.a + u * s1.a;
}

namespace {

// contact.stepping analytic: the largest relative travel of a contact point over a step taken in
// closed form, as a fraction of the contact radius R (shoot.h).
constexpr double kMaxTravelOfRadius = 0.25;
// ... and the smallest mobility of a contact's depth point, times the contact's effective mass (1
// when the depth is measured at the contact point itself): below it the step is substepped.
constexpr double kMinMobilityRatio = 0.25;

// The broad phase of a free step (shoot.h "Free steps") in one pass over the nodes in SoA form:
// the box of the positions x, y, z (lo[3], hi[3]) and the largest squared speed |v_i+ - u|^2 of a
// node after the kick, v_i+ = v_i + h (F_i im_i + g) as SymplecticEulerSoA computes it, relative to
// u. Written for the vectoriser: min, max and the largest speed are exact in any order, and
// finite-math-only / no-signed-zeros only let it use vector min/max (a -0 for a +0 bound, or a NaN
// state, which the step's finiteness check reports, cannot make a contact pass unseen).
__attribute__((target_clones("avx2", "default"), optimize("no-signed-zeros", "finite-math-only"))) void
SweepFreeStep(int n, double h, const double* __restrict x, const double* __restrict y, const double* __restrict z,
              const double* __restrict vx, const double* __restrict vy, const double* __restrict vz,
              const double* __restrict fx, const double* __restrict fy, const double* __restrict fz,
              const double* __restrict im, const double* g, const double* u, double* lo, double* hi, double* speed2) {
  const double gx = g[0], gy = g[1], gz = g[2], ux = u[0], uy = u[1], uz = u[2];
  double lox = x[0], hix = x[0], loy = y[0], hiy = y[0], loz = z[0], hiz = z[0], w = 0;
  for (int i = 0; i < n; ++i) {
    lox = x[i] < lox ? x[i] : lox;
    hix = x[i] > hix ? x[i] : hix;
    loy = y[i] < loy ? y[i] : loy;
    hiy = y[i] > hiy ? y[i] : hiy;
    loz = z[i] < loz ? z[i] : loz;
    hiz = z[i] > hiz ? z[i] : hiz;
    const double ax = vx[i] + h * (fx[i] * im[i] + gx) - ux;
    const double ay = vy[i] + h * (fy[i] * im[i] + gy) - uy;
    const double az = vz[i] + h * (fz[i] * im[i] + gz) - uz;
    const double s = ax * ax + ay * ay + az * az;
    w = s > w ? s : w;
  }
  lo[0] = lox, lo[1] = loy, lo[2] = loz, hi[0] = hix, hi[1] = hiy, hi[2] = hiz;
  *speed2 = w;
}

// The target's rigid-body motion: kinematic (a function of t) or free (integrated state).
class TargetBody {
 public:
  explicit TargetBody(const TargetParams& p, const Vec3d& gravity)
      : free_(p.motion == "free"), p0_(V(p.position)), v0_(V(p.velocity)), a_(V(p.acceleration)),
        w0_(V(p.angular_velocity)), g_(V(gravity)), mass_(p.mass), I_B_(V(p.inertia).asDiagonal()), path_(p.path) {
    R0_ = Eigen::AngleAxisd(p.yaw, Vector3d::UnitZ()).toRotationMatrix();
    pose_.p_WT = p0_;
    pose_.v_WT = v0_;
    pose_.R_WT = R0_;
    pose_.w_WT = w0_;
  }
  bool free() const { return free_; }
  double mass() const { return mass_; }
  const RigidPose& pose() const { return pose_; }
  RigidPose& mutable_pose() { return pose_; }

  // Kinematic pose at time t.
  RigidPose KinematicAt(double t) const {
    RigidPose q;
    if (!path_.empty()) {
      Vector3d a;
      TargetPathAt(path_, t, q.p_WT, q.v_WT, a);
    } else {
      q.p_WT = p0_ + v0_ * t + 0.5 * a_ * t * t;
      q.v_WT = v0_ + a_ * t;
    }
    q.R_WT = ExpSO3(w0_ * t) * R0_;
    q.w_WT = w0_;
    return q;
  }

  // Free-body accelerations for force F and torque tau (world, about the CoM).
  void Accelerations(const RigidPose& s, const Vector3d& F, const Vector3d& tau, Vector3d* dv, Vector3d* dw) const {
    *dv = a_ + F / mass_;  // thrust holds the pre-contact acceleration a (gravity included)
    const Matrix3d I_W = s.R_WT * I_B_ * s.R_WT.transpose();
    *dw = I_W.ldlt().solve(tau - s.w_WT.cross(I_W * s.w_WT));
  }

  // The pose after a symplectic Euler step of the free body from pose_ at t under F, tau; the
  // kinematic pose is reevaluated at t + h.
  RigidPose Advanced(double t, double h, const Vector3d& F, const Vector3d& tau) const {
    if (!free_) return KinematicAt(t + h);
    RigidPose q = pose_;
    Vector3d dv, dw;
    Accelerations(q, F, tau, &dv, &dw);
    q.v_WT += h * dv;
    q.p_WT += h * q.v_WT;
    q.w_WT += h * dw;
    q.R_WT = ExpSO3(h * q.w_WT) * q.R_WT;
    return q;
  }
  void Step(double t, double h, const Vector3d& F, const Vector3d& tau) { pose_ = Advanced(t, h, F, tau); }

 private:
  bool free_;
  Vector3d p0_, v0_, a_, w0_, g_;
  Matrix3d R0_;
  double mass_;
  Matrix3d I_B_;
  std::vector<TargetPathSample> path_;
  RigidPose pose_;
};

// Everything the contact coupling needs once per step / RHS call: the broad-phase cull, AoS
// buffers for the contact query, and the first-contact bookkeeping.
class ContactCoupling {
 public:
  ContactCoupling(const NetModel& m, const TriangleMesh& mesh, const ContactParams& p)
      : m_(m), contact_(m, mesh, p), f_(3 * m.num_nodes, 0.0) {}

  // True when some node may be within reach of the target (positions given per axis with a
  // stride: AoS stride 3, or SoA x/y/z arrays).
  bool MayTouch(const double* x, const double* y, const double* z, int stride, const RigidPose& pose) const {
    double lo[3] = {x[0], y[0], z[0]}, hi[3] = {x[0], y[0], z[0]};
    const int n = m_.num_nodes;
    for (int i = 1; i < n; ++i) {
      const double px = x[i * stride], py = y[i * stride], pz = z[i * stride];
      lo[0] = std::min(lo[0], px); hi[0] = std::max(hi[0], px);
      lo[1] = std::min(lo[1], py); hi[1] = std::max(hi[1], py);
      lo[2] = std::min(lo[2], pz); hi[2] = std::max(hi[2], pz);
    }
    return BoxMayTouch(lo, hi, pose, 0);
  }
  // The same for the box [lo, hi] of the net's nodes (which holds every point of the net), the
  // reach grown by `margin` (m).
  bool BoxMayTouch(const double lo[3], const double hi[3], const RigidPose& pose, double margin) const {
    const Vector3d c = ReachCentre(pose);
    const double reach = contact_.reach() + margin;
    double gap2 = 0;
    for (int d = 0; d < 3; ++d) {
      const double g = std::max({lo[d] - c[d], c[d] - hi[d], 0.0});
      gap2 += g * g;
    }
    return gap2 <= reach * reach;
  }

  // The centre of the target's reach sphere (world) at pose.
  Vector3d ReachCentre(const RigidPose& pose) const { return pose.p_WT + pose.R_WT * contact_.reach_center(); }

  // Contact forces at AoS r, v: returns the result; forces on the nodes in forces().
  const ContactResult& Compute(const double* r, const double* v, const RigidPose& pose) {
    const auto start = std::chrono::steady_clock::now();
    std::fill(f_.begin(), f_.end(), 0.0);
    last_ = contact_.Compute(r, v, pose, f_.data());
    max_penetration_ = std::max(max_penetration_, last_.max_penetration);
    if (last_.pierced > 0) ++pierced_queries_;
    seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    ++queries_;
    return last_;
  }
  // Contact forces of the listed primitives only (NetTargetContact::ComputeSubset); `active` the
  // nodes they involve: only their entries of forces() are cleared and written. `trial`: the query
  // of a state the step may still discard (the analytic stepping's end query): its depth is left to
  // NoteQuery, called once the state is kept.
  const ContactResult& ComputeSubset(const double* r, const double* v, const RigidPose& pose,
                                     const std::vector<int>& threads, const std::vector<int>& nodes,
                                     const std::vector<int>& active, bool trial = false) {
    const auto start = std::chrono::steady_clock::now();
    for (int i : active) f_[3 * i] = f_[3 * i + 1] = f_[3 * i + 2] = 0.0;
    last_ = contact_.ComputeSubset(r, v, pose, f_.data(), threads, nodes);
    if (!trial) NoteQuery(last_);
    seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    ++queries_;
    return last_;
  }
  void NearPrimitives(const double* r, const RigidPose& pose, double margin, std::vector<int>* threads,
                      std::vector<int>* nodes) const {
    contact_.NearPrimitives(r, pose, margin, threads, nodes);
  }
  void Skip() {
    last_ = ContactResult{};
    ++skipped_;
  }
  // A query's depth (max_penetration; a query with an axis on the surface as one pierced query):
  // every query's but a trial one's (above).
  void NoteQuery(const ContactResult& c) {
    max_penetration_ = std::max(max_penetration_, c.max_penetration);
    if (c.pierced > 0) ++pierced_queries_;
  }
  // The depths reached between two queries (the analytic stepping's peaks inside a kept step),
  // counted as the queries': the deepest, and how many reached their primitive's radius.
  void NotePeaks(double depth, long pierced) {
    max_penetration_ = std::max(max_penetration_, depth);
    pierced_queries_ += pierced;
  }
  // Notes the first contact (time and approach axis: the net's mean velocity relative to the
  // target's, from AoS velocities v).
  void NoteFirstContact(double t, const double* v, const RigidPose& pose) {
    if (first_t_ >= 0 || last_.num_contacts == 0) return;
    first_t_ = t;
    first_depth_ = last_.max_penetration;
    Vector3d mom = Vector3d::Zero();
    double mass = 0;
    for (int i = 0; i < m_.num_nodes; ++i) {
      mom += m_.mass[i] * Eigen::Map<const Vector3d>(v + 3 * i);
      mass += m_.mass[i];
    }
    const Vector3d rel = mom / mass - pose.v_WT;
    axis_ = rel.norm() > 1e-12 ? Vector3d(rel.normalized()) : Vector3d::Zero();
  }

  const std::vector<double>& forces() const { return f_; }
  const ContactResult& last() const { return last_; }
  double first_contact_time() const { return first_t_; }
  double first_contact_penetration() const { return first_depth_; }
  const Vector3d& approach_axis() const { return axis_; }
  long queries() const { return queries_; }
  long skipped() const { return skipped_; }
  double seconds() const { return seconds_; }
  double max_penetration() const { return max_penetration_; }
  long pierced_queries() const { return pierced_queries_; }
  const NetTargetContact& contact() const { return contact_; }

 private:
  const NetModel& m_;
  NetTargetContact contact_;
  std::vector<double> f_;
  ContactResult last_;
  double first_t_ = -1, first_depth_ = 0;
  Vector3d axis_ = Vector3d::Zero();
  long queries_ = 0, skipped_ = 0, pierced_queries_ = 0;
  double seconds_ = 0, max_penetration_ = 0;
};

// The shot as one ODE system for CVODE and RK4: y = [r; v] (kinematic target) or
// [r; v; p_T; v_T; q_T; w_T] (free target, 6N + 13).
class ShotOde final : public OdeSystem {
 public:
  ShotOde(NetDynamics& dyn, ContactCoupling& cc, TargetBody& body)
      : dyn_(dyn), cc_(cc), body_(body), n3_(3 * dyn.model().num_nodes) {}
  static constexpr int kTarget = 13;
  std::int64_t size() const override { return 2 * n3_ + (body_.free() ? kTarget : 0); }

  RigidPose PoseOf(double t, const double* y) const {
    if (!body_.free()) return body_.KinematicAt(t);
    const double* b = y + 2 * n3_;
    RigidPose s;
    s.p_WT = Vector3d(b[0], b[1], b[2]);
    s.v_WT = Vector3d(b[3], b[4], b[5]);
    Eigen::Quaterniond q(b[6], b[7], b[8], b[9]);
    q.normalize();
    s.R_WT = q.toRotationMatrix();
    s.w_WT = Vector3d(b[10], b[11], b[12]);
    return s;
  }
  static void WritePose(const RigidPose& s, double* b) {
    const Eigen::Quaterniond q(s.R_WT);
    const double v[kTarget] = {s.p_WT.x(), s.p_WT.y(), s.p_WT.z(), s.v_WT.x(), s.v_WT.y(), s.v_WT.z(),
                               q.w(),      q.x(),      q.y(),      q.z(),      s.w_WT.x(), s.w_WT.y(), s.w_WT.z()};
    std::copy(v, v + kTarget, b);
  }

  int Rhs(double t, const double* y, double* ydot) override {
    const double* r = y;
    const double* v = y + n3_;
    for (int i = 0; i < n3_; ++i) ydot[i] = v[i];
    dyn_.Acceleration(r, v, ydot + n3_);
    const RigidPose pose = PoseOf(t, y);
    Vector3d F = Vector3d::Zero(), tau = Vector3d::Zero();
    if (cc_.MayTouch(r, r + 1, r + 2, 3, pose)) {
      const ContactResult& c = cc_.Compute(r, v, pose);
      if (c.num_contacts > 0) cc_.NoteFirstContact(t, v, pose);  // at a stage (CVODE: maybe a trial)
      const auto& f = cc_.forces();
      const auto& im = dyn_.model().inv_mass;
      for (int i = 0; i < n3_; ++i) ydot[n3_ + i] += f[i] * im[i / 3];
      F = c.force_W;
      tau = c.torque_W;
    } else {
      cc_.Skip();
    }
    if (body_.free()) {
      double* b = ydot + 2 * n3_;
      Vector3d dv, dw;
      body_.Accelerations(pose, F, tau, &dv, &dw);
      const double* q = y + 2 * n3_ + 6;
      const double* w = y + 2 * n3_ + 10;
      for (int d = 0; d < 3; ++d) {
        b[d] = pose.v_WT[d];
        b[3 + d] = dv[d];
        b[10 + d] = dw[d];
      }
      // dq/dt = 1/2 (0, w) * q for a world-frame angular velocity.
      b[6] = 0.5 * (-w[0] * q[1] - w[1] * q[2] - w[2] * q[3]);
      b[7] = 0.5 * (w[0] * q[0] + w[1] * q[3] - w[2] * q[2]);
      b[8] = 0.5 * (w[1] * q[0] + w[2] * q[1] - w[0] * q[3]);
      b[9] = 0.5 * (w[2] * q[0] + w[0] * q[2] - w[1] * q[1]);
    }
    return 0;
  }

  // The Newton matrix: the net's analytic Jacobian, the target block's diagonal (zeros).
  bool HasSparseJacobian() const override { return true; }
  std::int64_t JacobianNnz() const override { return dyn_.JacobianNnz() + (body_.free() ? kTarget : 0); }
  void JacobianPattern(std::int64_t* colptr, std::int64_t* rowind) const override {
    dyn_.JacobianPattern(colptr, rowind);
    if (!body_.free()) return;
    const std::int64_t n = dyn_.size();
    for (int k = 0; k < kTarget; ++k) {
      rowind[colptr[n + k]] = n + k;
      colptr[n + k + 1] = colptr[n + k] + 1;
    }
  }
  int JacobianValues(double t, const double* y, double* values) override {
    const int rc = dyn_.JacobianValues(t, y, values);
    if (body_.free()) std::fill(values + dyn_.JacobianNnz(), values + JacobianNnz(), 0.0);
    return rc;
  }
  bool HasPreconditioner() const override { return true; }
  int PrecSetup(double t, const double* y, double gamma) override { return dyn_.PrecSetup(t, y, gamma); }
  int PrecSolve(const double* r, double* z) const override {
    const int rc = dyn_.PrecSolve(r, z);
    for (std::int64_t i = dyn_.size(); i < size(); ++i) z[i] = r[i];
    return rc;
  }

 private:
  NetDynamics& dyn_;
  ContactCoupling& cc_;
  TargetBody& body_;
  int n3_;
};

}  // namespace

namespace {

// max_i sum_j m_j D_ij / M, D_ij the rest-length distance along the threads (Dijkstra from every
// node; ~5 ms for the default net), cached for the process by topology, rest lengths and masses.
double MeanThreadDistanceRadius(const NetModel& m) {
  struct Entry {
    std::vector<int> ti, tj;
    std::vector<double> l0, mass;
    double value;
  };
  static std::mutex mutex;
  static std::vector<Entry> cache;
  {
    std::lock_guard<std::mutex> lock(mutex);
    for (const Entry& e : cache)
      if (e.ti == m.ti && e.tj == m.tj && e.l0 == m.l0 && e.mass == m.mass) return e.value;
  }
  const int N = m.num_nodes;
  std::vector<std::vector<std::pair<int, double>>> adj(N);
  for (int j = 0; j < m.num_threads(); ++j) {
    adj[m.ti[j]].push_back({m.tj[j], m.l0[j]});
    adj[m.tj[j]].push_back({m.ti[j], m.l0[j]});
  }
  const double M = m.total_mass();
  std::vector<double> D(N);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> heap;
  double worst = 0;
  for (int src = 0; src < N; ++src) {
    std::fill(D.begin(), D.end(), std::numeric_limits<double>::infinity());
    D[src] = 0;
    heap.push({0.0, src});
    while (!heap.empty()) {
      const auto [d, i] = heap.top();
      heap.pop();
      if (d > D[i]) continue;
      for (const auto& [k, l] : adj[i])
        if (d + l < D[k]) {
          D[k] = d + l;
          heap.push({D[k], k});
        }
    }
    double sum = 0;
    for (int i = 0; i < N; ++i) sum += m.mass[i] * D[i];  // +inf for a node tied to nothing: no bound
    worst = std::max(worst, sum / M);
  }
  std::lock_guard<std::mutex> lock(mutex);
  if (cache.size() >= 8) cache.erase(cache.begin());
  cache.push_back({m.ti, m.tj, m.l0, m.mass, worst});
  return worst;
}

}  // namespace

FreeFlightBound::FreeFlightBound(const NetModel& m) : m_(m) {
  applies_ = m.drag != DragModel::kAir;
  double worst = 0;
  for (int j = 0; j < m.num_threads(); ++j) worst = std::max(worst, 1.0 / (m.l0[j] * std::sqrt(m.k[j])));
  if (applies_) rest_radius_ = MeanThreadDistanceRadius(m);
  // s = sqrt(2 E) max_j 1 / (l0_j sqrt(k_j)), doubled for the schemes' energy error (shoot.h).
  stretch_per_root_energy_ = 2.0 * std::sqrt(2.0) * worst;
}

void FreeFlightBound::CentreOfMass(const double* y, Vector3d* x_c, Vector3d* v_c) const {
  const int N = m_.num_nodes;
  Vector3d x = Vector3d::Zero(), v = Vector3d::Zero();
  double M = 0;
  for (int i = 0; i < N; ++i) {
    x += m_.mass[i] * Eigen::Map<const Vector3d>(y + 3 * i);
    v += m_.mass[i] * Eigen::Map<const Vector3d>(y + 3 * N + 3 * i);
    M += m_.mass[i];
  }
  *x_c = x / M;
  *v_c = v / M;
}

double FreeFlightBound::Radius(const double* y) const {
  if (!applies_) return std::numeric_limits<double>::infinity();
  const int N = m_.num_nodes;
  Vector3d x_c, v_c;
  CentreOfMass(y, &x_c, &v_c);
  double E = 0;
  for (int i = 0; i < N; ++i) E += 0.5 * m_.mass[i] * (Eigen::Map<const Vector3d>(y + 3 * N + 3 * i) - v_c).squaredNorm();
  for (int j = 0; j < m_.num_threads(); ++j) {
    const double e = (Eigen::Map<const Vector3d>(y + 3 * m_.tj[j]) - Eigen::Map<const Vector3d>(y + 3 * m_.ti[j])).norm() - m_.l0[j];
    if (e > 0) E += 0.5 * m_.k[j] * e * e;
  }
  return (1.0 + stretch_per_root_energy_ * std::sqrt(E)) * rest_radius_;
}

void ShootConfig::Validate() const {
  NetShotConfig::Validate();
  for (int d = 0; d < 3; ++d)
    if (!(target.inertia[d] > 0))
      throw ConfigError("target.inertia", FormatValue(target.inertia), "three positive principal moments (kg m^2)");
  if (!target.path.empty() && target.motion != "kinematic")
    throw ConfigError("target.motion", target.motion, "kinematic when the shot follows a tabulated target path");
  const double contact_radius = net.thread_radius + contact.thickness;
  if (contact.narrow_phase == "sdf" && contact.sdf_cell > contact_radius)
    throw ConfigError("contact.sdf_cell", FormatValue(contact.sdf_cell),
                      "at most the contact radius net.thread_radius + contact.thickness = " + FormatValue(contact_radius) +
                          " m (the field's interpolation error reaches 0.87 cell, mesh_sdf.h)");
  if (solver.method == "bullet")
    throw ConfigError("solver.method", "bullet",
                      "explicit or a CVODE method (bdf-klu, bdf-dense, bdf-spgmr, adams): the Bullet backend "
                      "cannot take a target");
  // The stiffened skin's own substeps (contact.h, shoot.h): symplectic Euler with the whole net
  // substepped near the target, and a skin to resolve.
  if (contact.stiff_step_fraction > 0) {
    const std::string v = FormatValue(contact.stiff_step_fraction);
    if (!(contact.stiffness_mass > 0))
      throw ConfigError("contact.stiff_step_fraction", v,
                        "off (0) while contact.stiffness_mass is 0 (no stiffened skin to substep)");
    if (contact.stepping != "substep")
      throw ConfigError("contact.stiff_step_fraction", v,
                        "off (0) unless contact.stepping is substep (the stiffened skin's substeps are those of the "
                        "whole-net substep stepping; got contact.stepping " + contact.stepping + ")");
    if (!(solver.method == "explicit" && solver.explicit_scheme != "rk4"))
      throw ConfigError("contact.stiff_step_fraction", v,
                        "off (0) unless the solver is explicit symplectic Euler (solver.method explicit, "
                        "solver.explicit_scheme not rk4)");
  }
}

TriangleMesh LoadTargetMesh(const std::string& mesh, const std::string& key) {
  namespace fs = std::filesystem;
  fs::path path(mesh);
  if (!path.is_absolute() && !fs::exists(path)) path = fs::path(DataDir()) / mesh;
  if (!fs::exists(path))
    throw ConfigError(key, mesh, "an existing mesh file (absolute, or relative to the working folder or to " +
                                               DataDir() + ")");
  TriangleMesh m;
  try {
    m = LoadMesh(path.string());
  } catch (const std::exception& e) {
    throw ConfigError(key, mesh, std::string("a mesh assimp can read: ") + e.what());
  }
  if (m.triangles.empty()) throw ConfigError(key, mesh, "a mesh with triangles");
  if (!IsClosed(m) || !(SignedVolume(m) > 0))
    throw ConfigError(key, mesh, "a closed, outward-oriented mesh (positive volume) for contact");
  // Every shell on its own (the sign of the distance is taken per shell, contact.h, mesh_sdf.h).
  if (!IsConsistentlyOriented(m))
    throw ConfigError(key, mesh, "a closed mesh whose triangles are consistently oriented (some edge is "
                                           "not traversed once in each direction)");
  const std::vector<double> shells = ShellVolumes(m);
  for (std::size_t s = 0; s < shells.size(); ++s)
    if (!(shells[s] > 0))
      throw ConfigError(key, mesh,
                        "a mesh whose every shell encloses a positive volume (shell " + std::to_string(s) + " of " +
                            std::to_string(shells.size()) + " has " + FormatValue(shells[s]) + " m^3: inside out or flat)");
  return m;
}

ShotResult SimulateShot(const ShootConfig& cfg, const ProgressFn& progress) {
  return SimulateShot(cfg, LoadTargetMesh(cfg.target.mesh), progress);
}

ShotResult SimulateShot(const ShootConfig& cfg, const TriangleMesh& mesh, const ProgressFn& progress) {
  ShotResult out;
  NetShotResult& res = out.net;
  res.model = BuildNetModel(cfg.net, cfg.gravity);
  const NetModel& m = res.model;
  const int N = m.num_nodes;
  const int n3 = 3 * N;
  res.trajectory.num_nodes = N;
  res.stats.method = cfg.solver.method;
  const std::vector<double> times = OutputTimes(cfg.duration, cfg.output.rate_hz);
  res.trajectory.t.reserve(times.size());
  res.trajectory.positions.reserve(times.size() * n3);
  std::vector<double> s = LaunchState(m, cfg.net, cfg.launch);

  NetDynamics dyn(m);
  TargetBody body(cfg.target, cfg.gravity);
  ContactCoupling cc(m, mesh, cfg.contact);

  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
  bool stopped_by_caller = false, stopped_at_verdict = false;
  const ContactCoupling* ccp = nullptr;  // set below (the verdict stop needs the first contact)
  double miss_proven_at = -1;  // the output time a miss was proven at (capture.stop_at_verdict)
  auto keep_going = [&](std::size_t k) {
    if (miss_proven_at >= 0) {
      stopped_at_verdict = true;
      return false;
    }
    if (cfg.capture.stop_at_verdict && ccp && ccp->first_contact_time() >= 0 &&
        times[k] >= ccp->first_contact_time() + cfg.capture.judge_delay - 1e-12) {
      stopped_at_verdict = true;
      return false;
    }
    if (cfg.solver.timeout > 0 && elapsed() > cfg.solver.timeout) return false;
    stopped_by_caller = progress && !progress(static_cast<double>(k) / (times.size() - 1));
    return !stopped_by_caller;
  };
  ccp = &cc;
  // A miss is proven once nothing can touch before the window's end (shoot.h "Stopping at the
  // verdict"); checked at the output times before any contact.
  const FreeFlightBound bound(m);
  const bool prove_miss = cfg.capture.stop_at_verdict && bound.applies();
  auto check_miss = [&](double t, const double* y, const RigidPose& pose) {
    if (!prove_miss || miss_proven_at >= 0 || cc.first_contact_time() >= 0) return;
    const double t_end = times.back();
    Vector3d x_c, v_c;
    bound.CentreOfMass(y, &x_c, &v_c);
    const double clear =
        bound.Radius(y) + cc.contact().reach() + cc.contact().reach_center().norm() + 0.05;
    const Vector3d g = V(cfg.gravity), a_free = V(cfg.target.acceleration);
    const int n = std::max(1, static_cast<int>(std::ceil((t_end - t) / 1e-3)));
    const double dt = (t_end - t) / n;
    double a_max = a_free.norm();
    for (int k = 0; k <= n; ++k) {
      const double s = k * dt;
      Vector3d p, v;
      if (body.free()) {
        p = pose.p_WT + pose.v_WT * s + 0.5 * s * s * a_free;
        v = pose.v_WT + a_free * s;
      } else if (!cfg.target.path.empty()) {
        Vector3d a;
        TargetPathAt(cfg.target.path, t + s, p, v, a);
        a_max = std::max(a_max, a.norm());
      } else {
        const RigidPose q = body.KinematicAt(t + s);
        p = q.p_WT;
        v = q.v_WT;
      }
      // Sample k stands for [s - dt/2, s + dt/2]: the distance moves by at most the relative
      // speed there times dt/2 plus the relative acceleration's (dt/2)^2 / 2 (100 m/s^2 spare
      // for a tabulated path's interpolant).
      const double A = g.norm() + a_max + 100.0;
      const double d = (x_c + v_c * s + 0.5 * s * s * g - p).norm();
      const double allowance = (v_c + g * s - v).norm() * 0.5 * dt + 0.125 * A * dt * dt;
      if (d - allowance <= clear) return;
    }
    miss_proven_at = t;
  };
  auto record = [&](double t, const double* y, const RigidPose& pose, int num_contacts, const ContactResult& c) {
    check_miss(t, y, pose);
    res.trajectory.Append(t, y);
    TargetTrajectory& tt = out.target;
    tt.t.push_back(t);
    tt.p.push_back(pose.p_WT);
    tt.v.push_back(pose.v_WT);
    tt.w.push_back(pose.w_WT);
    const Eigen::Quaterniond q(pose.R_WT);
    tt.q.emplace_back(q.w(), q.x(), q.y(), q.z());
    ContactHistory& ch = out.contacts;
    ch.t.push_back(t);
    ch.num_contacts.push_back(num_contacts);
    ch.max_penetration.push_back(c.max_penetration);
    ch.force.push_back(c.force_W);
    ch.torque.push_back(c.torque_W);
    ch.impulse.push_back(out.target_impulse);
  };

  const std::string& method = cfg.solver.method;
  const bool symplectic = method == "explicit" && cfg.solver.explicit_scheme != "rk4";
  if (symplectic) {
    // Symplectic Euler on [net; target], the net in structure-of-arrays form (the grid kernel's
    // layout); contact forces from the state at the start of the step, like the net's own.
    // The step away from the target is the net's own (no contact force acts in it: the broad
    // phase below covers the step's travel, shoot.h "Free steps"); the contact's stability bound
    // 2 / (sqrt(5) (1 + zeta) w) applies to the substeps near it (h_near below).
    const bool split = UsesSplitDamping(cfg.solver);
    const double h =
        cfg.solver.fixed_step.is_auto ? AutoFixedStep(m, "symplectic-euler", split) : cfg.solver.fixed_step.value;
    std::vector<double> X(6 * static_cast<std::size_t>(N)), F(n3), r(n3), v(n3);
    auto to_soa = [&] {
      for (int i = 0; i < N; ++i)
        for (int d = 0; d < 3; ++d) {
          X[d * N + i] = s[3 * i + d];
          X[(3 + d) * N + i] = s[n3 + 3 * i + d];
        }
    };
    auto to_aos = [&](double* rr, double* vv) {
      for (int i = 0; i < N; ++i)
        for (int d = 0; d < 3; ++d) {
          rr[3 * i + d] = X[d * N + i];
          vv[3 * i + d] = X[(3 + d) * N + i];
        }
    };
    to_soa();
    const double* Xc[6] = {&X[0], &X[N], &X[2 * N], &X[3 * N], &X[4 * N], &X[5 * N]};
    double* Fp[3] = {&F[0], &F[N], &F[2 * N]};
    const double* im = m.inv_mass.data();
    double t = times.front();
    // The net's forces of a kick of hh from this state into Fp: eq. (3) with its dashpot, or with
    // solver.damping split the forces without it plus the split stage's impulses over hh as forces
    // (split_damping.h; the contact's forces are added after the stage: kick, damp, contact kick, drift).
    std::optional<SplitDamping> stage;
    if (split) stage.emplace(m);
    auto net_forces = [&](double hh) {
      dyn.ForcesSoA(Xc, Fp, !stage);
      if (stage) stage->AddStageForces(hh, Xc, Fp);
    };
    FixedStepper stepper;
    // Near the target the step is split so that h w_contact <= contact.step_fraction, and within
    // the contact's stability bound h w sqrt(5) (1 + zeta) < 2 (contact.h) for any step_fraction.
    // With the stiffened skin (contact.h) the spring beyond stiff_depth is m_k w^2 on a node of
    // mass m >= the lightest, the damping unchanged: h w sqrt(5) (sqrt(q) + zeta) < 2, q = m_k / m.
    // With contact.stiff_step_fraction the stiffened spring's bound applies to its own substeps
    // only (stiff_fine below): a substep is split when its query holds a stiffened contact.
    const double stiff_q = std::max(1.0, cfg.contact.stiffness_mass / *std::min_element(m.mass.begin(), m.mass.end()));
    const bool stiff_substeps = cfg.contact.stiff_step_fraction > 0;
    const double stiff_stable = 2.0 / (std::sqrt(5.0) * (std::sqrt(stiff_q) + cfg.contact.damping_ratio));
    const double h_near =
        std::min({cfg.contact.step_fraction, 2.0 / (std::sqrt(5.0) * (1 + cfg.contact.damping_ratio)),
                  stiff_substeps ? std::numeric_limits<double>::infinity() : stiff_stable}) /
        cfg.contact.frequency;
    // The broad phase of a free step of hh from here (shoot.h "Free steps"): the net's box grown by
    // how far any point of the net can move relative to the target's reach centre in the step.
    // Node i moves by hh v_i+ (v_i+ its velocity after the kick of the forces in Fp), the centre by
    // dc, both along straight lines in the scheme; a point of a thread moves by the same convex
    // combination of its ends' moves; so relative to the centre no point moves farther than
    // hh max_i |v_i+ - dc / hh|.
    auto free_step_may_touch = [&](double hh) {
      const RigidPose& p0 = body.pose();
      const Vector3d u = (cc.ReachCentre(body.Advanced(t, hh, Vector3d::Zero(), Vector3d::Zero())) -
                          cc.ReachCentre(p0)) / hh;  // the centre's mean velocity over the step
      double lo[3], hi[3], speed2;
      SweepFreeStep(N, hh, Xc[0], Xc[1], Xc[2], Xc[3], Xc[4], Xc[5], Fp[0], Fp[1], Fp[2], im, m.gravity.data(),
                    u.data(), lo, hi, &speed2);
      // The rounding of the step's own update (v_i+ is recomputed there, up to an ulp) is covered.
      return cc.BoxMayTouch(lo, hi, p0, hh * std::sqrt(speed2) * (1 + 1e-12) + 1e-12);
    };
    // Multirate (contact.stepping: multirate, shoot.h): one step of the whole net with its
    // internal forces at the step's start, the contact substeps only for the nodes of the
    // primitives that can touch within the step.
    const bool analytic = cfg.contact.stepping == "analytic";
    const bool multirate = cfg.contact.stepping == "multirate" || analytic;
    std::vector<int> near_threads, near_nodes, active;
    std::vector<char> is_active(N, 0);
    std::vector<double> a_int;  // per active node: internal + gravity acceleration (AoS)
    // Analytic (contact.stepping: analytic, shoot.h): a step that starts with contacts takes them in
    // closed form (contact_oscillator.h) from one query at its start; a contact new at the step's end
    // (a second query) is added from where its linear path crossed the surface and the step redone
    // once; one still new after that rolls the step back to the multirate substeps.
    std::vector<NetContact> held;        // the contacts taken over the step (depth: at its start)
    std::vector<double> load_i, load_j;  // per held contact: its nodes' aligned loads (mass splitting)
    std::vector<double> share;           // per held contact: its force scale for the split (kg m)
    std::vector<char> held_thread(m.num_threads(), 0), held_node(N, 0);
    std::vector<double> start_rv;        // per active node: r, v at the step's start (6 each)
    auto weights = [](const NetContact& ct, double* wi, double* wj) {
      *wi = ct.node_j >= 0 ? 1 - ct.t : 1.0;
      *wj = ct.node_j >= 0 ? ct.t : 0.0;
    };
    auto is_held = [&](const NetContact& ct) -> char& {
      return ct.kind == NetContact::Kind::kThread ? held_thread[ct.index] : held_node[ct.index];
    };
    // The step of the active nodes and the target from the step's start with the contacts in `held`.
    const double max_travel = kMaxTravelOfRadius * cc.contact().contact_radius();
    // The stiffened skin (contact.h): the closed form is the linear spring of the law below
    // stiff_depth, so a step is taken in closed form only while every contact stays at or below
    // it (at the step's start, at its closed-form peaks, at the end query); else it is substepped.
    const bool stiffened = cfg.contact.stiffness_mass > 0;
    const double stiff_depth = stiffened ? cfg.contact.stiff_depth : std::numeric_limits<double>::infinity();
    // (Only where the law stiffens: a contact point lighter than m_k; a corner mass's is not.)
    auto beyond_soft = [&](const NetContact& ct, double depth) {
      return depth > stiff_depth && ct.mass < cfg.contact.stiffness_mass;
    };
    bool too_deep = false;  // a closed-form peak beyond stiff_depth in the last closed_form_step
    double peak_depth = 0;  // the last closed_form_step's deepest peak, and its peaks at their radius
    long peak_pierced = 0;
    const double min_share_depth = 0.01 * cc.contact().contact_radius();
    auto closed_form_step = [&](double hh, const RigidPose& pose0, const RigidPose& pose1) -> bool {
      peak_depth = 0;
      peak_pierced = 0;
      // Mass splitting (mass_split.h): each held contact's loads on its nodes, its partners on a
      // node counted by their normals' alignment and their force scales.
      const std::size_t C = held.size();
      load_i.resize(C);
      load_j.resize(C);
      share.resize(C);
      for (std::size_t c = 0; c < C; ++c) {
        const NetContact& ct = held[c];
        const int i = ct.node_i, j = ct.node_j;
        const double di = j >= 0 ? 1 - ct.t_deep : 1.0, dj = j >= 0 ? ct.t_deep : 0.0;
        Vector3d v_pt;
        for (int d = 0; d < 3; ++d) v_pt[d] = di * X[(3 + d) * N + i] + (j >= 0 ? dj * X[(3 + d) * N + j] : 0.0);
        const Vector3d arm0 = ct.point_W - pose0.p_WT;
        const double rate = -(v_pt - pose0.v_WT - pose0.w_WT.cross(arm0)).dot(ct.normal_W);
        share[c] = SplitForceScale(ct.mass, ct.depth, rate, hh, min_share_depth);
      }
      SplitLoads(held.data(), C, share.data(), load_i.data(), load_j.data());
      // The depth is measured at the axis point nearest the surface (t_deep), the force applied at
      // the contact point (t: the centroid of the penetration profile) with weights (wi, wj): the
      // depth's own coordinate x then obeys x'' = -mu f_n + b with the mobility
      // mu = (1 - t_deep) wi / m_i + t_deep wj / m_j (m_eff = 1 / mu when t_deep = t; with the loads
      // above). Returns mu for held contact c, its weights, and the velocities after the kick of the
      // depth point and of the contact point.
      auto motion = [&](std::size_t c, double* wi, double* wj, Vector3d* v_pt, Vector3d* v_cp) {
        const NetContact& ct = held[c];
        const int i = ct.node_i, j = ct.node_j;
        weights(ct, wi, wj);
        const double di = j >= 0 ? 1 - ct.t_deep : 1.0, dj = j >= 0 ? ct.t_deep : 0.0;
        for (int d = 0; d < 3; ++d) {
          (*v_pt)[d] = di * X[(3 + d) * N + i] + (j >= 0 ? dj * X[(3 + d) * N + j] : 0.0);
          (*v_cp)[d] = *wi * X[(3 + d) * N + i] + (j >= 0 ? *wj * X[(3 + d) * N + j] : 0.0);
        }
        return di * load_i[c] * im[i] + (j >= 0 ? dj * load_j[c] * im[j] : 0.0);
      };
      // The closed form holds each contact's normal and the surface's plane over the step: a contact
      // point moving farther than R / 4 (kMaxTravelOfRadius) relative to the target (a thread whipping round the
      // target) or one whose force hardly moves the point its depth is measured at (a thread pressed
      // at one end, deepest at the other: no one-coordinate oscillator) has the step substepped.
      for (std::size_t c = 0; c < C; ++c) {
        double wi, wj;
        Vector3d v_pt, v_cp;
        const double mu_x = motion(c, &wi, &wj, &v_pt, &v_cp);
        const Vector3d arm0 = held[c].point_W - pose0.p_WT;
        if (!(mu_x * held[c].mass >= kMinMobilityRatio) ||
            (v_cp - pose0.v_WT - pose0.w_WT.cross(arm0)).norm() * hh > max_travel || beyond_soft(held[c], held[c].depth))
          return false;
      }
      // Every active node's step without contact, as the whole net's symplectic Euler step moved it:
      // the kick of its internal forces, then the drift (the multirate step's structure, whose
      // contact substeps the closed form below replaces: the contact alone over the step). (Holding
      // the internal forces over the step instead, r + h v + h^2 a / 2, is not symplectic: the
      // threads' fast modes, run at h w ~ 2, grow.)
      for (int i : active)
        for (int d = 0; d < 3; ++d) {
          r[3 * i + d] = X[d * N + i];
          v[3 * i + d] = X[(3 + d) * N + i];
        }
      const double w = cfg.contact.frequency, zeta = cfg.contact.damping_ratio;
      const double mu = cfg.contact.friction_coefficient, vs = cfg.contact.friction_velocity;
      Vector3d J_T = Vector3d::Zero(), L_T = Vector3d::Zero();  // impulse and angular impulse on the target
      for (std::size_t c = 0; c < C; ++c) {
        const NetContact& ct = held[c];
        const int i = ct.node_i, j = ct.node_j;
        double wi, wj;
        Vector3d v_pt, v_cp;  // the depth point's, the contact point's
        const double mu_x = motion(c, &wi, &wj, &v_pt, &v_cp);
        const double ratio = mu_x * ct.mass;  // (frequency / w)^2: f_n = m_eff (w^2 x + 2 zeta w x')
        const Vector3d& n = ct.normal_W;
        // Relative to the target's material point there, over the step only the contact and the
        // target's own acceleration change the depth point's velocity.
        const Vector3d arm0 = ct.point_W - pose0.p_WT;
        const Vector3d arm1 = pose1.R_WT * (pose0.R_WT.transpose() * arm0);
        const Vector3d vT0 = pose0.v_WT + pose0.w_WT.cross(arm0), vT1 = pose1.v_WT + pose1.w_WT.cross(arm1);
        const Vector3d aT = (vT1 - vT0) / hh;
        const NormalContactStep osc = IntegrateNormalContact(ct.depth, -(v_pt - vT0).dot(n), aT.dot(n),
                                                             w * std::sqrt(ratio), zeta * std::sqrt(ratio), hh);
        const double Jn = osc.impulse / mu_x;
        const double M = 1 / (wi * load_i[c] * im[i] + (j >= 0 ? wj * load_j[c] * im[j] : 0.0));  // the contact point's share
        if (beyond_soft(ct, osc.peak)) {
          too_deep = true;  // (not noted: the step is substepped, analytic_step)
        } else {  // noted if the step is kept (analytic_step)
          peak_depth = std::max(peak_depth, osc.peak);
          const double radius =
              ct.kind == NetContact::Kind::kThread ? cc.contact().contact_radius() : cc.contact().node_radius(ct.index);
          if (osc.peak >= radius - 1e-9) ++peak_pierced;
        }
        // Friction: the regularised Coulomb law on the mean normal force, from the slip the step
        // would end with without it, and never more than stops that slip (an impulse cannot
        // reverse it: the explicit law's chatter at h w ~ 1).
        const Vector3d v_rel1 = v_cp - vT1;
        const Vector3d v_t = v_rel1 - v_rel1.dot(n) * n;
        const double slip = v_t.norm();
        Vector3d Jt = Vector3d::Zero();
        if (slip > 0) Jt = -std::min(mu * Jn * slip / std::sqrt(slip * slip + vs * vs), M * slip) / slip * v_t;
        const Vector3d J = Jn * n + Jt;
        // The node displacements: the normal one of the closed form, friction's as a force held over the step.
        const Vector3d D = osc.displacement / mu_x * n + 0.5 * hh * Jt;
        for (int d = 0; d < 3; ++d) {
          v[3 * i + d] += wi * J[d] * im[i];
          r[3 * i + d] += wi * D[d] * im[i];
          if (j >= 0) {
            v[3 * j + d] += wj * J[d] * im[j];
            r[3 * j + d] += wj * D[d] * im[j];
          }
        }
        J_T -= J;
        L_T -= arm0.cross(J);
      }
      body.Step(t, hh, J_T / hh, L_T / hh);
      out.target_impulse += J_T;
      t += hh;
      return true;
    };
    // The end query of an accepted closed-form step is the next step's start query (the same state;
    // a primitive outside this step's near lists cannot touch at its end): kept for it.
    std::vector<NetContact> next_held;
    bool have_next = false, reuse_next = false;
    auto analytic_step = [&](double hh, const RigidPose& pose0) {  // r, v: the step's start (AoS)
      if (reuse_next) {
        held = next_held;  // cc.last() is still that query's result (no query since)
      } else {
        const ContactResult& c0 = cc.ComputeSubset(r.data(), v.data(), pose0, near_threads, near_nodes, active);
        if (c0.num_contacts == 0) return false;  // a contact may start: the substeps see it
        held = cc.contact().contacts();
      }
      cc.NoteFirstContact(t, v.data(), pose0);   // (one that began in the last substep's drift)
      for (const NetContact& ct : held) is_held(ct) = 1;
      const double t0 = t;
      const Vector3d impulse0 = out.target_impulse;
      start_rv.resize(6 * active.size());
      for (std::size_t q = 0; q < active.size(); ++q)
        for (int d = 0; d < 3; ++d) {
          start_rv[6 * q + d] = r[3 * active[q] + d];
          start_rv[6 * q + 3 + d] = v[3 * active[q] + d];
        }
      auto restore = [&] {
        for (std::size_t q = 0; q < active.size(); ++q)
          for (int d = 0; d < 3; ++d) {
            r[3 * active[q] + d] = start_rv[6 * q + d];
            v[3 * active[q] + d] = start_rv[6 * q + 3 + d];
          }
        body.mutable_pose() = pose0;
        out.target_impulse = impulse0;
        t = t0;
      };
      // The target's contact-free motion over the step: the acceleration of its material points.
      const RigidPose pose1 = body.Advanced(t, hh, Vector3d::Zero(), Vector3d::Zero());
      bool accepted = false;
      for (int attempt = 0; attempt < 2 && !accepted; ++attempt) {
        too_deep = false;
        if (!closed_form_step(hh, pose0, pose1)) break;
        // A contact that started inside the step shows at its end (the next step's start).
        const ContactResult& c1 =
            cc.ComputeSubset(r.data(), v.data(), body.pose(), near_threads, near_nodes, active, /*trial=*/true);
        if (stiffened && !too_deep)
          for (const NetContact& ct : cc.contact().contacts()) too_deep = too_deep || beyond_soft(ct, ct.depth);
        if (too_deep) {  // the stiffened skin: substepped
          restore();
          break;
        }
        accepted = true;
        const std::size_t num_held = held.size();
        for (const NetContact& ct : cc.contact().contacts()) {
          if (c1.num_contacts == 0 || is_held(ct)) continue;
          accepted = false;
          if (attempt > 0) break;
          // Its depth at the step's start on the straight path its point took relative to the
          // target's (exact on a face): the closed form then finds the touch-down inside the step.
          const double di = ct.node_j >= 0 ? 1 - ct.t_deep : 1.0, dj = ct.node_j >= 0 ? ct.t_deep : 0.0;
          const int qi = static_cast<int>(std::find(active.begin(), active.end(), ct.node_i) - active.begin());
          Vector3d moved;  // how far the depth's point moved over the step
          for (int d = 0; d < 3; ++d) {
            moved[d] = di * (r[3 * ct.node_i + d] - start_rv[6 * qi + d]);
            if (ct.node_j >= 0) {
              const int qj = static_cast<int>(std::find(active.begin(), active.end(), ct.node_j) - active.begin());
              moved[d] += dj * (r[3 * ct.node_j + d] - start_rv[6 * qj + d]);
            }
          }
          const Vector3d arm = ct.point_W - moved - pose0.p_WT;
          const Vector3d target_moved = body.pose().p_WT + body.pose().R_WT * (pose0.R_WT.transpose() * arm) -
                                        (pose0.p_WT + arm);
          held.push_back(ct);
          held.back().depth = ct.depth + (moved - target_moved).dot(ct.normal_W);
        }
        for (std::size_t k = num_held; k < held.size(); ++k) is_held(held[k]) = 1;
        if (!accepted) {
          restore();
          if (attempt == 0) ++out.analytic_redone;
        }
      }
      for (const NetContact& ct : held) is_held(ct) = 0;
      // Only a kept step's depths count (ShotResult::max_penetration: the depths of the shot's
      // states): its closed-form peaks and its end query. A discarded trial (redone in closed form,
      // or substepped from the step's start) is no state of the shot; counting it reported depths
      // the shot never had (issue 11, draw 473 of seed 3 with the stiffened skin: 5.22 mm counted
      // with the trials, 1.93 mm over the states kept, the same shot).
      if (accepted) {
        cc.NoteQuery(cc.last());
        cc.NotePeaks(peak_depth, peak_pierced);
      } else {
        ++out.analytic_rollbacks;
      }
      have_next = accepted && cc.last().num_contacts > 0;
      if (have_next) next_held = cc.contact().contacts();
      return accepted;
    };
    auto multirate_step = [&](double hh, long sub) {  // Fp: the net's forces at the step's start
      const RigidPose pose0 = body.pose();
      to_aos(r.data(), v.data());  // the state at the step's start
      // Every node's kick and drift (the whole net's symplectic Euler step, no contact).
      for (int d = 0; d < 3; ++d) SymplecticEulerSoA(N, hh, m.gravity[d], Fp[d], im, &X[d * N], &X[(3 + d) * N]);
      // Margin: how far a node may move relative to the target in the step (its speed after the
      // kick, the target's own motion), with room for the contact's rebound and the rounding.
      const double spin = pose0.w_WT.norm() * (cc.contact().reach() + 1.0);
      double vmax2 = 0;
      for (int i = 0; i < N; ++i) {
        const Vector3d vi(X[3 * N + i], X[4 * N + i], X[5 * N + i]);
        vmax2 = std::max(vmax2, (vi - pose0.v_WT).squaredNorm());
      }
      const double margin = 1.25 * (std::sqrt(vmax2) + spin) * hh + 5e-4;
      cc.NearPrimitives(r.data(), pose0, margin, &near_threads, &near_nodes);
      if (near_threads.empty() && near_nodes.empty()) {
        cc.Skip();
        body.Step(t, hh, Vector3d::Zero(), Vector3d::Zero());
        t += hh;
        return;
      }
      active.clear();
      auto mark = [&](int i) {
        if (!is_active[i]) {
          is_active[i] = 1;
          active.push_back(i);
        }
      };
      for (int j : near_threads) {
        mark(m.ti[j]);
        mark(m.tj[j]);
      }
      for (int i : near_nodes) mark(i);
      // The active nodes restart from the step's start: the kick of the internal forces first
      // (as the whole net's step), then `sub` substeps of the contact alone.
      a_int.resize(3 * active.size());
      for (std::size_t q = 0; q < active.size(); ++q)
        for (int d = 0; d < 3; ++d) a_int[3 * q + d] = Fp[d][active[q]] * im[active[q]] + m.gravity[d];
      if (analytic && analytic_step(hh, pose0)) {
        ++out.analytic_steps;
        sub = 0;
      }
      for (std::size_t q = 0; q < active.size() && sub > 0; ++q)
        for (int d = 0; d < 3; ++d) v[3 * active[q] + d] += hh * a_int[3 * q + d];
      const double hs = hh / static_cast<double>(std::max(sub, 1L));
      for (long k = 0; k < sub; ++k) {
        const RigidPose& pose = body.pose();
        const ContactResult& c = cc.ComputeSubset(r.data(), v.data(), pose, near_threads, near_nodes, active);
        if (c.num_contacts > 0) cc.NoteFirstContact(t, v.data(), pose);
        const auto& f = cc.forces();
        for (int i : active)
          for (int d = 0; d < 3; ++d) {
            v[3 * i + d] += hs * f[3 * i + d] * im[i];
            r[3 * i + d] += hs * v[3 * i + d];
          }
        body.Step(t, hs, c.force_W, c.torque_W);
        out.target_impulse += hs * c.force_W;
        t += hs;
      }
      for (int i : active) {
        is_active[i] = 0;
        for (int d = 0; d < 3; ++d) {
          X[d * N + i] = r[3 * i + d];
          X[(3 + d) * N + i] = v[3 * i + d];
        }
      }
      out.near_substeps += sub;
      out.multirate_active += static_cast<long>(active.size());
      ++out.multirate_steps;
    };
    // The stiffened skin's own substeps (contact.stiff_step_fraction > 0; shoot.h): beyond
    // stiff_depth a contact point lighter than m_k is held by the spring m_k w^2, so the lightest
    // node under it rings at w_k = w sqrt(q), q = m_k / m_min (contact.h). The step_fraction
    // substep keeps that spring stable (h w sqrt(5) (sqrt(q) + zeta) < 2, h_near above) but not
    // resolved: on the default net (m_k 8 g, m_min 0.154 g: h w_k = 0.72) the truth's pierced
    // shots ring at the substep's period 2 (issue-11 notes of 2026-12-25). A substep of h_near
    // whose query holds a stiffened contact is split into stiff_fine equal ones with
    // h w_k <= stiff_step_fraction (substep below); elsewhere the substeps are h_near.
    const double h_stiff =
        std::min(cfg.contact.stiff_step_fraction / std::sqrt(stiff_q), stiff_stable) / cfg.contact.frequency;
    const double stiff_pieces = stiff_substeps ? std::max(1.0, std::ceil(h_near / h_stiff - 1e-9)) : 1.0;
    if (!(stiff_pieces <= kMaxStiffPieces))  // (a tiny key, or a net with a near-massless node)
      throw ConfigError("contact.stiff_step_fraction", FormatValue(cfg.contact.stiff_step_fraction),
                        "a value that splits a near-target substep into at most " + FormatValue(kMaxStiffPieces) +
                            " (here " + FormatValue(stiff_pieces) + ": stiffness_mass / lightest node " +
                            FormatValue(stiff_q) + ")");
    const long stiff_fine = static_cast<long>(stiff_pieces);
    auto stiffened_query = [&] {
      const ContactResult& c = cc.last();
      if (c.num_contacts == 0 || !(c.max_penetration > cfg.contact.stiff_depth)) return false;
      for (const NetContact& ct : cc.contact().contacts())
        if (ct.depth > cfg.contact.stiff_depth && ct.mass < cfg.contact.stiffness_mass) return true;
      return false;
    };
    // One symplectic Euler substep of hc of the coupled system; `near`: the broad phase passed;
    // `forces`: Fp already holds the net's forces at this state (the step's start, stepper.step
    // below). With contact.stiff_step_fraction its query at the start decides: when it holds a
    // stiffened contact the substep is taken as stiff_fine equal ones, each with its own query
    // and forces (Fp's forces at the start are reused only for a piece they were made for).
    // Returns the pieces taken (1 with the key off).
    auto substep = [&](double hc, bool near, bool forces) -> long {
      if (near) {
        to_aos(r.data(), v.data());
        cc.Compute(r.data(), v.data(), body.pose());
      } else {
        cc.Skip();
      }
      const long f = stiff_substeps && stiffened_query() ? stiff_fine : 1;
      const double hh = hc / static_cast<double>(f);
      for (long e = 0; e < f; ++e) {
        if (e > 0) {
          near = cc.MayTouch(Xc[0], Xc[1], Xc[2], 1, body.pose());
          if (near) {
            to_aos(r.data(), v.data());
            cc.Compute(r.data(), v.data(), body.pose());
          } else {
            cc.Skip();
          }
        }
        if (!(forces && e == 0 && (!stage || f == 1))) net_forces(hh);
        const ContactResult& c = cc.last();
        Vector3d Fc = Vector3d::Zero(), tau = Vector3d::Zero();
        if (near && c.num_contacts > 0) {
          const auto& fc = cc.forces();
          for (int i = 0; i < N; ++i)
            for (int d = 0; d < 3; ++d) Fp[d][i] += fc[3 * i + d];
          cc.NoteFirstContact(t, v.data(), body.pose());
          Fc = c.force_W;
          tau = c.torque_W;
        }
        for (int d = 0; d < 3; ++d) SymplecticEulerSoA(N, hh, m.gravity[d], Fp[d], im, &X[d * N], &X[(3 + d) * N]);
        body.Step(t, hh, Fc, tau);
        out.target_impulse += hh * Fc;
        t += hh;
      }
      return f;
    };
    stepper.step = [&](double hh) {
      reuse_next = have_next;  // only the step right after an accepted closed-form step
      have_next = false;
      net_forces(hh);  // at the step's start: the free step's, or the first substep's
      if (!free_step_may_touch(hh)) {
        substep(hh, false, true);
        return true;
      }
      const long sub = std::max(1L, static_cast<long>(std::ceil(hh / h_near - 1e-9)));
      if (multirate) {
        multirate_step(hh, sub);
        return true;
      }
      // (The split stage's forces in Fp are an impulse over hh: a substep of hh / sub takes its own;
      // with contact.stiff_step_fraction a substep whose query is stiffened is split: pieces counted.)
      for (long q = 0; q < sub; ++q)
        out.near_substeps += substep(hh / static_cast<double>(sub),
                                     q == 0 || cc.MayTouch(Xc[0], Xc[1], Xc[2], 1, body.pose()),
                                     q == 0 && (!stage || sub == 1));
      return true;
    };
    stepper.finite = [&] { return StateBounded(X.data(), X.size()) && StateBounded(body.pose().p_WT.data(), 3); };
    stepper.state = [&]() -> const double* {
      to_aos(s.data(), s.data() + n3);
      return s.data();
    };
    std::size_t k = 0;
    StateRecorder rec = [&](double tr, const double* y) {
      t = tr;  // exact output time (the substeps end on it)
      record(tr, y, body.pose(), cc.last().num_contacts, cc.last());
      return k++ == 0 || keep_going(k - 1);
    };
    res.status = DriveFixedSteps(times, h, stepper, rec, &res.stats.steps, &res.stats.fixed_step);
    res.stats.rhs_evals = res.stats.steps;
    res.stats.method = "explicit-symplectic-euler";
    out.final_state = s;
  } else {
    // CVODE or RK4 on the one ODE system.
    ShotOde ode(dyn, cc, body);
    std::vector<double> y(ode.size());
    std::copy(s.begin(), s.end(), y.begin());
    if (body.free()) ShotOde::WritePose(body.pose(), y.data() + 2 * n3);
    auto sample = [&](double t, const double* yy) {
      // Contact at the output time (also the first-contact detector of these methods).
      const RigidPose pose = ode.PoseOf(t, yy);
      ContactResult c;
      if (cc.MayTouch(yy, yy + 1, yy + 2, 3, pose)) {
        c = cc.Compute(yy, yy + n3, pose);
        cc.NoteFirstContact(t, yy + n3, pose);
      }
      record(t, yy, pose, c.num_contacts, c);
    };
    if (method == "explicit") {  // rk4
      const double w_c = cfg.contact.frequency * std::sqrt(5.0) * (1 + cfg.contact.damping_ratio);
      const double h = cfg.solver.fixed_step.is_auto ? std::min(AutoFixedStep(m, "rk4"), 2.78 / w_c)
                                                     : cfg.solver.fixed_step.value;
      const std::size_t n = y.size();
      std::vector<double> k1(n), k2(n), k3(n), k4(n), tmp(n);
      double t = times.front();
      FixedStepper stepper;
      auto rk4_step = [&](double hh) {
        ode.Rhs(t, y.data(), k1.data());
        Vector3d impulse = cc.last().force_W;
        for (std::size_t i = 0; i < n; ++i) tmp[i] = y[i] + 0.5 * hh * k1[i];
        ode.Rhs(t + 0.5 * hh, tmp.data(), k2.data());
        impulse += 2 * cc.last().force_W;
        for (std::size_t i = 0; i < n; ++i) tmp[i] = y[i] + 0.5 * hh * k2[i];
        ode.Rhs(t + 0.5 * hh, tmp.data(), k3.data());
        impulse += 2 * cc.last().force_W;
        for (std::size_t i = 0; i < n; ++i) tmp[i] = y[i] + hh * k3[i];
        ode.Rhs(t + hh, tmp.data(), k4.data());
        impulse += cc.last().force_W;
        out.target_impulse += hh / 6.0 * impulse;
        for (std::size_t i = 0; i < n; ++i) y[i] += hh / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
        t += hh;
      };
      const double h_near = cfg.contact.step_fraction / cfg.contact.frequency;
      stepper.step = [&](double hh) {
        if (!cc.MayTouch(y.data(), y.data() + 1, y.data() + 2, 3, ode.PoseOf(t, y.data()))) {
          rk4_step(hh);
          return true;
        }
        const long sub = std::max(1L, static_cast<long>(std::ceil(hh / h_near - 1e-9)));
        for (long q = 0; q < sub; ++q) rk4_step(hh / static_cast<double>(sub));
        out.near_substeps += sub;
        return true;
      };
      stepper.finite = [&] { return StateBounded(y.data(), y.size()); };
      stepper.state = [&]() -> const double* { return y.data(); };
      std::size_t k = 0;
      StateRecorder rec = [&](double tr, const double* yy) {
        t = tr;
        sample(tr, yy);
        return k++ == 0 || keep_going(k - 1);
      };
      res.status = DriveFixedSteps(times, h, stepper, rec, &res.stats.steps, &res.stats.fixed_step);
      res.stats.rhs_evals = 4 * res.stats.steps;
      res.stats.method = "explicit-rk4";
      out.final_state.assign(y.begin(), y.begin() + 2 * n3);
    } else {
      CvodeIntegrator cv(ode, NetCvodeOptions(cfg.solver, dyn.size(), ode.size()), times.front(), y.data());
      sample(times.front(), y.data());
      res.status = DriveCvode(cv, ode.size(), times, [&](std::size_t k, double t, const double* yy) {
        sample(t, yy);
        return keep_going(k);
      });
      out.final_state.assign(cv.state(), cv.state() + 2 * n3);
      res.stats.cvode = cv.Stats();
      res.stats.steps = res.stats.cvode.steps;
      res.stats.rhs_evals = res.stats.cvode.rhs_evals + res.stats.cvode.rhs_evals_ls;
      res.stats.jac_evals = res.stats.cvode.jac_evals;
    }
  }
  if (res.status.code == RunStatus::Code::kTimeout && stopped_at_verdict) {
    res.status.code = RunStatus::Code::kComplete;
    res.status.message = miss_proven_at >= 0 ? "stopped at the verdict: no contact possible after t = " +
                                                   FormatValue(miss_proven_at) + " s (capture.stop_at_verdict)"
                                             : "stopped at the verdict (capture.stop_at_verdict)";
  } else if (res.status.code == RunStatus::Code::kTimeout)
    res.status.message = stopped_by_caller ? "stopped by the caller at t = " + std::to_string(res.status.t_reached) + " s"
                                           : "wall-time limit solver.timeout = " + std::to_string(cfg.solver.timeout) +
                                                 " s reached at t = " + std::to_string(res.status.t_reached) + " s";
  res.wall_seconds = elapsed();
  out.contact_queries = cc.queries();
  out.contact_skipped = cc.skipped();
  out.contact_seconds = cc.seconds();
  out.max_penetration = cc.max_penetration();
  out.first_contact_penetration = cc.first_contact_penetration();
  out.pierced_queries = cc.pierced_queries();

  // The verdict, on what was simulated.
  CaptureEvidence ev;
  ev.t = out.contacts.t;
  ev.num_contacts = out.contacts.num_contacts;
  ev.first_contact_time = cc.first_contact_time();
  ev.approach_axis = cc.approach_axis();
  ev.num_nodes = N;
  ev.nodes = res.trajectory.positions.data();
  ev.target = out.target.p.data();
  out.verdict = EvaluateCapture(ev, cfg.capture);
  if (miss_proven_at >= 0 && res.status.code == RunStatus::Code::kComplete) {
    out.verdict.window_end = times.back();  // the proof covers the whole window
    out.verdict.note = "shot ended at t = " + FormatValue(miss_proven_at) +
                       " s: the net cannot reach the target before the window's end (capture.stop_at_verdict)";
  }
  if (res.status.code != RunStatus::Code::kComplete)
    out.verdict.note = "run ended early (" + res.status.name() + "): verdict at t = " +
                       std::to_string(out.verdict.window_end) + " s";
  return out;
}

void WriteShot(const std::string& dir, const ShootConfig& cfg, const std::string& resolved_yaml, const ShotResult& r) {
  namespace fs = std::filesystem;
  nlohmann::json extra;
  extra["verdict"] = r.verdict.ToJson();
  extra["contact"] = {{"queries", r.contact_queries},
                      {"culled", r.contact_skipped},
                      {"near_substeps", r.near_substeps},
                      {"seconds", r.contact_seconds},
                      {"narrow_phase", cfg.contact.narrow_phase},
                      {"max_penetration", r.max_penetration},
                      {"first_contact_penetration", r.first_contact_penetration},
                      {"pierced_queries", r.pierced_queries}};
  WriteNetShot(dir, cfg, resolved_yaml, r.net, extra);
  {
    CsvWriter csv((fs::path(dir) / "target.csv").string(),
                  {"t", "x", "y", "z", "qw", "qx", "qy", "qz", "vx", "vy", "vz", "wx", "wy", "wz"});
    const TargetTrajectory& tt = r.target;
    for (std::size_t k = 0; k < tt.t.size(); ++k)
      csv.Row({tt.t[k], tt.p[k].x(), tt.p[k].y(), tt.p[k].z(), tt.q[k][0], tt.q[k][1], tt.q[k][2], tt.q[k][3],
               tt.v[k].x(), tt.v[k].y(), tt.v[k].z(), tt.w[k].x(), tt.w[k].y(), tt.w[k].z()});
    csv.Close();
  }
  {
    CsvWriter csv((fs::path(dir) / "contacts.csv").string(),
                  {"t", "num_contacts", "max_penetration", "fx", "fy", "fz", "tx", "ty", "tz"});
    const ContactHistory& ch = r.contacts;
    for (std::size_t k = 0; k < ch.t.size(); ++k)
      csv.Row({ch.t[k], static_cast<double>(ch.num_contacts[k]), ch.max_penetration[k], ch.force[k].x(),
               ch.force[k].y(), ch.force[k].z(), ch.torque[k].x(), ch.torque[k].y(), ch.torque[k].z()});
    csv.Close();
  }
  WriteJson((fs::path(dir) / "verdict.json").string(), r.verdict.ToJson());
}

}  // namespace netcatch
