// eq. (3)'s dashpot as a stage of symplectic Euler. See split_damping.h.
#include "netcatch/net/split_damping.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace netcatch {

bool UsesSplitDamping(const SolverParams& s) {
  return s.damping == "split" && s.method == "explicit" && s.explicit_scheme == "symplectic-euler";
}

namespace {

// Chebyshev polynomials T_s(x) and T_s'(x).
void Chebyshev(int s, double x, double* T, double* dT) {
  double t0 = 1, t1 = x, d0 = 0, d1 = 1;
  if (s == 0) {
    *T = 1;
    *dT = 0;
    return;
  }
  for (int j = 2; j <= s; ++j) {
    const double t2 = 2 * x * t1 - t0, d2 = 2 * t1 + 2 * x * d1 - d0;
    t0 = t1;
    t1 = t2;
    d0 = d1;
    d1 = d2;
  }
  *T = t1;
  *dT = d1;
}

// The grid threads between knots n and n + off, n in [0, count) (split_damping.h "Layout"), written
// branch-free over structure-of-arrays so that the compiler vectorises them (as net_dynamics.cc's
// PairForces). Setup: unit direction, dashpot (0 unless taut and a thread: mask), impulse bound.
__attribute__((target_clones("avx2", "default"))) void PairSetup(
    int count, int off, const double* __restrict mask, const double* __restrict x, const double* __restrict y,
    const double* __restrict z, double l0, double c, double hk, double* __restrict ex, double* __restrict ey,
    double* __restrict ez, double* __restrict ce, double* __restrict jmin) {
  const double *x2 = x + off, *y2 = y + off, *z2 = z + off;
  for (int n = 0; n < count; ++n) {
    const double dx = x2[n] - x[n], dy = y2[n] - y[n], dz = z2[n] - z[n];
    const double l = std::sqrt(dx * dx + dy * dy + dz * dz);
    const double stretch = l - l0;
    const double taut = (stretch > 0.0 ? 1.0 : 0.0) * mask[n];
    const double inv_l = taut / (l > 1e-300 ? l : 1e-300);
    ex[n] = dx * inv_l;
    ey[n] = dy * inv_l;
    ez[n] = dz * inv_l;
    ce[n] = c * taut;
    jmin[n] = -hk * stretch * taut;
  }
}

// One Chebyshev stage on the pairs: go = mu gc + nu gp + a ce u, u = e . (w[n + off] - w[n]), and the
// impulse vectors J = go e for the next stage's velocities.
__attribute__((target_clones("avx2", "default"))) void PairStage(
    int count, int off, const double* __restrict wx, const double* __restrict wy, const double* __restrict wz,
    const double* __restrict ex, const double* __restrict ey, const double* __restrict ez,
    const double* __restrict ce, const double* __restrict gc, const double* __restrict gp, double mu, double nu,
    double a, double* __restrict go, double* __restrict jx, double* __restrict jy, double* __restrict jz) {
  const double *wx2 = wx + off, *wy2 = wy + off, *wz2 = wz + off;
  for (int n = 0; n < count; ++n) {
    const double u = (wx2[n] - wx[n]) * ex[n] + (wy2[n] - wy[n]) * ey[n] + (wz2[n] - wz[n]) * ez[n];
    const double g = mu * gc[n] + nu * gp[n] + a * ce[n] * u;
    go[n] = g;
    jx[n] = g * ex[n];
    jy[n] = g * ey[n];
    jz[n] = g * ez[n];
  }
}

// Per knot n of one component: out[n] = base[n] + s im[n] (jr[n] - jr[n - 1] + jc[n] - jc[n - ns]),
// the impulses of its (up to) four grid threads: first node of row thread n and column thread n,
// second node of row thread n - 1 and column thread n - ns (jr, jc padded with zeros before 0).
// (base may be out: the forces are summed in place.)
__attribute__((target_clones("avx2", "default"))) void KnotSum(int count, int ns, double s, const double* base,
                                                               const double* __restrict im,
                                                               const double* __restrict jr,
                                                               const double* __restrict jc, double* out) {
  const double* jr1 = jr - 1;
  const double* jcn = jc - ns;
  for (int n = 0; n < count; ++n) out[n] = base[n] + s * im[n] * ((jr[n] - jr1[n]) + (jc[n] - jcn[n]));
}

}  // namespace

