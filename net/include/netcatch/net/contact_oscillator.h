// netcatch/net/contact_oscillator.h — the normal penalty contact of one primitive over a step, in
// closed form (issue 11, item 4: one contact query per net step instead of one per substep).
//
// The force law of contact.h along the contact normal n, for a contact point of effective mass m:
//   f_n = m (w^2 d + 2 zeta w max(0, -v_n)) while d > 0, 0 otherwise.
// With x = d the depth and x' = -v_n its rate (> 0 approaching), and b the acceleration the rest
// of the world gives the contact point INTO the surface (b = -(a_net - a_target) . n, held over
// the step as the multirate stepping holds the internal forces), the depth obeys
//   approach  x > 0, x' > 0:  x'' + 2 zeta w x' + w^2 x = b   (damped: the one-sided damping)
//   recede    x > 0, x' <= 0: x'' + w^2 x = b                 (undamped)
//   free      x <= 0:         x'' = b
// Each phase is a linear constant-coefficient ODE, solved exactly (y = x - b / w^2 about the
// spring's equilibrium; under-, critically and over-damped approach), and the switch times are
// found in closed form: end of approach x' = 0 (atan2 / atanh), separation x = 0 or the end of a
// recession x' = 0 (acos on the undamped circle), touch-down x = 0 (the free parabola's root).
// So the result is exact for any h w (up to rounding), where an explicit step needs
// h w <= 0.1 for a 1 % impulse (shoot.h) and is unstable beyond h w sqrt(5) (1 + zeta) = 2.
//
// Restitution of an isolated impact (b = 0, arriving at speed u): the approach ends at
// x_max = (u / w) exp(-zeta acos(zeta) / sqrt(1 - zeta^2)) (zeta < 1; the damped oscillator's
// first velocity zero at wd t = acos(zeta)); the undamped recession returns w x_max, so
//   e = exp(-zeta acos(zeta) / sqrt(1 - zeta^2))   (0.546 at zeta = 0.5; exp(-1) at zeta = 1;
//       exp(-zeta acosh(zeta) / sqrt(zeta^2 - 1)) above),
// not the two-sided oscillator's exp(-zeta pi / sqrt(1 - zeta^2)) (0.163): the damping acts on
// the approach only. The impulse per unit mass is (1 + e) u.
//
// Pure arithmetic: no allocation, no state.
#pragma once

namespace netcatch {

/// The state of the normal coordinate at a step's end and what the contact did over the step.
struct NormalContactStep {
  double x = 0;             // m, depth at the step's end (<= 0: separated)
  double v = 0;             // m/s, dx/dt at the step's end (> 0 approaching)
  double impulse = 0;       // m/s, the contact's impulse per unit effective mass, int f_n / m dt (>= 0):
                            // the primitive's impulse along n is m * impulse, the target's the opposite
  double displacement = 0;  // m, how far the contact moved the point out along n over the step:
                            // (x0 + v0 h + b h^2 / 2) - x(h), the double integral of f_n / m
  double peak = 0;          // m, the largest depth over the step (at an approach's end or an end; 0: none)
  double contact_time = 0;  // s, time with x > 0 inside the step
  int switches = 0;         // phase changes inside the step (touch-down, end of approach, separation, ...)
};

/// Integrates the one-primitive normal contact (see above) exactly over a step of h.
/// @param x0    m, depth at the step's start (d = R - phi; <= 0: not touching)
/// @param v0    m/s, its rate dd/dt = -v_n (> 0 approaching)
/// @param b     m/s^2, acceleration of the contact point into the surface from everything but the
///              contact (held over the step)
/// @param w     rad/s, contact natural frequency (> 0)
/// @param zeta  damping ratio on the approach (>= 0)
/// @param h     s, the step (>= 0)
NormalContactStep IntegrateNormalContact(double x0, double v0, double b, double w, double zeta, double h);

}  // namespace netcatch
