// netcatch/net/shoot.h — a net shot at a rigid target: the full net (net_shot.h) coupled with FCL
// penalty contact (contact.h) and the target's rigid-body motion, ending with a capture verdict
// (capture.h). This is the physics' answer to "does this shot catch that target?".
//
// Target motion (`target.motion`):
//   kinematic  the pose follows p(t) = p0 + v0 t + a t^2 / 2, R(t) = exp([w] t) R0 whatever the net
//              does (infinite mass: the contact forces act on the net only); with a non-empty
//              `TargetParams::path` (set from code, not YAML: issue 10's decision states replay
//              a logged target) the position instead follows that tabulated path — cubic Hermite
//              in (p, v) between samples, the acceleration linear — and after its last sample
//              the constant-acceleration continuation of that sample; the heading stays
//              exp([w] t) R0;
//   free       a rigid body of mass m and principal inertia I (body frame) whose thrust keeps the
//              acceleration `acceleration` it had before contact (thrust = m (a - g), held fixed
//              in world), plus gravity, plus the net's contact force and torque:
//                  m dv/dt = m a + F_c,   d(I_W w)/dt = tau_c,   dR/dt = [w] R.
//
// Coupling (documented in README "Contact"): the net, the contact forces and the target form one
// ODE system, integrated together by the chosen method — no operator splitting, so the scheme
// converges at the method's order as the step (explicit) or the tolerance (CVODE) shrinks:
//   explicit   symplectic Euler (or RK4) on [net; target] at a fixed step: symplectic Euler at the
//              net's automatic step (see "Free steps" below), RK4 at it min'ed with its contact
//              stability bound 2.78 / (sqrt(5) (1 + zeta) w); while the net's box comes within reach
//              of the target, each step is split into substeps of at most contact.step_fraction / w
//              (and at most the stability bound 2 / (sqrt(5) (1 + zeta) w), contact.h). Measured (README "Contact"): the impulse of
//              an impact is 24 % too large at h w = 0.4, -5 % at 0.2, -1 % at 0.1 (the default);
//              contact.stepping: multirate (issue 11; symplectic Euler only) pays the substeps on
//              the contact's nodes only: each step kicks and drifts the whole net with its
//              internal forces at the step's start (the plain symplectic Euler step); the nodes
//              of the primitives that can touch within the step (NetTargetContact::NearPrimitives
//              with a margin of 1.25 x the largest node speed relative to the target x h + 0.5 mm)
//              restart from the step's start, take the same kick, then drift in `sub` substeps
//              of h / sub under the contact force alone (recomputed each substep on those
//              primitives only), and the target takes the same substeps. The internal forces of
//              a node in contact are thus held over the step (as symplectic Euler holds every
//              force over a step); the contact is resolved at h w <= step_fraction. Momentum is
//              conserved exactly (every internal force acts on both its nodes for h, every
//              contact force on node and target for the same substep). (Multiple time stepping
//              in the impulse form of r-RESPA, Tuckerman, Berne and Martyna, J. Chem. Phys. 97,
//              1992: the slow force's kick once per step, the fast force substepped.)
//              contact.stepping: analytic (issue 11, item 4; symplectic Euler only) is multirate
//              with one query per step for HELD contacts: a step whose first query (at its start,
//              on the near primitives) finds contacts takes them over the whole step in closed
//              form (contact_oscillator.h): after the kick of the internal forces (as multirate),
//              each contact's depth, measured at the axis point nearest the surface along the
//              contact's normal (both fixed over the step), follows the exact solution of the
//              penalty law's one-sided damped oscillator under the contact and the target's
//              contact-free acceleration (the limit of multirate's substeps); its mobility is the
//              depth point's response to the force at the contact point, a node's mass split
//              between its contacts by their weights and the alignment of their normals (mass
//              splitting after Tonge, Benevolenskiy and Voroshilov, SIGGRAPH 2012: k equal contacts
//              on a node are its k parallel springs, contacts across each other do not share it).
//              Friction is the regularised Coulomb law on the step's mean normal force, capped so
//              that it cannot reverse the slip. The target takes the opposite impulses and their
//              moments: momentum exact. A second query at the step's end sees whether a primitive
//              not touching at the start touches now: then a contact started inside the step; it
//              joins the step's contacts with the depth at the step's start that the straight path
//              of its point relative to the target gives (negative: the closed form finds its
//              touch-down), and the step is redone once; one still new after that, a contact point
//              moving more than R / 4 relative to the target over the step (the plane and normal
//              would not hold) or one whose force hardly moves its depth's point redoes the step
//              with the multirate substeps (as a step with no contact at its start). Not seen: a
//              contact that starts and ends inside one step of a primitive untouched at both ends.
//              With the stiffened skin (contact.stiffness_mass, contact.h) a step is also
//              substepped when a stiffened contact lies deeper than contact.stiff_depth at its
//              start, at a closed-form peak or at the end query: the closed form is the law's
//              linear part only. Why the end query is needed (issue 11, draw 315 of seed 3 with
//              a 1 g floor on the whole spring, instrumented): accepted closed-form steps ended
//              with threads 1-3.5 mm deeper than their closed forms said (a corner thread across
//              an edge whose contacts' normals turned by 140-150 degrees over the step, dot -0.7
//              to -0.9; contacts added from the straight path ending 0.5-2 mm deeper than their
//              redo said), and two such steps took threads from 1.4-1.8 mm to the axis (5.5 mm).
//              The stiffened skin's substeps (contact.stiff_step_fraction > 0, contact.h; stepping
//              substep only): the substep near the target is h_near without the stiffened
//              spring's bound, and a substep whose query holds a stiffened contact is split
//              into f equal ones (f = ceil(h_near / h_stiff), h_stiff w sqrt(m_k / m_min) <= the
//              key and within that spring's stability bound); near_substeps counts them all.
//   CVODE      the state is [r; v] (6N) for a kinematic target, [r; v; p; v_T; q; w] (6N + 13)
//              for a free one (q a unit quaternion, renormalised where it is read). The Newton
//              matrix is the net's analytic Jacobian without the contact terms: a modified Newton
//              iteration, exact at convergence (CVODE's error test still controls the error).
// Bullet cannot take a target (rejected with a ConfigError).
//
// Broad phase: at every step the net's bounding box is compared with the target's bounding
// sphere (one pass over the nodes); only a net that may touch it pays for the contact query, so
// a shot far from the target costs about what a free flight costs (symplectic Euler, 20000 rad/s,
// callgrind: 1 s culled at every step 1.20x the instructions of the same net's free flight).
//
// Free steps (symplectic Euler, issue 11): a step whose broad phase fails is one step of the whole
// net at the net's own step h, with no contact force; the contact's stability bound is not applied
// to it (at contact.frequency 20000 that bound, 3.0e-5 s, is less than half the net's 7.0e-5 s).
// This is sound because no contact can start inside such a step unseen: its broad phase grows the
// reach by the step's travel
//     delta = h max_i |v_i+ - u|,   v_i+ = v_i + h (F_i / m_i + g)  (node i's velocity after the kick),
//                                   u = (c(t + h) - c(t)) / h        (the reach centre's mean velocity,
//                                   c(t + h) the pose the contact-free target step gives).
// In the scheme node i moves by h v_i+ and the centre by c(t + h) - c(t), so a point of the net
// (a node, or a point (1 - s) x_i + s x_j of a thread, which moves by the same convex combination)
// moves by at most delta relative to the centre; every such point starts in the net's box, farther
// than reach + delta from c(t), and so stays farther than reach from the centre at the step's end
// (and along the straight-line path between): no primitive (of radius <= reach - the bounding
// sphere's radius) touches the target at the end of a free step. The box and max_i |v_i+ - u| are
// taken in one vectorised pass over the nodes, after the step's forces (which a near step's first
// substep reuses). A contact therefore begins inside
// a near step, whose substeps (<= contact.step_fraction / w) query every state: its depth when first
// seen is at most the relative travel of one substep (ShotResult::first_contact_penetration;
// shoot_test FreeStepsLetNoContactStartUnseen). RK4 keeps the bound on its whole step: its stages
// query the contact at states the start-of-step sweep does not bound.
//
// Stopping at the verdict (capture.stop_at_verdict): a shot with a contact ends at its judgement
// time (capture.h); a shot without one ends at the first output time at which it is proven that
// nothing can touch before the window's end, the verdict then being a miss (issue 11, misses are
// most of a validation's shots): at that time the target's bounding sphere (radius reach, contact.h)
// and the ball about the net's ballistic centre of mass that holds every node
// (FreeFlightBound::Radius) stay apart over the rest of the window, checked on the relative path
// at 1 ms intervals with the relative speed times half an interval as the allowance between
// samples and a 5 cm margin (the schemes' O(h) error of the ballistic path is below 1 mm). The
// target's path is its kinematic one or, for a free target, the parabola its thrust holds while
// untouched. The same verdict as the full window (shoot_test MissStopsEarlyWithTheSameVerdict);
// the verdict's window_end is the window's end, its note says when the shot was ended.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "netcatch/core/config.h"
#include "netcatch/net/capture.h"
#include "netcatch/net/contact.h"
#include "netcatch/net/net_config.h"
#include "netcatch/net/net_shot.h"

