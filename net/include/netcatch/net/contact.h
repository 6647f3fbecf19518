// netcatch/net/contact.h — penalty contact between the net (thread capsules, optionally node
// spheres) and a rigid target given by its closed triangle mesh (DESIGN.md "Contact and capture").
//
// Primitives. Thread j is the capsule around the segment r_ti -> r_tj of radius
// R = thread_radius + thickness; with node_spheres, node i is also the sphere of radius R about
// r_i (a corner mass: the sphere of radius max(R, corner_radius + thickness)). `thickness` is a contact skin: it starts the force slightly before the thread's true
// surface touches and, more importantly, gives the detector a band of depth R in which a
// primitive's axis may sit inside the mesh and still be pushed out (see "Limits").
//
// Geometry, in the target body frame T (the mesh's own frame, origin at the centre of mass):
//   phi   signed distance of the primitive's axis (point or segment) to the mesh surface, > 0
//         outside; its nearest triangle, closest points s (on the axis) and q (on the mesh), the
//         sign taken from that triangle's outward normal;
//   d     = R - phi, the penetration depth (contact when d > 0);
//   n     contact normal, unit, from the mesh into the net: (s - q)/|s - q| outside,
//         (q - s)/|s - q| when the axis is inside, the face normal when the axis touches the face.
//
// Force on one contacting primitive (world frame):
//   v_rel = v_net(s) - (v_WT + w_WT x (s - p_WT)),   v_n = v_rel . n,   v_t = v_rel - v_n n
//   f_n   = m_eff (w^2 d + 2 zeta w max(0, -v_n))   (only compressive: no pull while separating)
// The penalty is mass-proportional: w (`frequency`) and zeta (`damping_ratio`) are the contact's
// own natural frequency and damping ratio, the same for a 0.2 g knot and a 50 g corner mass, so
// the largest penetration of a primitive arriving at normal speed u is about u / w whatever its
// mass (u = 26 m/s, w = 20000 rad/s: 1.3 mm before damping) and an explicit step h is stable for
// h w sqrt(5) < 2 (a node pushed by its sphere and up to 4 threads). m_eff is the mass the
// contact point carries: the node's mass for a sphere; 1 / ((1-t)^2/m_i + t^2/m_j) for a thread
// whose contact point divides it at t (the force is split (1-t, t), see below).
//   f_t   = -mu f_n v_t / sqrt(|v_t|^2 + v_s^2)   (regularised Coulomb, |f_t| < mu f_n)
//   f     = f_n n + f_t
// Stiffened skin (issue 11 D3; the default since 2026-12-25: m_k = 8 g, d_s = 1.5 mm;
// `stiffness_mass` 0 turns it off, the mass-proportional law alone, the default before, bit for
// bit; Shoot.SkinOffIsTheFormerLawBitForBit): beyond the depth d_s (`stiff_depth`) the spring is that of a contact point of mass m_k = max(m_eff, stiffness_mass),
//   f_n   = m_eff (w^2 d + 2 zeta w max(0, -v_n)) + (m_k - m_eff) w^2 max(0, d - d_s),
// continuous in d, the damping unchanged. Why: the mass-proportional spring of a light knot
// (m_eff 0.18-0.33 g) holds only m_eff w^2 R = 400-730 N at full skin depth, while a thread at a
// net corner, bent over a mesh edge or across a rotor disc, is pulled by the 50 g corner mass with
// 400-1,080 N (validation draws 315, 1280 of seed 3) and up to 8,000 N (draw 885: the corner
// thread pinched across a thin part, contacts on both faces): the truth (fcl/substep) reaches
// the axis (5.5 mm) there. A floor on the whole spring (k = max(m_eff, 1 g) w^2, issue-11 notes of
// 2026-12-24) kept fcl/substep in the skin on all but 3 of 2,000 draws, but changed every contact
// and cost 2.2x (a 2.24x shorter substep). Here no impact is touched (u / w = 1.3 mm at 26 m/s):
// below d_s (default 1.5 mm) the law is the mass-proportional one, so a shot whose contacts stay
// there is unchanged bit for bit, and only the rare deep, loaded contact pays. Measured on draws 315, 885, 1280, 1433,
// 307 (fcl and sdf, substep and analytic): m_k = 1 g with d_s 2.5 mm still pierces (315, 885);
// 2 g pierces 885 and 1433, 4 g 885 (d_s 1.5 or 2.5 mm); 8 g with d_s 1.5 mm keeps all 20 shots
// below 4.8 mm (with 2.5 mm 885 and 315 pierce again). At 8 g a 0.25 g knot's thread holds
// 500 + 10,900 N at 5 mm. Over the 2,000 box draws of seed 3 (README "Penetration"): fcl/substep
// pierced on 10 draws without the skin, on none with it (deepest 4.53 mm), 3 verdicts moved.
// Stability of the explicit substeps: a node under its sphere and 4 threads sees up to 5 m_k w^2
// against its mass m with the damping 2 zeta w m: h w sqrt(5) (sqrt(q) + zeta) < 2, q = m_k / m
// (shoot.cc shortens the substep when needed; with step_fraction 0.1 it does not while q <= 71,
// i.e. m_k up to ~14 g on the default net's ~0.2 g lightest knot: 8 g costs no extra substep). The
// analytic stepping takes its closed form (contact_oscillator.h: the linear spring below d_s) only
// while every stiffened contact of the step stays at or below d_s (at the step's start, its
// closed-form peaks and the end query; shoot.h); other steps are substepped. stiff_depth must lie
// below R when the skin is stiffened (a ConfigError naming contact.stiff_depth otherwise).
// The stiffened skin's substeps (`stiff_step_fraction`, issue 11 D3 for the default net's 250 g
// weights; 0 = off, the default: today's shots, the same code path). Diagnosis (2026-12-25,
// NETCATCH_CONTACT_DUMP replays of the truth's pierced draws, fcl/substep, m_k 8 g): seed 1's
// 518, 1976, 269, 631, 946 and seed 3's 991, 1541 pierce with knot-knot threads (m_eff 0.17-0.41 g)
// or a knot's sphere, anywhere on the net (1-9 grid steps from a corner), not at a corner mass;
// the pierced thread's tension is 47-1,540 N, which the 8 g skin holds at ~3 mm quasi-statically
// (11,000 N at 5 mm), but the contact force there is 13,000-22,000 N and the contact point's
// normal speed swings by 100-1,150 m/s from one substep to the next, or depth and t alternate at
// the substep's period 2 (991): the 0.154 g knot rings on the stiff spring, resolved at
// h w_k = h w sqrt(q) = 0.72 (q = m_k / m_min, step_fraction 0.1) only to stability, not to
// accuracy. The same 8 g law at step_fraction 0.05 keeps all 7 inside (5.17 mm deepest); so does
// m_k = 40 g (3.54 mm) mostly through the shorter substep its stability bound imposes on every
// near-target step (h w 0.054, ~1.9x the substeps of every shot that comes near the target).
// The law: with stiff_step_fraction > 0, the stiffened spring's bound no longer shortens the
// near-target substep h_near; instead each substep whose query (at its start) holds a stiffened
// contact (d > d_s on a contact point lighter than m_k) is split into f equal ones with
// h w sqrt(q) <= stiff_step_fraction and h w sqrt(5) (sqrt(q) + zeta) < 2 (f = ceil(h_near / h)).
// The force law is unchanged; only when it is integrated finer. Measured on those 7 shots (replays,
// 2026-12-25): m_k 8 g: 0.25 (f = 3) all inside (4.38 mm) but 1.6-2.4x the near substeps; 0.5
// (f = 2) pierces 518; 0.18 (f = 4) 1541 at 5.07 mm: chaotic, not monotone. m_k 25 g, 1.0
// (f = 2): 518 at 5.16 mm (these with the split decided by the previous substep's query; since,
// by the substep's own query at its start). **m_k 40 g (= 8 g x 250 / 50), 1.0 (f = 2, the
// stability bound governs: h w_k = 0.81): all 7 inside, 3.50 mm deepest, none pierced, the same 7
// verdicts, 1.45-1.76x today's near substeps on these deep-contact shots (0.84-0.93x the 40 g skin
// without its substeps, which costs its ~2x on every shot that comes near the target) and 1x on
// shots that hold no stiffened contact**; seed 3's near misses 625, 1623, 1608 (5.39, 5.29,
// 4.97 mm today) 3.89, 1.60, 1.88 mm, verdicts unchanged. Shoot.SkinSubstepsKeepTheAirNetsPierced-
// DrawsInTheSkin. Only with contact.stepping substep and symplectic Euler (a ConfigError naming
// the key otherwise). Not the default: it moves the full-net verdicts the figures rest on.
// A thread's force is split between its end nodes with linear weights (1 - t, t), t in [0, 1] the
// contact point's position along the segment; v_net(s) = (1 - t) v_i + t v_j. For a thread lying
// flat on a face (the closest point is not unique) t is the centroid of the penetration depth
// sampled along the segment, so a thread pressed evenly loads both ends evenly.
// The target receives -f applied at s (the point of the net's axis the force acts through), so
// the pair conserves linear and angular momentum exactly: torque about the CoM (s - p_WT) x (-f).
//
// Detection: a broad phase (net AABB, then each primitive's bounding sphere against the target's
// bounding sphere, then its box against the mesh box in the body frame) leaves only candidate
// primitives; each goes to fcl::collide as an fcl::Capsuled / fcl::Sphered of radius R against the
// mesh's OBBRSS BVH, which returns the triangles it overlaps (contact info is NOT requested from
// FCL: its triangle contacts are unsigned, e.g. sphere-triangle flips the normal once the centre
// crosses the face plane, which would push a node further in; and mesh-vs-shape distance() is
// wrong for overlapping pairs, STACK.md). The exact signed geometry above is then computed on
// those triangles only.
// Candidate cache: each FCL query is made with the primitive inflated by `candidate_skin` and its
// triangle list is kept, in the body frame, with the primitive's end points. While neither end
// point has moved by more than the skin (relative to the target), the current primitive lies
// inside the query one, so the list still holds every triangle it can touch: the result is the
// same as with a fresh query, and FCL is called again only after such a move.
//
// The sdf narrow phase (`narrow_phase: sdf`, issue 11): the same broad phase and force law, the
// geometry from the target's signed distance field (mesh_sdf.h: a uniform grid of cell `sdf_cell`,
// built once per mesh and cell, shared by every contact in the process, trilinear interpolant
// phi_h with |phi_h - phi| <= (sqrt 3 / 2) h proved, ~7 um mean / 0.17 mm 99th percentile near the
// Mavic's surface at h = 1 mm). A thread's phi is the minimum of phi_h along its axis, bounded
// between 17 samples by phi_h's Lipschitz constant (an interval whose bound clears R is not
// refined; one that does not is bisected, down to 2 cells in every such interval while its bound
// lies a cell below the smallest value found, so a thin part crossing a long thread between two
// samples is not hidden by a lighter touch elsewhere on it; the minimum refined by golden
// section); its normal is
// phi_h's normalised gradient there, its contact point the centroid of the sampled penetration
// profile as above. A primitive proven clear keeps clearance / K (K: Lipschitz; a thread probed untouched,
// at most 0.1 mm, contact.cc SdfThread) until an end point moves that far relative to the target.
// Thin parts: the 4 mm rotor discs and 12 mm arms stay inside on their mid-planes at h = 1 mm
// (mesh_sdf_test throws threads and knots at them at 26 m/s: they bounce like the exact path's).
// `fcl` stays the exact reference.
//
// Limits: the nearest-triangle sign assumes one closed outward shell near the contact; where
// shells of a union overlap (an arm entering the body), an axis inside both may see an inner
// face and be pushed the wrong way. A primitive whose axis goes deeper than R inside the mesh
// is within R of no triangle and feels no force (tunnelling): stiffness and thickness must keep
// penetrations below R (d <= 2R by construction). A contact whose axis has reached the surface
// (d >= R: a thread's segment cuts a face, a node's centre is on or inside it) is counted in
// ContactResult::pierced: from there on the net can pass through the target. Measured (issue 9,
// README "What it does to captures"): at frequency 5000 (the default until 2026-12-24) the default
// net's centred captures reach d = R, and the 250 g air-drag net's pocket slips through a hovering
// Mavic within 0.11 s; at 20000 neither pierces, and verdicts stop changing with w (to the rim's
// step chaos) from 10000 for the drag-free net and 20000 for the air net: hence the default 20000.
// A thread
// touching the mesh in several places gets one contact (at its nearest triangle). When node
// spheres are on, a knot touching the mesh is pushed by its sphere and by its threads.
//
// Allocation: the BVH and the triangle tables are built once in the constructor; Compute reuses
// its buffers (candidate lists, FCL result, contact list) and allocates only while they grow.
// FCL itself allocates inside collide() (traversal node, its BV of the query shape).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "netcatch/core/config.h"
#include "netcatch/core/mesh.h"
#include "netcatch/net/net_model.h"

