// The normal penalty contact over a step in closed form. See contact_oscillator.h.
#include "netcatch/net/contact_oscillator.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace netcatch {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;

enum class Phase { kFree, kApproach, kRecede };

// The damped oscillator y'' + 2 sigma y' + w^2 y = 0 (sigma = zeta w) from (y0, y0') is
//   y(t)  = E(t) [y0 C(t) + (y0' + sigma y0) S(t)],   y'(t) = E(t) [y0' C(t) - P S(t)],
//   P = sigma y0' + w^2 y0, E = exp(-sigma t),
// with C = cos(wd t), S = sin(wd t) / wd (zeta < 1, wd = w sqrt(1 - zeta^2)); C = 1, S = t
// (zeta = 1); C = cosh(s t), S = sinh(s t) / s (zeta > 1, s = w sqrt(zeta^2 - 1)). Returns E C and
// E S, the overdamped products formed from exp((+-s - sigma) t) so that a large zeta w t cannot
// overflow.
void DampedBasis(double w, double zeta, double t, double* EC, double* ES) {
  const double sigma = zeta * w;
  if (zeta < 1) {
    const double wd = w * std::sqrt(1 - zeta * zeta);
    const double E = std::exp(-sigma * t);
    *EC = E * std::cos(wd * t);
    *ES = E * std::sin(wd * t) / wd;
  } else if (zeta == 1) {
    const double E = std::exp(-sigma * t);
    *EC = E;
    *ES = E * t;
  } else {
    const double s = w * std::sqrt(zeta * zeta - 1);
    if (s * t < 1) {
      const double E = std::exp(-sigma * t);
      *EC = E * std::cosh(s * t);
      *ES = E * std::sinh(s * t) / s;
    } else {
      const double a = std::exp((s - sigma) * t), c = std::exp(-(s + sigma) * t);
      *EC = 0.5 * (a + c);
      *ES = 0.5 * (a - c) / s;
    }
  }
}

// Time from (y0, y0' >= 0) to the damped oscillator's next velocity zero, +inf if none: y'(t) = 0
// <=> y0' C = P S, i.e. tan(wd t) = wd y0' / P (always a root in (0, pi / wd]) or
// tanh(s t) = s y0' / P (a root only if P > s y0').
double ApproachEnd(double w, double zeta, double y0, double v0) {
  const double P = zeta * w * v0 + w * w * y0;
  if (zeta < 1) {
    const double wd = w * std::sqrt(1 - zeta * zeta);
    return std::atan2(wd * v0, P) / wd;  // v0 >= 0: the angle is in [0, pi]
  }
  if (P <= 0) return kInf;  // y' = E (y0' C - P S) keeps its sign (or rests at y = 0)
  if (zeta == 1) return v0 / P;
  const double s = w * std::sqrt(zeta * zeta - 1);
  const double u = s * v0 / P;
  return u < 1 ? std::atanh(u) / s : kInf;
}

}  // namespace

NormalContactStep IntegrateNormalContact(double x0, double v0, double b, double w, double zeta, double h) {
  NormalContactStep out;
  const double xs = b / (w * w);  // the spring's equilibrium depth under b
  double x = x0, v = v0, t = 0;
  out.peak = x0 > 0 ? x0 : 0;  // in contact x rises only while approaching: its peak ends an approach
  Phase phase = x > 0 ? (v > 0 ? Phase::kApproach : Phase::kRecede) : (x == 0 && v > 0 ? Phase::kApproach : Phase::kFree);
  // Every switch but a rest's ends a phase of positive length (or leads to one that has: free ->
  // approach at v = 0 -> its end after pi / wd, ...), so a step has at most a few switches per
  // contact period; the cap only guards against a bug.
  const int max_switches = 16 + static_cast<int>(4 * w * h);
  while (t < h) {
    const double left = h - t;
    double te = kInf;  // time to the phase's end
    Phase next = phase;
    switch (phase) {
      case Phase::kFree: {
        // x(t) = x + v t + b t^2 / 2 = 0 for the smallest t >= 0 with x' >= 0 there.
        if (x == 0) {  // at the surface: touching now if moving or pushed in, else the parabola's return
          if (v > 0 || (v == 0 && b > 0)) te = 0;
          else if (v < 0 && b > 0) te = -2 * v / b;
        } else if (b == 0) {
          if (v > 0) te = -x / v;
        } else {
          const double D = v * v - 2 * b * x;
          if (D >= 0) {
            const double q = -0.5 * (v + std::copysign(std::sqrt(D), v));
            const double r1 = q / (0.5 * b), r2 = q != 0 ? x / q : kInf;
            if (r1 >= 0) te = r1;
            if (r2 >= 0 && r2 < te) te = r2;
          }
        }
        next = Phase::kApproach;
        const double tau = te < left ? te : left;
        x += v * tau + 0.5 * b * tau * tau;
        v += b * tau;
        if (te < left) x = 0;  // touch-down
        break;
      }
      case Phase::kApproach: {
        const double y0 = x - xs;
        te = ApproachEnd(w, zeta, y0, v);
        next = Phase::kRecede;
        const double tau = te < left ? te : left;
        double EC, ES;
        DampedBasis(w, zeta, tau, &EC, &ES);
        const double P = zeta * w * v + w * w * y0;
        const double y = y0 * EC + (v + zeta * w * y0) * ES;
        v = te < left ? 0.0 : v * EC - P * ES;  // the end of approach: x' = 0
        x = xs + y;
        out.contact_time += tau;
        break;
      }
      case Phase::kRecede: {
        // The undamped circle y = A cos(psi), y' = -w A sin(psi), psi = psi0 + w t, psi0 in [0, pi]:
        // separation where A cos(psi) = -xs (if xs < A), else the recession's end at psi = pi.
        const double y0 = x - xs;
        const double A = std::hypot(y0, v / w);
        if (A > 0) {
          const double psi0 = std::atan2(std::fabs(v) / w, y0);
          if (xs < A) {
            te = (std::acos(std::fmax(-1.0, -xs / A)) - psi0) / w;
            if (te < 0) te = 0;  // x0 > 0 puts psi0 before the separation; rounding only
            next = Phase::kFree;
          } else {
            te = (kPi - psi0) / w;
            next = Phase::kApproach;
          }
        }
        const double tau = te < left ? te : left;
        const double c = std::cos(w * tau), s = std::sin(w * tau);
        const double y = y0 * c + v / w * s;
        v = v * c - w * y0 * s;
        x = xs + y;
        if (te < left) {
          if (next == Phase::kFree) x = 0;  // separation
          else v = 0;                       // the deepest point of a held contact
        }
        out.contact_time += tau;
        break;
      }
    }
    if (x > out.peak) out.peak = x;
    if (te < left) {
      t += te;
      phase = next;
      if (++out.switches > max_switches) throw std::logic_error("IntegrateNormalContact: no progress");
    } else {
      t = h;
    }
  }
  out.x = x;
  out.v = v;
  // m x'' = m b - f_n over the whole step (f_n = 0 while free): the impulse by momentum balance.
  out.impulse = b * h - (v - v0);
  out.displacement = x0 + v0 * h + 0.5 * b * h * h - x;
  return out;
}

}  // namespace netcatch