namespace netcatch {

/// One sample of a tabulated target path (kinematic motion; times since the shot's launch).
struct TargetPathSample {
  double t = 0;                              // s since launch
  Eigen::Vector3d p = Eigen::Vector3d::Zero();  // m, world
  Eigen::Vector3d v = Eigen::Vector3d::Zero();  // m/s
  Eigen::Vector3d a = Eigen::Vector3d::Zero();  // m/s^2
};

/// The position, velocity, acceleration of a tabulated path at time t (cubic Hermite in p, v;
/// a linear; before the first sample / after the last: that sample's constant-acceleration
/// parabola). `path` non-empty, times increasing.
void TargetPathAt(const std::vector<TargetPathSample>& path, double t, Eigen::Vector3d& p, Eigen::Vector3d& v,
                  Eigen::Vector3d& a);

/// The rigid target of a shot (schema struct, `target.` keys).
struct TargetParams {
  std::string mesh = "meshes/target_mavic.obj";  // OBJ/STL/... in the data folder, or a path
  std::string motion = "kinematic";              // kinematic | free
  Vec3d position{8.0, 0.0, -0.5};     // m, world, centre of mass at t = 0
  Vec3d velocity{0.0, 0.0, 0.0};      // m/s, world
  Vec3d acceleration{0.0, 0.0, 0.0};  // m/s^2, world: kinematic path / free thrust keeps it
  double yaw = 0.0;                   // rad, heading of body x about world z at t = 0
  Vec3d angular_velocity{0.0, 0.0, 0.0};  // rad/s, world (kinematic: constant; free: initial)
  double mass = 0.9;                  // kg, Mavic-class quadrotor
  Vec3d inertia{0.0048, 0.0082, 0.0120};  // kg m^2, principal (body x, y, z): a uniform
                                          // 0.32 x 0.24 x 0.08 m box of 0.9 kg
  std::vector<TargetPathSample> path;     // kinematic only, from code (not a config key): the
                                          // tabulated path the target follows (empty: the parabola)