namespace netcatch {

/// Penalty contact between the net and a rigid target (schema struct, `contact.` keys).
struct ContactParams {
  double frequency = 20000.0;         // rad/s, contact natural frequency w (k = m_eff w^2): the
                                      // weights' pull cannot push a thread through (Limits)
  double damping_ratio = 0.5;         // -, zeta on the approaching normal velocity only
  double friction_coefficient = 0.3;  // mu, Coulomb
  double friction_velocity = 0.01;    // m/s, v_s regularising Coulomb friction near zero slip
  double thickness = 0.005;           // m, contact skin added to the thread radius (deeper than
                                      // the largest penetration: no tunnelling, see above)
  bool node_spheres = true;           // also test a sphere of the same radius at every node
  double step_fraction = 0.1;         // -, explicit schemes near the target: h w <= this (accuracy
                                      // of the impact impulse: ~1 % at 0.1, see shoot.h)
  double candidate_skin = 0.005;      // m, FCL queries inflated by this; their triangle lists are
                                      // reused until a primitive moves this far (0 = query always)
  std::string narrow_phase = "fcl";   // fcl (exact, the reference) | sdf (mesh_sdf.h grid)
  double sdf_cell = 0.001;            // m, grid cell h of the sdf narrow phase (2 mm: the near
                                      // shot's impulse 1.7 % off the exact path, 1 mm: 0.56 %)
  std::string stepping = "substep";   // symplectic Euler near the target: substep (the whole net
                                      // at h w <= step_fraction) | multirate | analytic (shoot.h)
  double stiffness_mass = 0.008;      // kg, m_k of the stiffened skin beyond stiff_depth (0 = off:
                                      // the mass-proportional law alone, the default until 2026-12-25)
  double stiff_depth = 0.0015;        // m, d_s: depth where the stiffened skin starts
  double stiff_step_fraction = 0.0;   // -, substeps of the stiffened skin (shoot.h): a substep whose
                                      // query has a stiffened contact: h w sqrt(m_k / m_min) <= this
                                      // (0 = off: the step_fraction substeps only, today's shots)

