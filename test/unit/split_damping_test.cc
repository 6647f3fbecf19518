// eq. (3)'s dashpot as a split stage of symplectic Euler (solver.damping split, split_damping.h):
//  * the stage conserves linear and angular momentum to rounding on a random taut net, for any h;
//  * it never adds kinetic energy, and reports what it removed;
//  * one thread alone: its stretch rate scaled by R(h c / mu) in [0, 1], 1 - h c / mu to first order,
//    and on a shortening thread never more push than the spring's pull over the step (T >= 0);
//  * the auto step does not shrink for damping (the undamped 2 / w), and the key is validated;
//  * a damped flight (damped.yaml, air_250g.yaml) with the split at its step against eq. (3)'s
//    force law at its own (short) step: node positions and mouth area within the gap between the
//    reference and the reference at half its step, times a stated factor;
//  * the same config gives the same output, bit for bit.
// (The ring-down of ThreadDamping.* with the split: net_physics_test; allocation: alloc_test.)
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "netcatch/core/config.h"
#include "netcatch/net/fixed_step.h"
#include "netcatch/net/net_config.h"
#include "netcatch/net/net_dynamics.h"
#include "netcatch/net/net_model.h"
#include "netcatch/net/net_shot.h"
#include "netcatch/net/opening.h"
#include "netcatch/net/split_damping.h"
#include "test_util.h"

