// The net right-hand side and Jacobian allocate nothing per call (STYLE.md: model/data split).
// This binary replaces the global operator new to count heap allocations.
#include <gtest/gtest.h>

// Our replacement operator new uses malloc, so free() in operator delete is the matching call.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

#include <atomic>
#include <cstdlib>
#include <new>

#include "netcatch/core/mesh.h"
#include "netcatch/net/contact.h"
#include "netcatch/net/envelope_table.h"
#include "netcatch/net/split_damping.h"
#include "test_util.h"

namespace {
std::atomic<long> g_allocations{0};
}

void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace netcatch {
namespace {

TEST(Allocation, RhsJacobianAndPreconditionerAllocateNothing) {
  for (const std::string drag : {"none", "paper", "air"}) {
    const NetShotConfig cfg = test::Config({"net.drag_model=" + drag, "net.drag_coefficient=0.5"});
    const NetModel m = BuildNetModel(cfg.net, cfg.gravity);
    NetDynamics dyn(m);
    std::vector<double> y = FoldedLaunchState(m, cfg.net, cfg.launch), ydot(y.size()), jac(dyn.JacobianNnz()),
                        z(y.size());
    // Stretch the net so that threads are taut.
    for (int n = 0; n < m.num_nodes; ++n)
      for (int d = 0; d < 3; ++d) y[3 * n + d] *= 12.0;
    const long before = g_allocations.load();
    for (int k = 0; k < 10; ++k) {
      dyn.Rhs(0, y.data(), ydot.data());
      dyn.JacobianValues(0, y.data(), jac.data());
      dyn.PrecSetup(0, y.data(), 1e-5);
      dyn.PrecSolve(ydot.data(), z.data());
    }
    EXPECT_EQ(g_allocations.load() - before, 0) << drag;
    double amax = 0;
    for (double a : jac) amax = std::max(amax, std::fabs(a));
    EXPECT_GT(amax, 1.0) << "the stretched state should have taut threads";
  }
}

// Issue 9: the split damping stage (split_damping.h) allocates nothing per step either, for two
// alternating step lengths (the free step and a contact substep: its decay-factor cache).
TEST(Allocation, SplitDampingStageAllocatesNothing) {
  const NetShotConfig cfg = test::Config({"net.damping_ratio=0.025", "net.first_natural_frequency=175",
                                          "solver.damping=split"});
  const NetModel m = BuildNetModel(cfg.net, cfg.gravity);
  NetDynamics dyn(m);
  SplitDamping stage(m);
  const int N = m.num_nodes;
  std::vector<double> y = FoldedLaunchState(m, cfg.net, cfg.launch), X(6 * N), F(3 * N);
  for (int n = 0; n < N; ++n)
    for (int d = 0; d < 3; ++d) {
      X[d * N + n] = 12.0 * y[3 * n + d];  // stretched: taut threads
      X[(3 + d) * N + n] = y[3 * N + 3 * n + d] + (n % 3 == d ? 1.0 : -0.5);
    }
  const double* Xc[6] = {&X[0], &X[N], &X[2 * N], &X[3 * N], &X[4 * N], &X[5 * N]};
  double* Fp[3] = {&F[0], &F[N], &F[2 * N]};
  double* V[3] = {&X[3 * N], &X[4 * N], &X[5 * N]};
  const long before = g_allocations.load();
  double removed = 0;
  for (int k = 0; k < 10; ++k) {
    const double h = k % 2 ? 6.7e-5 : 1.3e-5;
    dyn.ForcesSoA(Xc, Fp, false);
    stage.AddStageForces(h, Xc, Fp);
    removed += stage.Apply(h, Xc, V);
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_GT(removed, 0.0) << "the stretched, moving net should be damped";
}

// Issue 11: the sdf narrow phase allocates nothing per call either (the field is built, and the
// contact list reserved, in the constructor), here with the default net draped over the Mavic.
TEST(Allocation, SdfContactAllocatesNothing) {
  const NetShotConfig cfg = test::Config({});
  const NetModel m = BuildNetModel(cfg.net, cfg.gravity);
  ContactParams p;
  p.narrow_phase = "sdf";
  p.sdf_cell = 0.004;  // allocation, not accuracy: a coarse field builds in a fraction of the time
  NetTargetContact contact(m, LoadMesh(DataDir() + "/meshes/target_mavic.obj"), p);
  // Knots on a 0.4 m grid 1.5 mm into the body's top (through the motors and discs), corners out.
  std::vector<double> r(3 * m.num_nodes), v(3 * m.num_nodes, 0.0), f(3 * m.num_nodes);
  for (int i = 0; i < m.num_nodes; ++i) {
    const int a = i % m.ns, b = (i / m.ns) % m.ns;
    r[3 * i] = 0.4 * (a / double(m.ns - 1) - 0.5);
    r[3 * i + 1] = 0.4 * (b / double(m.ns - 1) - 0.5);
    r[3 * i + 2] = 0.0285 + (i >= m.num_knots ? 0.2 : 0.0);
    v[3 * i + 2] = -1.0 + 0.01 * (i % 7);
  }
  RigidPose pose;
  const long before = g_allocations.load();
  int contacts = 0;
  for (int k = 0; k < 10; ++k) {
    for (int i = 0; i < m.num_knots; ++i) r[3 * i + 2] -= 1e-4;  // moving: clearances are used and reset
    std::fill(f.begin(), f.end(), 0.0);
    contacts = contact.Compute(r.data(), v.data(), pose, f.data()).num_contacts;
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_GT(contacts, 50);
  // The multirate stepping's per-step calls (shoot.h): the near primitives into lists that have
  // grown once, then the subset query.
  std::vector<int> threads, nodes;
  contact.NearPrimitives(r.data(), pose, 0.003, &threads, &nodes);
  const long before_subset = g_allocations.load();
  for (int k = 0; k < 10; ++k) {
    for (int i = 0; i < m.num_knots; ++i) r[3 * i + 2] -= 1e-4;
    contact.NearPrimitives(r.data(), pose, 0.003, &threads, &nodes);
    std::fill(f.begin(), f.end(), 0.0);
    contacts = contact.ComputeSubset(r.data(), v.data(), pose, f.data(), threads, nodes).num_contacts;
  }
  EXPECT_EQ(g_allocations.load() - before_subset, 0);
  EXPECT_GT(contacts, 50);
  // The stiffened skin (contact.stiffness_mass, issue 11 D3) is arithmetic in the force law: the
  // same calls with it on (beyond 0.5 mm: these knots sit deeper) allocate nothing either, and the
  // deep contacts push harder.
  ContactParams ps = p;
  ps.stiffness_mass = 0.008;
  ps.stiff_depth = 5e-4;
  NetTargetContact stiff(m, LoadMesh(DataDir() + "/meshes/target_mavic.obj"), ps);  // (the shared field)
  std::vector<double> fs(3 * m.num_nodes);
  std::fill(f.begin(), f.end(), 0.0);
  const ContactResult soft_result = contact.Compute(r.data(), v.data(), pose, f.data());
  std::fill(fs.begin(), fs.end(), 0.0);
  stiff.Compute(r.data(), v.data(), pose, fs.data());  // grows its buffers once
  const long before_stiff = g_allocations.load();
  ContactResult stiff_result;
  for (int k = 0; k < 10; ++k) {
    std::fill(fs.begin(), fs.end(), 0.0);
    stiff_result = stiff.Compute(r.data(), v.data(), pose, fs.data());
    stiff.ComputeSubset(r.data(), v.data(), pose, fs.data(), threads, nodes);
  }
  EXPECT_EQ(g_allocations.load() - before_stiff, 0);
  EXPECT_GT(soft_result.max_penetration, 5e-4);
  EXPECT_GT(stiff_result.force_W.norm(), soft_result.force_W.norm());
}

// Issue 10: the envelope's decisions (the pursuers' per-step fire test) allocate nothing either:
// the rim and sheet tests, the crossing with its radii and the time-of-flight test through the
// loop's table (16 nodes a query), on queries that take every path (crossings early and late,
// none, decided by the bounds, by the ray sector, by the exact radius).
TEST(Allocation, EnvelopeDecisionsAllocateNothing) {
  const EnvelopeTable t = EnvelopeTable::Load(DataDir() + "/envelope/loop.json");
  double acc = 0;
  int fired = 0;
  const long before = g_allocations.load();
  for (int i = 0; i < 2000; ++i) {
    const LaunchConditions c{-4.7 + 0.005 * i, 4.5 - 0.0045 * i, 1.2 - 0.0012 * i, 0.0, 28.0 + 0.017 * i};
    const Eigen::Vector3d p0(1.0 + 0.006 * (i % 1000), -1.5 + 0.0017 * (i % 1700), 1.2 - 0.0013 * (i % 1900));
    const Eigen::Vector3d v(-2.0 + 0.25 * (i % 17), 1.0 - 0.1 * (i % 13), 0.3 * (i % 5) - 0.6);
    const double rim = t.CaptureRim(c, p0, v, 0.05), sheet = t.CaptureSheet(c, p0, v, 0.05);
    fired += (rim >= 0) + (sheet >= 0);
    const RimCrossing x = t.RimCrossingAt(c, p0, v);
    acc += x.time + t.CaptureTimeOfFlight(c, p0, v);
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_GT(fired, 100) << acc;  // (the queries do reach the fire paths)
  EXPECT_LT(fired, 3900);
}

}  // namespace
}  // namespace netcatch