  template <class V>
  void Visit(V& v) {
    // Upper bounds (issue 13; fuzz_cli.py hung on 2^31..1e18 rad/s, damping 65536..1e9, a 2^32 m
    // skin): near the target the explicit step is contact.step_fraction / frequency, so 1e6 rad/s
    // is already a 1e-6 s step at step_fraction 1, 50x the stiffest contact measured (20000-40000
    // rad/s pierce nothing, README "What it does to captures").
    v("frequency", frequency, Field{"rad/s", "contact natural frequency w (stiffness m_eff w^2)"}.Positive().AtMost(
        1e6, "above what an explicit step can resolve in a shot of useful length (h <= step_fraction / frequency)"));
    v("damping_ratio", damping_ratio, Field{"-", "contact damping ratio (approach only)"}.NonNegative().AtMost(
        100, "100 times critical damping (1); the step shrinks as 1 / (1 + damping_ratio)"));
    v("friction_coefficient", friction_coefficient, Field{"-", "Coulomb friction mu"}.NonNegative());
    v("friction_velocity", friction_velocity, Field{"m/s", "slip speed regularising friction"}.Positive());
    v("thickness", thickness, Field{"m", "contact skin added to the thread radius"}.NonNegative().AtMost(
        0.1, "a skin of 10 cm around a thread (20x the default 5 mm) is no thread's contact"));
    v("node_spheres", node_spheres, Field{"-", "test node spheres as well as thread capsules"});
    v("step_fraction", step_fraction, Field{"-", "explicit step near the target: h * frequency <= this"}.Range(1e-3, 2.0));
    v("candidate_skin", candidate_skin, Field{"m", "FCL candidate-list skin (performance only), 0 = off"}.NonNegative());
    v("narrow_phase", narrow_phase, Field{"-", "fcl (exact closest points) | sdf (signed distance grid)"}.OneOf({"fcl", "sdf"}));
    v("sdf_cell", sdf_cell, Field{"m", "grid cell of the sdf narrow phase"}.Range(2.5e-4, 4e-3));
    v("stepping", stepping,
      Field{"-", "symplectic Euler near the target: substep (whole net) | multirate (contact nodes only) | "
                 "analytic (held contacts in closed form over the step)"}.OneOf({"substep", "multirate", "analytic"}));
    v("stiffness_mass", stiffness_mass,
      Field{"kg", "stiffened skin: the spring beyond stiff_depth is max(m_eff, this) w^2 (0 = off)"}.NonNegative().AtMost(
          0.05, "the corner mass of the default net (50 g): 280 times its lightest knot"));
    v("stiff_depth", stiff_depth, Field{"m", "depth where the stiffened skin starts"}.NonNegative().AtMost(
        0.1, "the largest contact.thickness"));
    v("stiff_step_fraction", stiff_step_fraction,
      Field{"-", "substeps while a contact is stiffened: h w sqrt(stiffness_mass / lightest node) <= this (0 = off)"}
          .NonNegative()
          .AtMost(2.0, "the explicit stability limit of the stiffened spring on the lightest node (h w_k = 2)"));
  }
};

/// Pose and twist of the rigid target: body frame T (the mesh frame, origin at its centre of
/// mass) in world W.
struct RigidPose {
  Eigen::Vector3d p_WT = Eigen::Vector3d::Zero();      // m, CoM position, world
  Eigen::Matrix3d R_WT = Eigen::Matrix3d::Identity();  // body-to-world rotation
  Eigen::Vector3d v_WT = Eigen::Vector3d::Zero();      // m/s, CoM velocity, world
  Eigen::Vector3d w_WT = Eigen::Vector3d::Zero();      // rad/s, angular velocity, world
};

/// One contacting primitive of the last Compute call (world frame).
struct NetContact {
  enum class Kind { kThread, kNode };
  Kind kind = Kind::kThread;
  int index = -1;           // thread index (kThread) or node index (kNode)
  int node_i = -1;          // node receiving (1 - t) f (the node itself for kNode)
  int node_j = -1;          // node receiving t f (-1 for kNode)
  double t = 0;             // position of the contact point along the thread, [0, 1]
  double t_deep = 0;        // position of the axis point the depth is measured at (nearest the surface), [0, 1]
  int triangle = -1;        // nearest mesh triangle
  double depth = 0;         // m, penetration d = R - phi (> 0)
  double mass = 0;          // kg, m_eff carried by the contact point
  Eigen::Vector3d point_W = Eigen::Vector3d::Zero();    // m, application point s on the net axis
  Eigen::Vector3d surface_W = Eigen::Vector3d::Zero();  // m, closest point q on the mesh
  Eigen::Vector3d normal_W = Eigen::Vector3d::Zero();   // unit, from the mesh into the net
  Eigen::Vector3d force_W = Eigen::Vector3d::Zero();    // N, on the net (the target gets -force_W)
};

/// Totals of one Compute call.
struct ContactResult {
  Eigen::Vector3d force_W = Eigen::Vector3d::Zero();   // N, total force on the target, world
  Eigen::Vector3d torque_W = Eigen::Vector3d::Zero();  // N m, total torque on the target about its CoM, world
  int num_contacts = 0;           // contacting primitives (threads + node spheres)
  double max_penetration = 0;     // m, largest d (0 without contact)
  int pierced = 0;                // contacts with d >= R_i - 1 nm: the primitive's axis (thread
                                  // segment, node centre) on or inside the surface (see Limits)
  int broad_phase_candidates = 0; // primitives that passed the broad phase
  int narrow_phase_tests = 0;     // fcl::collide calls made
  int cache_hits = 0;             // candidates served from the triangle-list cache (no FCL call)
  int clearance_skips = 0;        // candidates proven clear by their clearance (no triangle looked at)
  int field_samples = 0;          // sdf narrow phase: interpolations of the distance field made
};

/// Net-target penalty contact. The model (net topology, mesh BVH, triangle tables) is built once;
/// Compute is called once per right-hand-side evaluation. Not thread-safe (reuses buffers and the
/// candidate cache; the cache never changes a result, only whether FCL is asked).
class NetTargetContact {
 public:
  /// @param net          net topology and thread radius (kept by reference: must outlive this)
  /// @param target_mesh  closed, outward-oriented mesh in the target body frame (m), copied
  /// @param params       contact parameters (validated by the config reader)
  /// @throws std::invalid_argument for a mesh without triangles or with a bad index
  NetTargetContact(const NetModel& net, const TriangleMesh& target_mesh, const ContactParams& params);
  ~NetTargetContact();
  NetTargetContact(NetTargetContact&&) noexcept;
  NetTargetContact& operator=(NetTargetContact&&) noexcept;
  NetTargetContact(const NetTargetContact&) = delete;
  NetTargetContact& operator=(const NetTargetContact&) = delete;