  template <class V>
  void Visit(V& v) {
    v("mesh", mesh, Field{"-", "target mesh file (data folder or path)"});
    v("motion", motion, Field{"-", "kinematic | free"}.OneOf({"kinematic", "free"}));
    v("position", position, Field{"m", "centre of mass at t = 0, world"});
    v("velocity", velocity, Field{"m/s", "velocity at t = 0, world"});
    v("acceleration", acceleration, Field{"m/s^2", "acceleration held (kinematic path / free thrust)"});
    v("yaw", yaw, Field{"rad", "heading of body x about world z at t = 0"});
    v("angular_velocity", angular_velocity, Field{"rad/s", "angular velocity, world"});
    v("mass", mass, Field{"kg", "target mass (free motion)"}.Positive());
    v("inertia", inertia, Field{"kg m^2", "principal inertia, body axes (free motion)"});
  }
};

/// A shot at a target: the net shot plus `target`, `contact` and `capture` sections.
struct ShootConfig : NetShotConfig {
  TargetParams target;
  ContactParams contact;
  CaptureParams capture;

  template <class V>
  void Visit(V& v) {
    NetShotConfig::Visit(v);
    v.Section("target", target);
    v.Section("contact", contact);
    v.Section("capture", capture);
  }
  /// Cross-field checks (the net's, inertia > 0, a method that can take a target); throws
  /// ConfigError naming the key.
  void Validate() const;
};

/// Target state at the output times.
struct TargetTrajectory {
  std::vector<double> t;                 // s
  std::vector<Eigen::Vector3d> p, v, w;  // m, m/s, rad/s (world)
  std::vector<Eigen::Vector4d> q;        // unit quaternion body -> world (w, x, y, z)
};

/// Contact totals at the output times (forces on the target).
struct ContactHistory {
  std::vector<double> t;
  std::vector<int> num_contacts;
  std::vector<double> max_penetration;  // m
  std::vector<Eigen::Vector3d> force, torque;  // N, N m on the target (world, about its CoM)
  std::vector<Eigen::Vector3d> impulse;        // N s, ShotResult::target_impulse so far
};

struct ShotResult {
  NetShotResult net;           // the net's outputs (as `netcatch net`), stats, status
  TargetTrajectory target;
  ContactHistory contacts;
  CaptureVerdict verdict;
  std::vector<double> final_state;  // [r; v] (6N) of the net at the last output time
  long contact_queries = 0;    // steps (or RHS calls) that ran the contact query
  long contact_skipped = 0;    // steps culled by the broad phase
  long near_substeps = 0;      // explicit substeps taken near the target (contact.step_fraction)
  long multirate_steps = 0;    // contact.stepping multirate: steps that substepped some nodes
  long multirate_active = 0;   // ... and their active nodes summed over those steps
  long analytic_steps = 0;     // contact.stepping analytic: steps whose contacts were taken in closed form
  long analytic_redone = 0;    // ... of which redone in closed form with the contacts that started inside
  long analytic_rollbacks = 0; // steps tried in closed form and redone with the substeps (a contact
                               // started inside even after the redo)
  double contact_seconds = 0;  // wall time inside the contact query
  Eigen::Vector3d target_impulse = Eigen::Vector3d::Zero();  // N s, world: the contact force on the
                               // target integrated as the explicit scheme applies it (symplectic
                               // Euler: sum F h; RK4: its stage weights); zero for CVODE methods
  double first_contact_penetration = 0;  // m, the largest penetration of the first query that found a
                               // contact: how deep the contact had got before it was first seen
                               // (symplectic Euler: at most one substep's travel, "Free steps")
  double max_penetration = 0;  // m, largest penetration over every contact query (every substep /
                               // RHS call, CVODE's trial stages included), not just at the outputs;
                               // contact.stepping analytic: over the steps it keeps (their closed-form
                               // peaks and end queries), not the trials it redoes or substeps
  long pierced_queries = 0;    // contact queries (same count as max_penetration's) in which some
                               // primitive's axis reached the target's surface (ContactResult::pierced):
                               // > 0 means the net may have passed through the target, and the verdict
                               // can be a contact artefact (raise contact.frequency; contact.h "Limits": at
                               // the default 20000 no centred shot of issue 9's pierces)
};

/// How far the nodes of a net in free flight can get from its centre of mass, from a given state
/// on (issue 11: the proof that ends a missed shot early, capture.stop_at_verdict).
///
/// While nothing touches the net, its forces are its threads' (eq. (3)) and, with drag_model
/// paper or none, the printed drag C_d |v_ij| v_ij between the two ends of a thread: all internal
/// (equal and opposite), so with uniform gravity the centre of mass is exactly ballistic,
///     x_c(t + s) = x_c + v_c s + g s^2 / 2,
/// and none of them raises the internal energy E = sum m_i |v_i - v_c|^2 / 2 + sum_j k_j e_j^2 / 2
/// (e_j = max(0, l_j - l0_j)): the tension's damping and the clamp T >= 0 only dissipate
/// (T = k e + c de/dt > 0: power -c (de/dt)^2; clamped: k e de/dt <= 0 since de/dt < -k e / c),
/// the printed drag's power is -C_d |v_ij|^3. So from now on every thread is at most
/// l0_j + sqrt(2 E / k_j) <= l0_j (1 + s) long, s = sqrt(2 E) max_j 1 / (l0_j sqrt(k_j)), and with
/// D_ij the rest-length distance along the threads between nodes i and j, |x_i - x_j| <= (1 + s) D_ij,
/// hence (x_i - x_c = sum_j m_j (x_i - x_j) / M)
///     max_i |x_i - x_c| <= (1 + s) max_i sum_j m_j D_ij / M
/// (D from a Dijkstra per node, once per net in the process: ~2.4 m for the default 2 m net, whose
/// corner masses carry 3/4 of its mass).
/// The discrete schemes do not keep E exactly (symplectic Euler's energy oscillates, most in the
/// fast thread modes it runs at h w ~ 2): the bound doubles s, i.e. allows 4 E; its margin is
/// measured in shoot_test (FreeFlightBoundHoldsThroughTheFlight). The air drag model acts on
/// each node from outside: no bound (applies() false).
class FreeFlightBound {
 public:
  explicit FreeFlightBound(const NetModel& m);
  /// False for the air drag model (external forces: the centre is not ballistic).
  bool applies() const { return applies_; }
  /// Centre of mass position and velocity of the AoS state y = [r; v] (6N).
  void CentreOfMass(const double* y, Eigen::Vector3d* x_c, Eigen::Vector3d* v_c) const;
  /// The bound on max_i |x_i - x_c| (m) over the free flight from state y on (+inf if !applies()).
  double Radius(const double* y) const;
  /// Radius at zero internal energy: max_i sum_j m_j D_ij / M (m).
  double rest_radius() const { return rest_radius_; }