SplitDamping::SplitDamping(const NetModel& m) : m_(m) {
  const int ns = m.ns, K = m.num_knots, N = m.num_nodes;
  bool grid = m.num_grid_threads == 2 * ns * (ns - 1) && m.num_threads() == m.num_grid_threads + 4;
  for (int t = 0; grid && t < m.num_grid_threads; ++t) {
    const int d = m.tj[t] - m.ti[t];
    grid = (d == 1 || d == ns) && m.l0[t] == m.l0[0] && m.k[t] == m.k[0] && m.c[t] == m.c[0];
  }
  if (!grid) throw std::invalid_argument("SplitDamping: the regular grid of BuildNetModel only");
  count_[0] = K - 1;
  count_[1] = K - ns;
  off_[0] = 1;
  off_[1] = ns;
  pad_ = ns;
  family_ = pad_ + K;             // slots per family: ns zeros, then thread n at pad_ + n (n < K)
  base_[0] = pad_;
  base_[1] = family_ + pad_;
  base_[2] = 2 * family_;          // the 4 corner threads
  slots_ = base_[2] + 4;
  mask_.assign(slots_, 0.0);
  for (int n = 0; n + 1 < K; ++n) mask_[base_[0] + n] = (n % ns != ns - 1) ? 1.0 : 0.0;  // not across a row end
  for (int n = 0; n < count_[1]; ++n) mask_[base_[1] + n] = 1.0;
  // Gershgorin: every eigenvalue of M^-1 C lies within max_i 2 sum_{j at i} c_j / m_i (as
  // MaxAngularFrequencyBound bounds M^-1 K).
  lambda_max_ = SplitDampingLambdaMax(m);
  for (auto* a : {&ex_, &ey_, &ez_, &ce_, &jmin_}) a->assign(slots_, 0.0);
  for (auto& g : g_) g.assign(slots_, 0.0);
  for (auto& j : j_) j.assign(slots_, 0.0);
  const std::size_t n3 = 3 * static_cast<std::size_t>(N);
  v_.assign(n3, 0.0);
  w_.assign(n3, 0.0);
  ones_.assign(N, 1.0);
}

namespace {

constexpr int kMaxStages = 64;     // SplitDamping::kMaxStages
constexpr double kEps = 0.05;      // the usual RKC damping (Verwer et al.): |P| <= 1 - O(eps) inside

// w0 = 1 + eps / s^2, w1 = T_s(w0) / T_s'(w0) of the damped Chebyshev polynomial with s stages.
void Coefficients(int s, double* w0, double* w1) {
  *w0 = 1 + kEps / (s * s);
  double T, dT;
  Chebyshev(s, *w0, &T, &dT);
  *w1 = T / dT;
}

}  // namespace

double SplitDampingLambdaMax(const NetModel& m) {
  // Gershgorin: every eigenvalue of M^-1 C lies within max_i 2 sum_{j at i} c_j / m_i (as
  // MaxAngularFrequencyBound bounds M^-1 K).
  const int N = m.num_nodes;
  std::vector<double> csum(N, 0.0);
  for (int t = 0; t < m.num_threads(); ++t) {
    csum[m.ti[t]] += m.c[t];
    csum[m.tj[t]] += m.c[t];
  }
  double lambda_max = 0;
  for (int n = 0; n < N; ++n) lambda_max = std::max(lambda_max, 2.0 * csum[n] * m.inv_mass[n]);
  return lambda_max;
}

SplitStageCount CountSplitStages(double h, double lambda_max) {
  // The smallest s whose P covers [0, X], X = h lambda_max: w0 - (w1 / 2) X >= -1; past
  // kMaxStages, the most stages over h / repeats.
  SplitStageCount n;
  double w0 = 1, w1 = 1;
  Coefficients(kMaxStages, &w0, &w1);
  const double cover_max = 2 * (1 + w0) / w1;  // the widest interval kMaxStages cover
  n.repeats = std::max(1.0, std::ceil(h * lambda_max / cover_max));
  const double X = h / n.repeats * lambda_max;
  int s = 1;
  for (; s < kMaxStages; ++s) {
    Coefficients(s, &w0, &w1);
    if (w0 - 0.5 * w1 * X >= -1) break;
  }
  n.stages = s;
  // Stage() returns before the recurrence when no thread has a dashpot.
  n.applications = lambda_max > 0 ? 2.0 * s * n.repeats : 0.0;
  return n;
}

