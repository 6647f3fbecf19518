// net/contact_oscillator: the one-primitive normal contact integrated in closed form over a step,
// against an independent computation: RK4 at h w = 1e-3 on the same piecewise ODE, with its switch
// times located by bisection on the RK4 step (not by the closed forms), for h w in {0.1, 1, 3, 10};
// and the restitution of an isolated impact, exp(-zeta acos(zeta) / sqrt(1 - zeta^2)), taken in
// steps of any size.
#include "netcatch/net/contact_oscillator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace netcatch {
namespace {

constexpr double kW = 20000.0;  // rad/s, the default contact.frequency

struct Ref {
  double x, v, impulse, peak;
};

// The regime of (x, v): 0 free, 1 approach (damped), 2 recede (undamped). At x = 0 or v = 0 the
// regime is the one the motion enters (the sign of the acceleration there decides).
int Regime(double x, double v, double b, double w) {
  if (x < 0 || (x == 0 && v < 0) || (x == 0 && v == 0 && b <= 0)) return 0;
  if (v > 0 || (v == 0 && b - w * w * x > 0)) return 1;
  return 2;
}

// y = (x, v, J): x' = v, v' = b - f / m, J' = f / m, the force of the regime held fixed over a step.
void Deriv(int regime, const double* y, double b, double w, double zeta, double* dy) {
  double f = 0;
  if (regime == 1) f = w * w * y[0] + 2 * zeta * w * y[1];
  if (regime == 2) f = w * w * y[0];
  dy[0] = y[1];
  dy[1] = b - f;
  dy[2] = f;
}

void Rk4(int regime, const double* y, double dt, double b, double w, double zeta, double* out) {
  double k1[3], k2[3], k3[3], k4[3], tmp[3];
  Deriv(regime, y, b, w, zeta, k1);
  for (int i = 0; i < 3; ++i) tmp[i] = y[i] + 0.5 * dt * k1[i];
  Deriv(regime, tmp, b, w, zeta, k2);
  for (int i = 0; i < 3; ++i) tmp[i] = y[i] + 0.5 * dt * k2[i];
  Deriv(regime, tmp, b, w, zeta, k3);
  for (int i = 0; i < 3; ++i) tmp[i] = y[i] + dt * k3[i];
  Deriv(regime, tmp, b, w, zeta, k4);
  for (int i = 0; i < 3; ++i) out[i] = y[i] + dt / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
}

// The coordinate whose zero ends the regime: x for free and recede (touch-down, separation), v for
// approach and recede (end of approach, deepest point). Returns which crossed, or -1.
int Crossed(int regime, const double* y1) {
  if (regime == 0) return y1[0] > 0 ? 0 : -1;
  if (regime == 1) return y1[1] < 0 ? 1 : -1;
  if (y1[0] < 0) return 0;
  return y1[1] > 0 ? 1 : -1;
}

// RK4 at dt = 1e-3 / w through [0, h]; a step that leaves its regime is cut at the crossing
// (bisection on the RK4 step length, to rounding) and continued in the new regime.
Ref Reference(double x0, double v0, double b, double w, double zeta, double h) {
  double y[3] = {x0, v0, 0}, t = 0, peak = std::max(x0, 0.0);
  const double dt = 1e-3 / w;
  int regime = Regime(x0, v0, b, w);
  while (t < h) {
    const double step = std::min(dt, h - t);
    double y1[3];
    Rk4(regime, y, step, b, w, zeta, y1);
    // Leaving the regime inside the step (the earliest of the coordinates' crossings).
    int which = Crossed(regime, y1);
    if (which < 0) {
      std::copy(y1, y1 + 3, y);
      peak = std::max(peak, y[0]);
      t += step;
      if (t >= h) break;
      regime = Regime(y[0], y[1], b, w);
      continue;
    }
    double lo = 0, hi = step;
    for (int it = 0; it < 200 && hi - lo > 1e-16 * step; ++it) {
      const double mid = 0.5 * (lo + hi);
      double ym[3];
      Rk4(regime, y, mid, b, w, zeta, ym);
      if (Crossed(regime, ym) >= 0) hi = mid;
      else lo = mid;
    }
    Rk4(regime, y, hi, b, w, zeta, y1);
    which = Crossed(regime, y1);
    std::copy(y1, y1 + 3, y);
    y[which] = 0;  // on the switch surface
    peak = std::max(peak, y[0]);
    t += hi;
    regime = Regime(y[0], y[1], b, w);
  }
  return {y[0], y[1], y[2], peak};
}

struct Case {
  const char* name;
  double x0, v0, b;  // m, m/s, m/s^2
};

TEST(ContactOscillator, MatchesRk4WithLocatedSwitches) {
  const double xs = 1e-3 * kW * kW;  // the b that holds a 1 mm equilibrium depth
  const Case cases[] = {
      {"impact from 0.3 mm out at 20 m/s", -0.3 * 20 / kW, 20.0, 0.0},
      {"impact pressed in by gravity", -1e-5, 5.0, 9.81},
      {"held, approaching, pressed to 0.3 mm", 5e-4, 5.0, 0.3 * xs},
      {"held, receding at 10 m/s", 1e-3, -10.0, 0.0},
      {"held, receding, pressed to 0.5 mm", 1e-3, -3.0, 0.5 * xs},
      {"pulled away", 2e-4, 2.0, -0.5 * xs},
      {"at rest below its equilibrium", 1e-4, 0.0, 0.3 * xs},
      {"at rest above its equilibrium", 6e-4, 0.0, 0.3 * xs},
      {"separated, falling back", -1e-4, -1.0, 0.02 * xs},
      {"at the surface, approaching", 0.0, 1.0, 0.0},
  };
  double worst = 0;  // largest |closed form - RK4| / scale over x, v and the impulse
  int switches = 0, max_switches = 0;
  for (double zeta : {0.5, 0.0, 1.0, 3.0}) {
    for (double hw : {0.1, 1.0, 3.0, 10.0}) {
      const double h = hw / kW;
      for (const Case& c : cases) {
        const NormalContactStep s = IntegrateNormalContact(c.x0, c.v0, c.b, kW, zeta, h);
        const Ref r = Reference(c.x0, c.v0, c.b, kW, zeta, h);
        // Scales: the case's speed and the depth it can reach.
        const double vs = std::max({std::fabs(c.v0), std::fabs(c.b) / kW, 1e-3});
        const double xscale = vs / kW;
        SCOPED_TRACE(testing::Message() << c.name << ", zeta " << zeta << ", h w " << hw);
        EXPECT_NEAR(s.x, r.x, 1e-8 * xscale);
        EXPECT_NEAR(s.v, r.v, 1e-8 * vs);
        EXPECT_NEAR(s.impulse, r.impulse, 1e-8 * vs);
        EXPECT_NEAR(s.peak, r.peak, 1e-8 * xscale);  // RK4 is cut at every end of approach: its peak
        EXPECT_NEAR(s.displacement, c.x0 + c.v0 * h + 0.5 * c.b * h * h - r.x, 1e-8 * xscale);
        EXPECT_GE(s.impulse, -1e-12 * vs);  // the contact only pushes
        EXPECT_GE(s.contact_time, 0);
        EXPECT_LE(s.contact_time, h * (1 + 1e-12));
        worst = std::max({worst, std::fabs(s.x - r.x) / xscale, std::fabs(s.v - r.v) / vs,
                          std::fabs(s.impulse - r.impulse) / vs});
        switches += s.switches;
        max_switches = std::max(max_switches, s.switches);
      }
    }
  }
  std::printf("160 steps: %d switches (at most %d in a step), worst error / scale %.2e (bound 1e-8)\n", switches,
              max_switches, worst);
  EXPECT_GT(max_switches, 2);  // the cases cross several switches in a step
}

// An isolated impact (b = 0) from the surface at u, in steps of h w until it separates: the exit
// speed is e u, e = exp(-zeta acos(zeta) / sqrt(1 - zeta^2)) (the damping acts on the approach
// only; acosh and sqrt(zeta^2 - 1) above 1, exp(-1) at 1), whatever the step.
TEST(ContactOscillator, IsolatedImpactHasTheRestitutionForAnyStep) {
  const double u = 20.0;
  for (double zeta : {0.1, 0.5, 0.9, 1.0, 2.0, 100.0}) {  // 100: the schema's largest
    double e;
    if (zeta < 1) e = std::exp(-zeta * std::acos(zeta) / std::sqrt(1 - zeta * zeta));
    else if (zeta == 1) e = std::exp(-1.0);
    else e = std::exp(-zeta * std::acosh(zeta) / std::sqrt(zeta * zeta - 1));
    for (double hw : {0.1, 1.0, 3.0, 10.0}) {
      const double h = hw / kW;
      double x = 0, v = u, impulse = 0, depth = 0;
      int steps = 0;
      while (steps < 1000 && !(x <= 0 && v < 0)) {
        const NormalContactStep s = IntegrateNormalContact(x, v, 0.0, kW, zeta, h);
        x = s.x, v = s.v;
        impulse += s.impulse;
        depth = std::max(depth, x);
        ++steps;
      }
      SCOPED_TRACE(testing::Message() << "zeta " << zeta << ", h w " << hw << ", " << steps << " steps");
      EXPECT_NEAR(-v / u, e, 1e-12);
      EXPECT_NEAR(impulse, (1 + e) * u, 1e-10 * u);
      // The deepest point: x_max w / u = e (the undamped recession returns w x_max); seen only when a
      // step ends near it, so a bound: no step ends deeper.
      EXPECT_LE(depth * kW / u, e * (1 + 1e-12));
    }
    std::printf("zeta %.1f: restitution %.6g\n", zeta, e);
  }
}

}  // namespace
}  // namespace netcatch
