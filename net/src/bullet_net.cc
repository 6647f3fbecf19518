// Bullet btSoftBody peer backend for the full net (solver.method: bullet). See bullet_net.h.
//
// WHAT IS BUILT
// One btSoftBody node per NetModel node, with that node's mass m.mass[n] (eq. (1)) and its position
// and velocity from s0; one link per thread (grid and corner threads alike) with rest length
// m.l0[t]; gravity m.gravity. Nothing else: no faces, tetrahedra, clusters, anchors, rigid bodies,
// and no collisions at all (knot-knot, self or rigid), as in the Kelvin-Voigt model. The body is not
// put in a btSoftRigidDynamicsWorld: we drive its pieces ourselves (see STEPPING), which skips the
// world's broadphase, dispatcher and collision handlers and gives the hook the slack emulation needs.
//
// WHAT BULLET'S MODEL IS, COMPARED WITH THE KELVIN-VOIGT NET (eq. (3))
// * A link is not a spring but a constraint. A step is position-based dynamics: predict
//   v* = v + h (g + f_ext/m), x* = x + h v*; project the positions onto the link constraints by
//   Gauss-Seidel sweeps (btSoftBody::PSolve_Links; each correction is split between the two ends in
//   proportion to their inverse masses); then v = (x - x_old) / h.
// * There is no Young's modulus and no damping ratio: E, k_j, c_j, xi_a and omega_n1 are unused. The
//   material's linear stiffness kLST in (0, 1] scales each correction; we use 1, the stiffest (the
//   threads are nearly inextensible nylon). Tension is never computed, so there is no force output;
//   only kinematics can be compared.
// * How stiff the net really is depends on the solver, not the material: Gauss-Seidel sweeps
//   converge slowly across the 19 x 19 grid, so with few iterations per step the projection stops
//   short and taut threads stretch far more than 2.5 GPa nylon would (the unconverged residual is
//   an artificial compliance). More iterations or smaller steps make it stiffer; the limit is an
//   inextensible net, not the Kelvin-Voigt one. Default launch, no drag, 1 s: largest thread strain
//   12.6 % (10 iterations, h = 1 ms), 4.4 % (10, 0.5 ms), 1.0 % (200, 1 ms), against 2-3 % in
//   explicit Kelvin-Voigt runs. Corners at full opening (0.2 s) are 3.8 cm (10, 1 ms) and 1.9 cm
//   (10, 0.5 ms) from the Kelvin-Voigt ones.
// * The projection is inelastic: a thread that snaps taut loses the relative velocity of its ends
//   along it (a restitution-0 impact), whereas the Kelvin-Voigt thread stores that energy and returns
//   most of it (xi_a = 0.1). The rebound after full opening (about 0.2 s) is therefore different, and
//   after it the two models part ways by tens of centimetres; compare up to full opening.
// * Every correction is equal and opposite when weighted by mass, so the projection leaves the
//   centre of mass alone: without drag it follows the symplectic-Euler parabola
//   r0 + v0 t + g t^2 / 2 + g h t / 2 to rounding.
//
// ONE-SIDED THREADS (SLACK EMULATION)
// A Bullet link is a two-sided distance constraint |x_j - x_i| = l0: it pushes as well as pulls. A
// thread only pulls (eq. (3) is zero while l <= l0), and the folded launch has every thread at 10 %
// of its rest length, so two-sided links would blow the folded net open at once. We make each link
// the inequality |x_j - x_i| <= l0 instead: before every Gauss-Seidel sweep each link is switched on
// (Bullet's own constant c0 = (1/m_i + 1/m_j) / kLST, rest length l0) if it is longer than l0 at that
// moment, and off (c0 = 0, which PSolve_Links skips) otherwise. A slack link exerts nothing; a taut
// one is pulled back to l0. This is a different mechanism from resetting each link's rest length to
// min(l0, current length) once per step, which we tried: that freezes every slack link at its length
// for the whole step, a rigid rod that pushes when its neighbours move its ends (measured against
// an explicit Kelvin-Voigt run, 10 iterations, h = 1 ms: the four corners lose their symmetry and
// land up to 1.0 m from the Kelvin-Voigt corners at 1 s, against 0.73 m with per-sweep switching;
// 4.7 vs 4.2 cm at 0.2 s). Switching once per step at the predicted state lets threads that other
// corrections stretch within the step go unchecked (59 % strain). What per-sweep switching still
// gets wrong: a link switched on can be pushed below l0 by later links of the same sweep and then
// push back, by an amount that shrinks as the sweeps converge. The switch costs one extra pass over
// the links per sweep (about as much as the sweep itself): 19 x 19 net, 10 iterations, 1000 steps
// take 75-95 ms of CPU.
//
// DRAG
// Bullet's aerodynamic models (m_cfg.aeromodel with kDG / kLF, air_density, wind velocity) act on
// node normals and areas or on faces. A body of links alone has neither (both zero), so every model
// gives exactly zero force here (checked: kDG = kLF = 1 and a wind change nothing). The node models
// V_Point / V_OneSided / V_TwoSided also scale as rho A |v|^3, and none is drag on a line element
// normal to that line. So Bullet's aerodynamics stay off (kDG = kLF = 0) and the netcatch `air`
// model is evaluated at the start of each step and handed to Bullet as external node forces
// (Node::m_f, what btSoftBody::addForce does), which predictMotion integrates together with gravity.
// Same as netcatch, the forces: per thread 0.5 rho C_d (2 r l) |v_n| v_n, v_n the part normal to
// the thread (at its current length l) of the segment midpoint's velocity relative to the wind,
// half to each end; per corner mass the sphere drag -corner_drag_factor |u| u. As in NetDynamics,
// the corner drag is there under `air` even with C_d = 0 (its coefficient is
// corner_drag_coefficient). Not the same: the drag is explicit, frozen over the step (first order
// in h; stable while h < m / (c |v|), c |v| being a node's drag per unit velocity: about 75 ms for
// a knot at 20 m/s with C_d = 1), and the velocities it sees are Bullet's projected ones.
// `paper` drag with C_d > 0 (a relative-velocity force between nodes) is rejected by config
// validation; should it arrive here anyway we return a status, not a run.
//
// STEPPING
// Output times as in fixed_step.cc: record at times.front(), then per output interval as many equal
// substeps as needed to keep each at most h, so that they end exactly on the output time. One step:
//   1. air drag into the node force accumulators (`air` only);
//   2. btSoftBody::predictMotion(h): v += h g + h f/m, x_old = x, x += h v, f = 0 (Bullet also
//      refits its node bounding-volume tree here; the delta-v clamp of m_maxDisplacement is disabled);
//   3. m_cfg.piterations = `iterations` sweeps of btSoftBody::PSolve_Links, the one-sided switch
//      before each;
//   4. v = (x - x_old) / h.
// Steps 3-4 are btSoftBody::solveConstraints for a body with links only, viterations = diterations =
// 0 and velocity damping kDP = 0, with the switch it cannot make between sweeps.
// integrateMotion only recomputes face normals (there are none), so it is not called. After every
// step the state is checked for non-finite values, and the run ends with status non_finite there.
#include "netcatch/net/bullet_net.h"