const SplitDamping::Plan& SplitDamping::PlanFor(double h) {
  for (Plan& p : plans_)
    if (p.h == h) return p;
  Plan& p = plans_[next_plan_];
  next_plan_ = 1 - next_plan_;
  p.h = h;
  static_assert(kMaxStages == netcatch::kMaxStages);
  const SplitStageCount n = CountSplitStages(h, lambda_max_);
  // NetShotConfig::Validate refuses nets whose stage would take ~1e8 steps' work per simulated
  // second (net_model.cc); a count beyond an int is never run.
  if (!(n.repeats <= 1e9))
    throw std::invalid_argument("SplitDamping: " + std::to_string(n.repeats) + " repeats of the damping stage per step");
  p.repeats = static_cast<int>(n.repeats);
  const double hs = h / p.repeats;
  const int s = n.stages;
  double w0 = 1, w1 = 1;
  Coefficients(s, &w0, &w1);
  p.stages = s;
  p.kappa = 0.5 * w1 * hs / w0;
  p.mu[1] = 1;
  p.nu[1] = 0;
  double Tm2 = 1, Tm1 = w0;  // T_{j-2}(w0), T_{j-1}(w0)
  for (int j = 2; j <= s; ++j) {
    const double Tj = 2 * w0 * Tm1 - Tm2;
    p.mu[j] = 2 * w0 * Tm1 / Tj;
    p.nu[j] = -Tm2 / Tj;
    Tm2 = Tm1;
    Tm1 = Tj;
  }
  return p;
}

void SplitDamping::Velocities(const double* const v[3], double s, const double* const im, double* const w[3]) const {
  // w = v + s M^-1 B^T g from the impulse vectors j_ (im: 1/m, or ones for forces), the knots by
  // KnotSum, then the corner threads.
  const int K = m_.num_knots, N = m_.num_nodes;
  for (int d = 0; d < 3; ++d) {
    KnotSum(K, m_.ns, s, v[d], im, j_[d].data() + base_[0], j_[d].data() + base_[1], w[d]);
    for (int n = K; n < N; ++n) w[d][n] = v[d][n];
  }
  for (int c = 0; c < 4; ++c) {
    const int q = base_[2] + c, t = m_.num_grid_threads + c, i = m_.ti[t], k = m_.tj[t];
    for (int d = 0; d < 3; ++d) {
      w[d][i] += s * j_[d][q] * im[i];
      w[d][k] -= s * j_[d][q] * im[k];
    }
  }
}