 private:
  const NetModel& m_;
  bool applies_ = false;
  double rest_radius_ = 0;
  double stretch_per_root_energy_ = 0;  // 2 sqrt(2) max_j 1 / (l0_j sqrt(k_j)), 1 / sqrt(J)
};

/// Resolves `target.mesh` (absolute, relative to the working folder, or to the data folder) and
/// loads it. Throws ConfigError(key, ...) when it is missing or not a closed mesh.
/// `key` is the config key the path came from, named in the error (shoot: target.mesh; envelope
/// validate: target_mesh).
TriangleMesh LoadTargetMesh(const std::string& mesh, const std::string& key = "target.mesh");

/// Runs the shot. Run failures become the status (partial results kept; the verdict is then
/// computed on what was simulated and says so); bad input throws ConfigError.
ShotResult SimulateShot(const ShootConfig& cfg, const ProgressFn& progress = {});

/// The same with an already loaded target mesh (batch use: load once).
ShotResult SimulateShot(const ShootConfig& cfg, const TriangleMesh& mesh, const ProgressFn& progress = {});

/// Writes the net outputs of WriteNetShot plus target.csv, contacts.csv and verdict.json (also
/// folded into stats.json) into dir.
void WriteShot(const std::string& dir, const ShootConfig& cfg, const std::string& resolved_yaml, const ShotResult& r);

}  // namespace netcatch
