// netcatch/net/split_damping.h — eq. (3)'s thread dashpot as a stable stage of symplectic Euler
// (`solver.damping: split`, issue 9), so that a damped net takes the undamped net's step.
//
// Why: eq. (3)'s dashpot c_j = 2 xi k_j / omega_n1 is stiffness-proportional (C = beta K), so a
// damping ratio set at the net's slow breathing mode (xi 0.025 at 80-175 rad/s, data/nets/damped.yaml)
// damps the lumped threads' ~26,000 rad/s ringing at zeta ~ 4-9. Symplectic Euler with the dashpot
// in its force must then shorten its step to 2 / (w (sqrt(1 + zeta^2) + zeta)) (fixed_step.h), 6-14x
// below the undamped 2 / w.
//
// The split step (Lie splitting of the velocity update: Strang, SIAM J. Numer. Anal. 5 (1968) for
// splitting; explicit elastic and implicit damping forces in cloth: Bridson, Marino and Fedkiw,
// SCA 2003; Baraff and Witkin, SIGGRAPH 1998):
//   1. kick   v* = v_n + h M^-1 (T_spring(r_n) + F_ext(r_n, v_n) + G), eq. (3) without the c_j term;
//   2. damp   v_{n+1} = R(h M^-1 C) v*, C the dashpot matrix of the threads taut at r_n (thread j
//             with direction e_j: c_j e_j e_j^T between its two nodes), R a polynomial filter with
//             R(x) = 1 - x + O(x^2) (the force law's impulse -h C v on the slow modes: the net's
//             breathing, the motion the damping is set for) and 0 <= R(x) <= 1 on the whole spectrum
//             [0, h lambda_max] (the overdamped thread ringing is damped, never amplified);
//   3. drift  r_{n+1} = r_n + h v_{n+1}.
// R = P^2, P the shifted, damped Chebyshev polynomial of the RKC methods (Verwer, Hundsdorfer and
// Sommeijer, Numer. Math. 57 (1990); eps = 0.05) with slope -1/2 at 0: P(x) = T_s(w0 - w1 x / 2) /
// T_s(w0), |P| <= 1 on [0, X] for X <= 2 (1 + w0) / w1 ~ 3.9 s^2. The stage count s is the smallest
// that covers X = h lambda_max, lambda_max the Gershgorin bound max_i 2 sum_{j at i} c_j / m_i
// (damped.yaml at its step: X ~ 17, s = 3; the default net, data/nets/default.yaml: X ~ 37,
// s = 4): 2 s applications of C.
// (Beyond kMaxStages = 64, X > ~16,000, which only steps far above the stability limit or damping
// ratios of ~100 give, the filter is applied `repeats` times over h / repeats.)
// Why not a per-thread exact (or implicit) decay of each taut thread's stretch rate, one thread at a
// time (the first version, measured): such an update sees only the two end knots' reduced mass
// mu_j, so when c_j h / mu_j >> 1 (3-8 here) it removes at most mu_j u of the pair's relative
// momentum per step where the force law removes h c_j u: the slow breathing mode kept ~15 % of its
// damping (the ring-down of ThreadDamping.* returned 1.002 of the weights' speed instead of 0.924),
// and the exact-exponential form also froze the overdamped threads' creep (the spring's kick removed
// every step; the default net, then air_250g.yaml, blew up at 0.13 s). A polynomial in the whole
// M^-1 C acts on the net's modes, not on single threads.
// Properties (test/unit/split_damping_test.cc checks each):
//  - Momentum: the stage is carried as per-thread impulses g_j (on the first node along +e_j, on
//    the second along -e_j: every application of C is), so sum m v is unchanged to rounding; the
//    impulses act along the line of the two nodes, so angular momentum about any point is too.
//  - Dissipative, unconditionally stable: M^-1 C is symmetric in the mass inner product and
//    0 <= R <= 1 on its spectrum, so the kinetic energy never grows, for any h (the step only sets
//    the stage count). The step is then the undamped elastic bound 2 / w_max: on one oscillator
//    kick-damp-drift is [[1 - h^2 w^2 d, h d], [-h w^2 d, d]] with d = R in [0, 1]: determinant d,
//    trace 1 + d - h^2 w^2 d, inside the unit disc for h w < 2 and any d in [0, 1] (Jury; a
//    negative d, which a plain RKC polynomial gives, is unstable: hence the square).
//  - The one-sided law: eq. (3)'s T = k e + c e_dot acts only on a taut thread (l > l0 at r_n, as
//    the spring in the kick) and is clipped at T >= 0, so a shortening thread's dashpot may not push
//    harder than its spring pulls. Chosen treatment: each thread's stage impulse is bounded below
//    by minus the spring's impulse over the step, g_j >= -h k_j (l - l0_j), so that the thread's
//    total impulse in the step, h k_j (l - l0_j) + g_j, is never a push (for h -> 0 the force law's
//    clip: g_j ~ h c_j u >= -h k_j (l - l0_j) <=> T >= 0); where the force law would clip T to 0,
//    the thread's total impulse is 0 too. The bound only shrinks impulses of shortening threads;
//    the energy argument above is for the unbounded stage (the tests check the bounded one too).
//  - Deterministic: fixed thread order, no parallel reduction.
//  - First order in h (Lie splitting), as symplectic Euler is. It is an approximation of eq. (3)'s
//    force law, checked against the force law at its own short step, within the gap between two
//    such references (test/unit/split_damping_test.cc).
// Allocation-free per step: every buffer is sized in the constructor; the stage plans (stage count
// and coefficients) are cached for the last two step lengths (the free step and a contact substep).
#pragma once