void SplitDamping::Stage(double h, const double* const r[3], const double* const v[3]) {
  const int N = m_.num_nodes;
  // The taut threads' directions and dashpots at r (eq. (3): taut means l > l0), and the bound on a
  // shortening thread's impulse.
  for (int f = 0; f < 2; ++f) {
    const int b = base_[f];
    PairSetup(count_[f], off_[f], mask_.data() + b, r[0], r[1], r[2], m_.l0[0], m_.c[0], h * m_.k[0],
              ex_.data() + b, ey_.data() + b, ez_.data() + b, ce_.data() + b, jmin_.data() + b);
  }
  for (int c = 0; c < 4; ++c) {
    const int q = base_[2] + c, t = m_.num_grid_threads + c, i = m_.ti[t], j = m_.tj[t];
    const double dx = r[0][j] - r[0][i], dy = r[1][j] - r[1][i], dz = r[2][j] - r[2][i];
    const double l = std::sqrt(dx * dx + dy * dy + dz * dz);
    const double stretch = l - m_.l0[t];
    const bool taut = stretch > 0;
    const double inv_l = taut ? 1.0 / l : 0.0;
    ex_[q] = dx * inv_l;
    ey_[q] = dy * inv_l;
    ez_[q] = dz * inv_l;
    ce_[q] = taut ? m_.c[t] : 0.0;
    jmin_[q] = taut ? -h * m_.k[t] * stretch : 0.0;
  }
  for (auto* a : {&g_[0], &j_[0], &j_[1], &j_[2]}) std::fill(a->begin(), a->end(), 0.0);
  result_ = 0;
  if (m_.c[0] == 0 && m_.c[m_.num_grid_threads] == 0) return;  // no dashpot
  const Plan& p = PlanFor(h);
  const double* im = m_.inv_mass.data();
  double* W[3] = {&w_[0], &w_[N], &w_[2 * N]};
  // The Chebyshev recurrence of P, twice (per repeat), on the impulses: g_j = mu_j g_{j-1} +
  // nu_j g_{j-2} + mu_j kappa c u(U_{j-1}), u = e . (U_second - U_first) the stretch rate at the
  // velocities U = v + M^-1 B^T g. Buffers rotate: cur = g_{j-1}, prev = g_{j-2}, out = g_j;
  // j_ holds the impulse vectors g_{j-1} e.
  int cur = 0, prev = 1, out = 2;
  for (int pass = 0; pass < 2 * p.repeats; ++pass)
    for (int j = 1; j <= p.stages; ++j) {
      if (j == 1) std::copy(g_[cur].begin(), g_[cur].end(), g_[prev].begin());  // (nu_1 = 0)
      Velocities(v, 1.0, im, W);
      const double mu = p.mu[j], nu = p.nu[j], a = p.mu[j] * p.kappa;
      const double *gc = g_[cur].data(), *gp = g_[prev].data();
      double* go = g_[out].data();
      for (int f = 0; f < 2; ++f) {
        const int b = base_[f];
        PairStage(count_[f], off_[f], W[0], W[1], W[2], ex_.data() + b, ey_.data() + b, ez_.data() + b,
                  ce_.data() + b, gc + b, gp + b, mu, nu, a, go + b, j_[0].data() + b, j_[1].data() + b,
                  j_[2].data() + b);
      }
      for (int c = 0; c < 4; ++c) {
        const int q = base_[2] + c, t = m_.num_grid_threads + c, i = m_.ti[t], k = m_.tj[t];
        const double u = (W[0][k] - W[0][i]) * ex_[q] + (W[1][k] - W[1][i]) * ey_[q] + (W[2][k] - W[2][i]) * ez_[q];
        go[q] = mu * gc[q] + nu * gp[q] + a * ce_[q] * u;
        j_[0][q] = go[q] * ex_[q];
        j_[1][q] = go[q] * ey_[q];
        j_[2][q] = go[q] * ez_[q];
      }
      const int old_prev = prev;
      prev = cur;
      cur = out;
      out = old_prev;
    }
  // eq. (3)'s one-sided law: a shortening thread's dashpot never pushes harder than its spring pulls.
  double* g = g_[cur].data();
  for (int q = 0; q < slots_; ++q) {
    g[q] = std::max(g[q], jmin_[q]);
    j_[0][q] = g[q] * ex_[q];
    j_[1][q] = g[q] * ey_[q];
    j_[2][q] = g[q] * ez_[q];
  }
  result_ = cur;
}

double SplitDamping::Apply(double h, const double* const r[3], double* const v[3]) {
  const int N = m_.num_nodes;
  auto kinetic = [&] {
    double e = 0;
    for (int n = 0; n < N; ++n) e += 0.5 * m_.mass[n] * (v[0][n] * v[0][n] + v[1][n] * v[1][n] + v[2][n] * v[2][n]);
    return e;
  };
  const double e0 = kinetic();
  Stage(h, r, v);
  double* W[3] = {&w_[0], &w_[N], &w_[2 * N]};
  Velocities(v, 1.0, m_.inv_mass.data(), W);
  for (int d = 0; d < 3; ++d) std::copy(W[d], W[d] + N, v[d]);
  return e0 - kinetic();
}

void SplitDamping::AddStageForces(double h, const double* const X[6], double* const F[3]) {
  const int N = m_.num_nodes;
  const double* im = m_.inv_mass.data();
  double* V[3] = {&v_[0], &v_[N], &v_[2 * N]};
  // The velocities after the kick, as SymplecticEulerSoA computes them.
  for (int d = 0; d < 3; ++d) {
    const double g = m_.gravity[d];
    for (int n = 0; n < N; ++n) V[d][n] = X[3 + d][n] + h * (F[d][n] * im[n] + g);
  }
  Stage(h, X, V);
  // The impulses as forces over h, equal and opposite per thread: F += B^T g / h.
  Velocities(F, 1.0 / h, ones_.data(), F);
}

}  // namespace netcatch