  /// Contact forces for node positions r and velocities v (3N each, node-major xyz, world).
  /// @param net_forces  3N, the forces on the nodes (N, world) are ADDED to it
  /// @return the force and torque on the target (the negated sum over the contacts) and counters
  ContactResult Compute(const double* r, const double* v, const RigidPose& target, double* net_forces);

  /// Compute restricted to the listed threads and nodes (node spheres only with node_spheres),
  /// without the net-wide broad phase: the caller guarantees the other primitives do not touch
  /// (e.g. from NearPrimitives). Used by the multirate stepping (shoot.h).
  ContactResult ComputeSubset(const double* r, const double* v, const RigidPose& target, double* net_forces,
                              const std::vector<int>& threads, const std::vector<int>& nodes);

  /// The threads and nodes whose primitive passes the broad phase with its radius grown by
  /// `margin` (m): those that may touch the target while no point of the net moves farther than
  /// margin relative to it. Fills (clears first) `threads` and `nodes` (nodes only with node_spheres).
  void NearPrimitives(const double* r, const RigidPose& target, double margin, std::vector<int>* threads,
                      std::vector<int>* nodes) const;

  /// The contacts of the last Compute call (valid until the next one).
  const std::vector<NetContact>& contacts() const { return contacts_; }

  /// Contact radius R = thread_radius + thickness (m) of threads and knot spheres.
  double contact_radius() const { return radius_; }
  /// Radius of node i's sphere (m): R, or corner_radius + thickness for a corner mass if larger.
  double node_radius(int i) const { return node_radius_[i]; }
  /// The target's bounding sphere in its body frame (centre, m) and its radius plus the largest
  /// contact radius (m): a net whose nodes all lie farther than this from the centre cannot touch.
  const Eigen::Vector3d& reach_center() const;
  double reach() const { return reach_; }
  const ContactParams& params() const { return params_; }

 private:
  struct Impl;
  ContactResult ComputeImpl(const double* r, const double* v, const RigidPose& target, double* net_forces,
                            const int* threads, int num_threads, const int* nodes, int num_nodes);
  const NetModel* net_;
  ContactParams params_;
  double radius_ = 0;
  double reach_ = 0;
  std::vector<double> node_radius_;
  std::unique_ptr<Impl> impl_;
  std::vector<NetContact> contacts_;
};

}  // namespace netcatch
