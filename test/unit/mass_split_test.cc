// net/mass_split: the loads of contacts sharing a node (mass_split.h), through the closed form of
// contact.stepping: analytic (contact_oscillator.h, as net/src/shoot.cc's closed_form_step uses them),
// against an independent reference: the node integrated by RK4 at h w = 1e-4 under the sum of its
// contacts' one-sided penalty forces (contact.h's law).
#include "netcatch/net/mass_split.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "netcatch/net/contact_oscillator.h"

namespace netcatch {
namespace {

constexpr double kW = 20000.0;    // rad/s, contact.frequency's default
constexpr double kZeta = 0.5;     // contact.damping_ratio's default
constexpr double kR = 5.5e-3;     // m, the contact radius of the default net (thread + skin)
constexpr double kMass = 1.0e-3;  // kg, the node (the result scales out of it)

// The node moves along +n (into the surface) by s(t), s(0) = 0, s'(0) = u; contact c's depth is
// x_c0 + s with f_c = m (w^2 x + 2 zeta w max(0, x')) while x > 0 (contact.h), s'' = -sum f_c / m.
// RK4 at dt = 1e-4 / w, the force's phase taken from each stage's own state. Returns s(h).
double ReferenceDisplacement(const double* x0, int k, double u, double h) {
  auto accel = [&](double s, double v) {
    double a = 0;
    for (int c = 0; c < k; ++c) {
      const double x = x0[c] + s;
      if (x > 0) a -= kW * kW * x + 2 * kZeta * kW * std::max(0.0, v);
    }
    return a;
  };
  double s = 0, v = u, t = 0;
  const double dt = 1e-4 / kW;
  while (t < h) {
    const double d = std::min(dt, h - t);
    const double k1s = v, k1v = accel(s, v);
    const double k2s = v + 0.5 * d * k1v, k2v = accel(s + 0.5 * d * k1s, v + 0.5 * d * k1v);
    const double k3s = v + 0.5 * d * k2v, k3v = accel(s + 0.5 * d * k2s, v + 0.5 * d * k2v);
    const double k4s = v + d * k3v, k4v = accel(s + d * k3s, v + d * k3v);
    s += d / 6 * (k1s + 2 * k2s + 2 * k3s + k4s);
    v += d / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    t += d;
  }
  return s;
}

struct Case {
  const char* name;
  double xa, xb;  // m, the two contacts' depths at the step's start
  double u;       // m/s, the node's approach
};

// Node 0 with its own sphere contact (a) and the contact of a thread from it to node 1 touching
// at node 0's end (b: t = t_deep = 0, all its force on node 0), normals aligned: one node, two
// contacts. Each is stepped in closed form with the loads of SplitLoads, as closed_form_step does:
// ratio = L (mu_x m_eff), the node moved by sum_c displacement_c / L_c. The step's end query then
// finds contact c at x_c0 + u h - that motion. Bound: R / 10 (0.55 mm) on both the deep contact's
// closed form against the end query and the end query against the reference, for h w up to 2 (the
// net's step near the target is h w ~ 1.4). Measured: 0.354 mm and 0.084 mm; planted the equal split
// (SplitForceScale returning m_eff): 4.39 mm and 1.02 mm, fails (the deep contact's closed form
// said -1.16 mm, separated, where the node leaves it at 0.87 mm: h w 1.4, 3 mm beside 0.1 mm).
TEST(MassSplit, DeepAndShallowContactOnANodeEndWhereTheirClosedFormSays) {
  const Case cases[] = {
      {"deep 3 mm beside 0.1 mm, approaching 2 m/s", 3e-3, 1e-4, 2.0},
      {"deep 2 mm beside 0.2 mm, at rest", 2e-3, 2e-4, 0.0},
      {"deep 4 mm beside 0.05 mm, approaching 5 m/s", 4e-3, 5e-5, 5.0},
      {"deep 1 mm beside 0.3 mm, approaching 1 m/s", 1e-3, 3e-4, 1.0},
      {"equal 1 mm, approaching 3 m/s", 1e-3, 1e-3, 3.0},
  };
  double worst_query = 0, worst_truth = 0;  // m
  for (double hw : {0.5, 1.0, 1.4, 2.0}) {
    const double h = hw / kW;
    for (const Case& cs : cases) {
      NetContact ct[2];
      ct[0].kind = NetContact::Kind::kNode;
      ct[0].index = 0;
      ct[0].node_i = 0;
      ct[0].depth = cs.xa;
      ct[1].kind = NetContact::Kind::kThread;
      ct[1].index = 0;
      ct[1].node_i = 0;
      ct[1].node_j = 1;
      ct[1].t = ct[1].t_deep = 0;
      ct[1].depth = cs.xb;
      double scale[2], load_i[2], load_j[2];
      for (int c = 0; c < 2; ++c) {
        ct[c].mass = kMass;
        ct[c].normal_W = Eigen::Vector3d::UnitZ();
        scale[c] = SplitForceScale(ct[c].mass, ct[c].depth, cs.u, h, 0.01 * kR);
      }
      SplitLoads(ct, 2, scale, load_i, load_j);
      EXPECT_EQ(load_j[0], 0.0);
      NormalContactStep osc[2];
      double moved = 0;  // m, the node's motion out along n from the contacts
      for (int c = 0; c < 2; ++c) {
        const double L = load_i[c];
        osc[c] = IntegrateNormalContact(ct[c].depth, cs.u, 0.0, kW * std::sqrt(L), kZeta * std::sqrt(L), h);
        moved += osc[c].displacement / L;
      }
      const double x0[2] = {cs.xa, cs.xb};
      const double s_ref = ReferenceDisplacement(x0, 2, cs.u, h);
      // The deep contact: what its closed form said, what the end query finds, what the node does.
      const double said = osc[0].x, found = cs.xa + cs.u * h - moved, truth = cs.xa + s_ref;
      std::printf("h w %.1f  %-46s  L %.3f %.3f  deep: closed form %.3f  end query %.3f  reference %.3f mm\n", hw,
                  cs.name, load_i[0], load_i[1], 1e3 * said, 1e3 * found, 1e3 * truth);
      worst_query = std::max(worst_query, std::fabs(said - found));
      worst_truth = std::max(worst_truth, std::fabs(found - truth));
    }
  }
  std::printf("worst |closed form - end query| %.3f mm, |end query - reference| %.3f mm\n", 1e3 * worst_query,
              1e3 * worst_truth);
  EXPECT_LT(worst_query, 0.1 * kR);
  EXPECT_LT(worst_truth, 0.1 * kR);
}

}  // namespace
}  // namespace netcatch