#include "netcatch/net/net_dynamics.h"
#include "netcatch/core/state_bound.h"

#include <BulletSoftBody/btSoftBody.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <type_traits>

namespace netcatch {

// Mixing the double-precision define with the float libraries breaks silently (STACK.md).
static_assert(std::is_same_v<btScalar, double>,
              "bullet_net.cc needs BT_USE_DOUBLE_PRECISION and the bullet-float64 libraries");

namespace {

// The soft body and the world description it points to. The body keeps a pointer to `world`, so
// the struct is neither copied nor moved once built.
struct BulletNet {
  btSoftBodyWorldInfo world;
  std::vector<double> r, v, f;  // scratch of the air drag (3N each)
  std::unique_ptr<btSoftBody> body;
  std::vector<double> c0_on;  // per link: Bullet's constant (1/m_i + 1/m_j) / kLST, used when taut
  std::vector<double> l0_sq;  // per link: l0^2

  BulletNet() = default;
  BulletNet(const BulletNet&) = delete;
  BulletNet& operator=(const BulletNet&) = delete;
};

void Build(const NetModel& m, const std::vector<double>& s0, int iterations, BulletNet& net) {
  const int N = m.num_nodes;
  net.world.m_gravity = btVector3(m.gravity[0], m.gravity[1], m.gravity[2]);
  net.world.m_maxDisplacement = BT_LARGE_FLOAT;  // no clamp on the per-step delta-v of external forces

  std::vector<btVector3> x(N);
  std::vector<btScalar> mass(N);
  for (int n = 0; n < N; ++n) {
    x[n] = btVector3(s0[3 * n], s0[3 * n + 1], s0[3 * n + 2]);
    mass[n] = m.mass[n];
  }
  net.body = std::make_unique<btSoftBody>(&net.world, N, x.data(), mass.data());
  btSoftBody& b = *net.body;
  const double* v0 = s0.data() + 3 * N;
  for (int n = 0; n < N; ++n) b.m_nodes[n].m_v = btVector3(v0[3 * n], v0[3 * n + 1], v0[3 * n + 2]);

  btSoftBody::Material* material = b.m_materials[0];
  material->m_kLST = 1;  // full correction per projection: the stiffest link Bullet has
  const int nt = m.num_threads();
  for (int t = 0; t < nt; ++t) b.appendLink(m.ti[t], m.tj[t], material, false);

  btSoftBody::Config& cfg = b.m_cfg;
  cfg.piterations = iterations;  // position sweeps per step
  cfg.viterations = 0;           // no velocity solver ...
  cfg.diterations = 0;           // ... and no drift solver
  cfg.kDP = 0;                   // no velocity damping
  cfg.kDG = 0;                   // Bullet's aerodynamics off (see DRAG)
  cfg.kLF = 0;
  cfg.kPR = 0;                   // no pressure, volume or pose matching
  cfg.kVC = 0;
  cfg.kMT = 0;
  cfg.drag = 0;                  // the deformable solver's drag (unused by this solver; kept 0)
  cfg.timescale = 1;
  cfg.collisions = 0;            // no rigid, soft or self collisions
  cfg.m_psequence.clear();       // links only: no anchors or contacts to solve
  cfg.m_psequence.push_back(btSoftBody::ePSolver::Linear);

  // Bullet derives the link constants on the first predictMotion, and in doing so resets every rest
  // length to the current distance (10 % of l0 for the folded net). Derive them now instead, then
  // set the real rest lengths.
  b.updateConstants();
  b.m_bUpdateRtCst = false;
  net.c0_on.resize(nt);
  net.r.assign(3 * static_cast<std::size_t>(m.num_nodes), 0.0);
  net.v = net.r;
  net.f = net.r;
  net.l0_sq.resize(nt);
  for (int t = 0; t < nt; ++t) {
    btSoftBody::Link& l = b.m_links[t];
    l.m_rl = m.l0[t];
    l.m_c1 = m.l0[t] * m.l0[t];
    net.c0_on[t] = l.m_c0;
    net.l0_sq[t] = l.m_c1;
  }
}

// The netcatch air drag (AddAirDragForces, the right-hand side's own formula) at the current
// state, added to the node force accumulators that predictMotion integrates. r, v, f: scratch (3N).
void AddAirDrag(const NetModel& m, btSoftBody& b, std::vector<double>& r, std::vector<double>& v,
                std::vector<double>& f) {
  const int N = m.num_nodes;
  for (int n = 0; n < N; ++n)
    for (int d = 0; d < 3; ++d) {
      r[3 * n + d] = b.m_nodes[n].m_x[d];
      v[3 * n + d] = b.m_nodes[n].m_v[d];
    }
  std::fill(f.begin(), f.end(), 0.0);
  AddAirDragForces(m, r.data(), v.data(), f.data());
  for (int n = 0; n < N; ++n) b.m_nodes[n].m_f += btVector3(f[3 * n], f[3 * n + 1], f[3 * n + 2]);
}

// Switches every link on (taut: longer than l0) or off (slack) at the current positions.
void SwitchLinks(BulletNet& net) {
  btSoftBody& b = *net.body;
  const int nt = b.m_links.size();
  for (int t = 0; t < nt; ++t) {
    btSoftBody::Link& l = b.m_links[t];
    const double len_sq = (l.m_n[1]->m_x - l.m_n[0]->m_x).length2();
    l.m_c0 = len_sq > net.l0_sq[t] ? net.c0_on[t] : 0.0;
  }
}

// One step of h (see STEPPING).
void Step(const NetModel& m, BulletNet& net, double h) {
  btSoftBody& b = *net.body;
  if (m.drag == DragModel::kAir) AddAirDrag(m, b, net.r, net.v, net.f);
  b.predictMotion(h);
  const int sweeps = b.m_cfg.piterations;
  for (int k = 0; k < sweeps; ++k) {
    SwitchLinks(net);
    btSoftBody::PSolve_Links(&b, 1, k / static_cast<double>(sweeps));
  }
  const double inv_h = 1.0 / h;
  for (int n = 0, nn = b.m_nodes.size(); n < nn; ++n) {
    btSoftBody::Node& node = b.m_nodes[n];
    node.m_v = (node.m_x - node.m_q) * inv_h;
  }
}

bool Finite(const btSoftBody& b) {
  for (int n = 0, nn = b.m_nodes.size(); n < nn; ++n) {
    const btSoftBody::Node& node = b.m_nodes[n];
    for (int d = 0; d < 3; ++d)
      if (!(std::fabs(node.m_x[d]) <= kStateBound) || !(std::fabs(node.m_v[d]) <= kStateBound)) return false;
  }
  return true;
}

// s = [r; v] (6N, node-major xyz) from the Bullet nodes.
void Export(const btSoftBody& b, std::vector<double>& s) {
  const int N = b.m_nodes.size();
  double* r = s.data();
  double* v = s.data() + 3 * N;
  for (int n = 0; n < N; ++n) {
    const btSoftBody::Node& node = b.m_nodes[n];
    for (int d = 0; d < 3; ++d) {
      r[3 * n + d] = node.m_x[d];
      v[3 * n + d] = node.m_v[d];
    }
  }
}

}  // namespace

RunStatus IntegrateBullet(const NetModel& m, const NetShotConfig& cfg, const std::vector<double>& s0, double h,
                          int iterations, const std::vector<double>& times, const StateRecorder& record,
                          BulletRunInfo* info) {
  RunStatus st;
  BulletRunInfo unused;
  if (!info) info = &unused;
  info->steps = 0;
  info->step = h;
  auto fail = [&](const std::string& why) {
    st.code = RunStatus::Code::kIntegratorFailure;
    st.message = why;
    return st;
  };
  if (times.empty()) return fail("bullet: no output times");
  st.t_reached = times.front();
  if (m.drag == DragModel::kPaper && m.drag_coefficient > 0)
    return fail("bullet: net.drag_model " + cfg.net.drag_model + " with drag_coefficient " +
                std::to_string(m.drag_coefficient) +
                " (relative-velocity drag between nodes) cannot be represented; use air or none");
  if (s0.size() != 6 * static_cast<std::size_t>(m.num_nodes))
    return fail("bullet: initial state has " + std::to_string(s0.size()) + " entries, expected 6N = " +
                std::to_string(6 * m.num_nodes));
  if (!(h > 0) || iterations < 1)
    return fail("bullet: needs a positive step and at least one iteration (h = " + std::to_string(h) +
                " s, iterations = " + std::to_string(iterations) + ")");

  BulletNet net;
  Build(m, s0, iterations, net);
  std::vector<double> s(s0.size());
  FixedStepper stepper;
  stepper.step = [&](double hk) {
    Step(m, net, hk);
    return Finite(*net.body);  // Bullet can blow up within a step: checked every step
  };
  stepper.finite = [] { return true; };
  stepper.state = [&]() -> const double* {
    Export(*net.body, s);
    return s.data();
  };
  return DriveFixedSteps(times, h, stepper, record, &info->steps, &info->step);
}

}  // namespace netcatch