#include <array>
#include <vector>

#include "netcatch/net/net_config.h"
#include "netcatch/net/net_model.h"

namespace netcatch {

class SplitDamping final {
 public:
  explicit SplitDamping(const NetModel& m);

  /// The damping stage as forces: given the positions and velocities at the step's start
  /// (X = {x, y, z, vx, vy, vz}, N each) and the forces of the kick without the dashpot (F = {Fx,
  /// Fy, Fz}, N each; NetDynamics::ForcesSoA with dashpot = false, plus any other force of the
  /// kick), adds to F the forces whose impulse over h is the stage's: afterwards the kick
  /// v += h (F / m + g) ends where kick-then-stage ends (to rounding), so the drivers' fused
  /// kick-drift (SymplecticEulerSoA) and everything that reads F (the contact's broad phase, the
  /// multirate substeps) see the damped step.
  void AddStageForces(double h, const double* const X[6], double* const F[3]);

  /// The stage itself on velocities v (vx, vy, vz, N each) in place, at positions r (x, y, z): for
  /// the tests. Returns the kinetic energy removed (J).
  double Apply(double h, const double* const r[3], double* const v[3]);

  /// Gershgorin bound on the eigenvalues of M^-1 C with every thread taut (1/s).
  double lambda_max() const { return lambda_max_; }
  /// The stage count s for step h (R = P^2 applies C 2 s times).
  int StagesFor(double h) { return PlanFor(h).stages; }

  const NetModel& model() const { return m_; }

 private:
  static constexpr int kMaxStages = 64;
  struct Plan {
    double h = -1;
    int stages = 0;
    int repeats = 1;                       // R(h A) = R(h A / repeats)^repeats when s would pass kMaxStages
    double kappa = 0;                      // w1 (h / repeats) / (2 w0) (s)
    std::array<double, kMaxStages + 1> mu{}, nu{};
  };
  const NetModel& m_;
  double lambda_max_ = 0;
  std::array<Plan, 2> plans_;
  int next_plan_ = 0;
  // Layout of the per-thread arrays: per family of grid threads (along rows: knots n, n + 1; along
  // columns: n, n + Ns) Ns zeros, then thread n at slot base_[f] + n for every knot n (zero where
  // there is no thread: across a row end, past the last row), then the 4 corner threads (slot
  // base_[2] + c): the grid kernel's families, so that each loop vectorises, and each knot reads its
  // four threads at fixed offsets (n, n - 1, n, n - Ns).
  int count_[2] = {0, 0}, off_[2] = {0, 0}, base_[3] = {0, 0, 0}, pad_ = 0, family_ = 0, slots_ = 0;
  std::vector<double> mask_;
  // Per thread at the step's start: unit direction (0 if slack), dashpot if taut (else 0), bound.
  std::vector<double> ex_, ey_, ez_, ce_, jmin_;
  std::array<std::vector<double>, 3> g_;   // per-thread impulses of the recurrence (N s)
  std::array<std::vector<double>, 3> j_;   // the current impulses as vectors g e (x, y, z)
  int result_ = 0;                         // which g_ holds the stage's impulses (j_ holds them as vectors)
  std::vector<double> v_, w_, ones_;       // scratch: 3N velocities after the kick, 3N stage velocities; N ones
  const Plan& PlanFor(double h);
  // w = v + s M^-1 B^T g for the impulse vectors in j_ (im = 1/m; ones and s = 1/h: forces).
  void Velocities(const double* const v[3], double s, const double* const im, double* const w[3]) const;
  // The stage's impulses into g_[result_] (and j_) for velocities v at positions r (neither changed).
  void Stage(double h, const double* const r[3], const double* const v[3]);
};

/// The Gershgorin bound max_i 2 sum_{j at i} c_j / m_i on the eigenvalues of M^-1 C with every
/// thread taut (1/s): SplitDamping::lambda_max() without building the stage.
double SplitDampingLambdaMax(const NetModel& m);

/// What the stage costs at step h on a net whose M^-1 C is bounded by lambda_max (the plan
/// SplitDamping::Apply / AddStageForces run): s Chebyshev stages (the fewest that cover
/// X = h lambda_max / repeats, at most 64), `repeats` passes of R = P^2 over h / repeats (1 unless
/// X > ~16,000), so 2 s repeats applications of C per step (0 without a dashpot: lambda_max 0).
/// X = h lambda_max is 4 zeta_max at the auto step (C = beta K: lambda_max = beta w^2, h = 2 / w),
/// zeta_max the damping ratio of the net's fastest mode: the count grows as sqrt(zeta_max) up to
/// zeta_max ~ 4,000 and linearly beyond (repeats ~ zeta_max / 4,000). A degenerate net
/// (net.first_natural_frequency 1e-9 on the physical net: X = 2.6e12, 1.6e8 repeats, 2.1e10
/// applications per step) would run for days: NetShotConfig::Validate refuses it up front
/// (net_model.cc, the explicit step's floor counting the stage's work). repeats is a double: it
/// need not fit an int (X infinite gives infinity).
struct SplitStageCount {
  int stages = 0;
  double repeats = 0;
  double applications = 0;  // 2 stages repeats
};
SplitStageCount CountSplitStages(double h, double lambda_max);

/// Whether a solver config takes eq. (3)'s dashpot as the split stage: solver.damping = split with
/// the explicit method's symplectic Euler (the other methods integrate the force law).
bool UsesSplitDamping(const SolverParams& s);

}  // namespace netcatch