namespace netcatch {
namespace {

// A net in structure-of-arrays form: positions stretched to 1.2x the rest grid (every grid thread
// taut) with a random jitter, random velocities (seeded): threads lengthening and shortening.
struct SoANet {
  NetShotConfig cfg;
  NetModel m;
  std::vector<double> r, v;  // 3 x N each (x..., y..., z...)
  const double* R[3];
  double* V[3];
  explicit SoANet(const std::vector<std::string>& sets, unsigned seed = 9)
      : cfg(test::Config(sets)), m(BuildNetModel(cfg.net, cfg.gravity)) {
    const int N = m.num_nodes;
    const std::vector<double> s = FoldedLaunchState(m, cfg.net, cfg.launch);
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> jitter(0.0, 0.002), speed(0.0, 5.0);
    r.resize(3 * N);
    v.resize(3 * N);
    for (int n = 0; n < N; ++n)
      for (int d = 0; d < 3; ++d) {
        r[d * N + n] = 12.0 * s[3 * n + d] + jitter(rng);  // fold_scale 0.1: 1.2x the rest grid
        v[d * N + n] = s[3 * N + 3 * n + d] + speed(rng);
      }
    for (int d = 0; d < 3; ++d) {
      R[d] = &r[d * N];
      V[d] = &v[d * N];
    }
  }
  int TautThreads() const {
    int taut = 0;
    const int N = m.num_nodes;
    for (int t = 0; t < m.num_threads(); ++t) {
      double l2 = 0;
      for (int d = 0; d < 3; ++d) l2 += std::pow(r[d * N + m.tj[t]] - r[d * N + m.ti[t]], 2);
      taut += std::sqrt(l2) > m.l0[t];
    }
    return taut;
  }
  std::array<double, 3> Momentum() const {
    std::array<double, 3> p{0, 0, 0};
    for (int n = 0; n < m.num_nodes; ++n)
      for (int d = 0; d < 3; ++d) p[d] += m.mass[n] * V[d][n];
    return p;
  }
  std::array<double, 3> AngularMomentum() const {  // about the origin
    std::array<double, 3> L{0, 0, 0};
    for (int n = 0; n < m.num_nodes; ++n) {
      const double x = R[0][n], y = R[1][n], z = R[2][n], vx = V[0][n], vy = V[1][n], vz = V[2][n];
      L[0] += m.mass[n] * (y * vz - z * vy);
      L[1] += m.mass[n] * (z * vx - x * vz);
      L[2] += m.mass[n] * (x * vy - y * vx);
    }
    return L;
  }
  double Kinetic() const {
    double e = 0;
    for (int n = 0; n < m.num_nodes; ++n)
      e += 0.5 * m.mass[n] * (V[0][n] * V[0][n] + V[1][n] * V[1][n] + V[2][n] * V[2][n]);
    return e;
  }
  double MomentumScale() const {  // sum m |v|: the size of the rounding of a momentum sum
    double s = 0;
    for (int n = 0; n < m.num_nodes; ++n)
      s += m.mass[n] * std::sqrt(V[0][n] * V[0][n] + V[1][n] * V[1][n] + V[2][n] * V[2][n]);
    return s;
  }
};

// The nylon damping of damped.yaml on the default net: xi 0.025 at 175 rad/s.
// (The sets select the split: 100x critical damping puts the force law's auto step below its floor.)
const std::vector<std::string> kNylon = {"net.damping_ratio=0.025", "net.first_natural_frequency=175",
                                         "solver.damping=split"};

TEST(SplitDamping, StageConservesMomentumAndAngularMomentum) {
  for (const double h : {1e-6, 6.7e-5, 1e-3, 1.0}) {  // from far below the step to the overdamped limit
    SoANet net(kNylon);
    ASSERT_GT(net.TautThreads(), net.m.num_grid_threads) << "the stretched net must be taut";
    SplitDamping stage(net.m);
    const auto p0 = net.Momentum(), L0 = net.AngularMomentum();
    const double e0 = net.Kinetic(), scale = net.MomentumScale();
    const double removed = stage.Apply(h, net.R, net.V);
    const auto p1 = net.Momentum(), L1 = net.AngularMomentum();
    double lever = 0;  // the largest |r|: angular momentum's rounding scale
    for (int n = 0; n < net.m.num_nodes; ++n)
      lever = std::max(lever, std::sqrt(std::pow(net.R[0][n], 2) + std::pow(net.R[1][n], 2) + std::pow(net.R[2][n], 2)));
    for (int d = 0; d < 3; ++d) {
      EXPECT_NEAR(p1[d], p0[d], 1e-14 * scale) << "h " << h << " component " << d;
      EXPECT_NEAR(L1[d], L0[d], 1e-14 * scale * lever) << "h " << h << " component " << d;
    }
    EXPECT_GT(removed, 1e-6 * e0) << "h " << h << ": the stage must damp a taut, moving net";
  }
  // The drivers' form (AddStageForces: the stage's impulses as forces over h, on top of the kick's
  // forces, here none and no gravity): the forces sum to zero, and so do their moments.
  for (const double h : {6.7e-5, 1e-3}) {
    SoANet net({"net.damping_ratio=0.025", "net.first_natural_frequency=175", "solver.damping=split",
                "gravity=[0, 0, 0]"});
    SplitDamping stage(net.m);
    const int N = net.m.num_nodes;
    std::vector<double> F(3 * N, 0.0);
    const double* X[6] = {net.R[0], net.R[1], net.R[2], net.V[0], net.V[1], net.V[2]};
    double* Fp[3] = {&F[0], &F[N], &F[2 * N]};
    stage.AddStageForces(h, X, Fp);
    double sum[3] = {0, 0, 0}, moment[3] = {0, 0, 0}, scale = 0, lever = 0;
    for (int n = 0; n < N; ++n) {
      const double f[3] = {Fp[0][n], Fp[1][n], Fp[2][n]}, r[3] = {X[0][n], X[1][n], X[2][n]};
      for (int d = 0; d < 3; ++d) sum[d] += f[d];
      moment[0] += r[1] * f[2] - r[2] * f[1];
      moment[1] += r[2] * f[0] - r[0] * f[2];
      moment[2] += r[0] * f[1] - r[1] * f[0];
      scale += test::Norm3(f);
      lever = std::max(lever, test::Norm3(r));
    }
    ASSERT_GT(scale, 0.0);
    for (int d = 0; d < 3; ++d) {
      EXPECT_NEAR(sum[d], 0.0, 1e-14 * scale) << "h " << h << " component " << d;
      EXPECT_NEAR(moment[d], 0.0, 1e-14 * scale * lever) << "h " << h << " component " << d;
    }
  }
}

TEST(SplitDamping, StageNeverAddsEnergy) {
  // Random states (seeds) and steps; damping ratios from nylon's to 100x critical.
  for (const std::string xi : {"0.025", "1", "100"})
    for (unsigned seed = 1; seed <= 5; ++seed)
      for (const double h : {1e-6, 6.7e-5, 1e-3}) {
        SoANet net({"net.damping_ratio=" + xi, "net.first_natural_frequency=175", "solver.damping=split"}, seed);
        SplitDamping stage(net.m);
        const double e0 = net.Kinetic();
        const double removed = stage.Apply(h, net.R, net.V);
        const double e1 = net.Kinetic();
        EXPECT_LE(e1, e0) << "xi " << xi << " seed " << seed << " h " << h;
        EXPECT_GE(removed, 0.0);
        EXPECT_NEAR(e0 - e1, removed, 1e-9 * e0) << "the stage's own account of what it removed";
      }
}

// One taut thread alone: the 2 x 2 net with every other thread slack (knots 2, 3 and the corner
// masses inside the rest lengths), knot 1 at l0 (1 + 1e-4) from knot 0 along x.
struct OneThread {
  NetModel m;
  std::vector<double> r, v;
  const double* R[3];
  double* V[3];
  double l0, stretch;
  OneThread(double u, const std::vector<std::string>& sets) : m([&] {
      std::vector<std::string> s = {"net.nodes_per_side=2"};
      s.insert(s.end(), sets.begin(), sets.end());
      const NetShotConfig c = test::Config(s);
      return BuildNetModel(c.net, c.gravity);
    }()) {
    const int N = m.num_nodes;
    r.assign(3 * N, 0.0);
    v.assign(3 * N, 0.0);
    l0 = m.l0[0];
    EXPECT_EQ(m.ti[0], 0);
    EXPECT_EQ(m.tj[0], 1);
    stretch = 1e-4 * l0;
    r[1] = l0 + stretch;                     // knot 1
    r[2] = 0.5 * l0, r[N + 2] = 0.1 * l0;    // knot 2
    r[3] = 0.5 * l0, r[N + 3] = -0.1 * l0;   // knot 3
    for (int c = 0; c < 4; ++c)              // each corner mass on its knot
      for (int d = 0; d < 3; ++d) r[d * N + m.corner_node[c]] = r[d * N + c];
    v[0] = -0.5 * u;  // knots 0 and 1 separating at u along x (shortening if u < 0)
    v[1] = 0.5 * u;
    for (int d = 0; d < 3; ++d) {
      R[d] = &r[d * N];
      V[d] = &v[d * N];
    }
  }
  double Impulse() const { return m.mass[0] * (v[0] - (-0.5 * u0)); }  // on knot 0 along +x
  double u0 = 0;
};

// One taut thread alone: M^-1 C has the one eigenvalue lambda = c / mu (mu the two knots' reduced
// mass) on the pair's relative motion, so the stage scales the stretch rate u by R(h lambda): the
// force law's 1 - h lambda to first order, within [0, 1] however overdamped; the other nodes keep
// their velocities.
TEST(SplitDamping, OneThreadIsFilteredAndNeverPushes) {
  const double h = 6.7e-5;
  for (const std::string xi : {"1e-5", "0.025", "100"}) {
    OneThread net(1.0, {"net.damping_ratio=" + xi, "net.first_natural_frequency=175", "solver.damping=split"});
    net.u0 = 1.0;
    SplitDamping stage(net.m);
    stage.Apply(h, net.R, net.V);
    const double mi = net.m.mass[0], mj = net.m.mass[1], mu = mi * mj / (mi + mj), c = net.m.c[0];
    const double x = c * h / mu, ratio = net.v[1] - net.v[0];  // u after / u before (1 m/s)
    std::printf("[ one thread ] xi %s: h lambda %.3g, u ratio %.6f (stages %d)\n", xi.c_str(), x, ratio,
                stage.StagesFor(h));
    EXPECT_GE(ratio, 0.0) << "xi " << xi;
    EXPECT_LE(ratio, 1.0) << "xi " << xi;
    if (x < 0.01) {
      EXPECT_NEAR(ratio, 1 - x, x * x) << "xi " << xi << ": the force law's impulse h c u";
    }
    EXPECT_NEAR(net.Impulse(), mu * (1 - ratio), 1e-12) << "xi " << xi;  // on knot 0 along +x
    for (int n = 2; n < net.m.num_nodes; ++n) EXPECT_EQ(net.v[n], 0.0) << "node " << n << " is on slack threads only";
  }
  // Shortening at 1 m/s with a 1e-4 stretch: the filter would push (impulse < 0) far harder than the
  // spring's pull over the step, h k (l - l0); the stage stops at minus that.
  {
    OneThread net(-1.0, {"net.damping_ratio=100", "net.first_natural_frequency=175", "solver.damping=split"});
    net.u0 = -1.0;
    SplitDamping stage(net.m);
    stage.Apply(h, net.R, net.V);
    const double mi = net.m.mass[0], mj = net.m.mass[1], mu = mi * mj / (mi + mj);
    const double spring = h * net.m.k[0] * net.stretch;
    ASSERT_GT(0.5 * mu, 2 * spring) << "the case must be one where the bound acts";
    EXPECT_NEAR(net.Impulse(), -spring, 1e-9 * spring);
  }
  // Slack: nothing.
  {
    OneThread net(1.0, kNylon);
    net.r[1] = net.l0 * (1 - 1e-9);
    SplitDamping stage(net.m);
    EXPECT_EQ(stage.Apply(h, net.R, net.V), 0.0);
    EXPECT_EQ(net.v[0], -0.5);
  }
}

TEST(SplitDamping, AutoStepIsTheUndampedOneAndTheKeyIsValidated) {
  for (const char* net : {"damped.yaml", "air_250g.yaml"}) {
    const NetShotConfig s = LoadConfig<NetShotConfig>(DataDir() + "/nets/" + net, {"solver.damping=split"});
    const NetModel m = BuildNetModel(s.net, s.gravity);
    const double w = MaxAngularFrequencyBound(m);
    EXPECT_TRUE(UsesSplitDamping(s.solver));
    EXPECT_DOUBLE_EQ(AutoFixedStep(m, "symplectic-euler", true), 2.0 / w) << net;
    EXPECT_LT(AutoFixedStep(m, "symplectic-euler", false), 0.25 * 2.0 / w) << net << ": the force law's step";
    // The shots take those steps.
    const NetShotResult rs = SimulateNet(LoadConfig<NetShotConfig>(DataDir() + "/nets/" + net,
                                                                   {"solver.damping=split", "duration=0.002"}));
    const NetShotResult rf = SimulateNet(LoadConfig<NetShotConfig>(DataDir() + "/nets/" + net,
                                                                   {"solver.damping=force", "duration=0.002"}));
    EXPECT_LE(rs.stats.fixed_step, 2.0 / w);
    EXPECT_GT(rs.stats.fixed_step, 0.9 * 2.0 / w) << net;
    EXPECT_GT(rs.stats.fixed_step, 4 * rf.stats.fixed_step) << net;
  }
  // Split is symplectic Euler's: RK4 and the CVODE methods keep the dashpot in the force.
  EXPECT_FALSE(UsesSplitDamping(test::Config({"solver.damping=split", "solver.explicit_scheme=rk4"}).solver));
  EXPECT_FALSE(UsesSplitDamping(test::Config({"solver.damping=split", "solver.method=bdf-klu"}).solver));
  EXPECT_FALSE(UsesSplitDamping(test::Config({}).solver)) << "the default stays force";
  // The named sets select it.
  for (const char* file : {"nets/damped.yaml", "nets/air_250g.yaml", "scenarios/net_air_250g.yaml"})
    EXPECT_EQ(LoadConfig<NetShotConfig>(DataDir() + "/" + file, {}).solver.damping, "split") << file;
  try {
    test::Config({"solver.damping=implicit"});
    ADD_FAILURE() << "no error for solver.damping=implicit";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "solver.damping") << e.what();
    EXPECT_NE(std::string(e.what()).find("implicit"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("split"), std::string::npos) << e.what();
  }
}

// The stage's cost as the config check and the shot estimate count it (CountSplitStages,
// SplitDampingLambdaMax, shot_cost.h) is the plan the stage runs: the same bound on M^-1 C and the
// same stage count, for the nets and steps from the physical default to a 1e-9 m corner thread, and
// 2 s x repeats applications per step.
TEST(SplitDamping, CountedStagesAreThePlanTheStageRuns) {
  for (const std::vector<std::string>& sets :
       {kNylon, std::vector<std::string>{"net.damping_ratio=0.025", "net.first_natural_frequency=80", "solver.damping=split",
                                         "net.corner_mass=0.25"},
        {"net.damping_ratio=100", "net.first_natural_frequency=80", "solver.damping=split", "net.corner_mass=0.25"},
        {"net.damping_ratio=0.025", "net.first_natural_frequency=80", "solver.damping=split", "net.corner_mass=0.25",
         "net.corner_thread_length=1e-4"}}) {
    const NetShotConfig c = test::Config(sets);
    const NetModel m = BuildNetModel(c.net, c.gravity);
    SplitDamping stage(m);
    EXPECT_EQ(SplitDampingLambdaMax(m), stage.lambda_max());
    const double h0 = AutoFixedStep(m, "symplectic-euler", true);
    for (const double h : {h0, 0.3 * h0, 1e-3}) {
      const SplitStageCount n = CountSplitStages(h, stage.lambda_max());
      EXPECT_EQ(n.stages, stage.StagesFor(h)) << sets[1] << " h " << h;
      EXPECT_GE(n.repeats, 1.0);
      EXPECT_EQ(n.applications, 2.0 * n.stages * n.repeats);
      std::printf("[ stage count ] %s %s: h %.3g s, h lambda %.3g, %d stages x %.0f repeats\n", sets[0].c_str(),
                  sets.back().c_str(), h, h * stage.lambda_max(), n.stages, n.repeats);
    }
  }
  // No dashpot: no work (Stage returns before the recurrence); an infinite X is counted, not cast.
  EXPECT_EQ(CountSplitStages(1e-4, 0.0).applications, 0.0);
  EXPECT_TRUE(std::isinf(CountSplitStages(1e-4, std::numeric_limits<double>::infinity()).applications));
}

// Node distance (largest over the nodes, RMS over the output times up to t_end) and the largest
// mouth-fraction difference of two shots of the same net.
struct Gap {
  double nodes_rms = 0, nodes_max = 0, mouth = 0;
};
Gap Between(const NetShotResult& a, const NetShotResult& b, const NetShotConfig& cfg) {
  Gap g;
  const int N = a.model.num_nodes;
  const std::size_t K = std::min(a.trajectory.t.size(), b.trajectory.t.size());
  double sum = 0;
  for (std::size_t k = 0; k < K; ++k) {
    const double *pa = a.trajectory.at(k), *pb = b.trajectory.at(k);
    double worst = 0;
    for (int n = 0; n < N; ++n) worst = std::max(worst, std::sqrt(std::pow(pa[3 * n] - pb[3 * n], 2) +
                                                                  std::pow(pa[3 * n + 1] - pb[3 * n + 1], 2) +
                                                                  std::pow(pa[3 * n + 2] - pb[3 * n + 2], 2)));
    sum += worst * worst;
    g.nodes_max = std::max(g.nodes_max, worst);
  }
  g.nodes_rms = std::sqrt(sum / K);
  const auto ha = OpeningHistory(a.model, a.trajectory, cfg.launch.direction);
  const auto hb = OpeningHistory(b.model, b.trajectory, cfg.launch.direction);
  for (std::size_t k = 0; k < std::min(ha.size(), hb.size()); ++k)
    g.mouth = std::max(g.mouth, std::fabs(ha[k].mouth_fraction - hb[k].mouth_fraction));
  return g;
}

// The split against eq. (3)'s force law. Reference: symplectic Euler with the dashpot in the force
// at its own auto step (the damped limit), and the same at half that step: their gap is how well the
// reference itself is known (its step error, and the crumpling net's sensitivity that amplifies it;
// the chaos floor). The split is a different first-order discretisation (its dashpot is exact, its
// coupling to the spring lagged by a step, at a step 6-14x longer), so its gap to the reference is
// allowed a stated multiple of the floor: 3x on node positions and 0.03 + 3x on the mouth fraction.
// Over the opening and the working range (0.45 s: 8.5 m along the axis for air_250g).
TEST(SplitDamping, DampedFlightAgreesWithTheForceLaw) {
  struct Case {
    const char* file;
    std::vector<std::string> sets;
  };
  for (const Case& c : {Case{"nets/damped.yaml", {}}, Case{"scenarios/net_air_250g.yaml", {}}}) {
    std::vector<std::string> base = c.sets;
    base.insert(base.end(), {"duration=0.45", "output.rate_hz=200", "solver.method=explicit"});
    auto run = [&](const std::string& damping, double step_factor) {
      std::vector<std::string> sets = base;
      sets.push_back("solver.damping=" + damping);
      NetShotConfig cfg = LoadConfig<NetShotConfig>(DataDir() + "/" + c.file, sets);
      if (step_factor != 1) {
        const NetModel m = BuildNetModel(cfg.net, cfg.gravity);
        cfg.solver.fixed_step = AutoDouble::Of(step_factor * AutoFixedStep(m, "symplectic-euler", damping == "split"));
      }
      NetShotResult r = SimulateNet(cfg);
      EXPECT_TRUE(r.status.ok()) << c.file << " " << damping << ": " << r.status.message;
      return r;
    };
    const NetShotConfig cfg = LoadConfig<NetShotConfig>(DataDir() + "/" + c.file, base);
    const NetShotResult ref = run("force", 1), ref2 = run("force", 0.5), split = run("split", 1);
    const Gap floor = Between(ref, ref2, cfg), gap = Between(split, ref, cfg);
    std::printf("[ split ] %s: steps force %ld, split %ld; reference vs half step: nodes rms %.4f max %.4f m, "
                "mouth %.4f; split vs reference: nodes rms %.4f max %.4f m, mouth %.4f\n",
                c.file, ref.stats.steps, split.stats.steps, floor.nodes_rms, floor.nodes_max, floor.mouth,
                gap.nodes_rms, gap.nodes_max, gap.mouth);
    EXPECT_LE(gap.nodes_rms, 3 * floor.nodes_rms) << c.file;
    EXPECT_LE(gap.mouth, 0.03 + 3 * floor.mouth) << c.file;
    EXPECT_GT(ref.stats.steps, 4 * split.stats.steps) << c.file;
  }
}

TEST(SplitDamping, SameConfigSameShot) {
  const std::vector<std::string> sets = {"solver.damping=split", "duration=0.1"};
  const NetShotResult a = SimulateNet(LoadConfig<NetShotConfig>(DataDir() + "/scenarios/net_air_250g.yaml", sets));
  const NetShotResult b = SimulateNet(LoadConfig<NetShotConfig>(DataDir() + "/scenarios/net_air_250g.yaml", sets));
  ASSERT_TRUE(a.status.ok()) << a.status.message;
  EXPECT_EQ(a.trajectory.positions, b.trajectory.positions);
}

}  // namespace
}  // namespace netcatch
