// netcatch/pursuit/autofire.h — the auto-fire decision of an armed pursuer and the scoring of a shot.
//
// The net gun is fixed to the body, pointing forward and `gun.pitch_deg` below the body x axis; its
// muzzle sits at dp_gun^B. At every control step an armed pursuer expresses its *estimate* of the
// target in its shooter frame S (envelope.h: origin at the muzzle, x_S along the launch axis,
// y_S = normalise(up x axis), z_S = x_S x y_S; the target's velocity relative to the shooter, since the
// net inherits the shooter's velocity) and asks the envelope model (paper section V-D) whether the
// target is capturable; netcatch::FireDecision fires after the dwell (paper: 0.5 s).
//
// The envelope comes from the lookup table `fire.table` (net/envelope_table.h: built from the full
// net over the shooter's body-frame velocity; the decision interpolates at the pursuer's own
// velocity, with the target's absolute velocity in S since the table's net already carries the
// shooter's). The table's mount pitch must equal gun.pitch_deg, and its net the one it was built for
// (its hash). The decision interpolates at TableConditions (the velocity in the gun's heading
// frame; the body frame when level). `fire.table: none` builds a single model instead from one full-net shot of
// `fire.net_scenario` along the gun axis of a level pursuer at rest (the target's velocity is then
// taken relative to the shooter).
//
// Scoring is behind ShotScorer: given the shooter at fire time and the target's true trajectory over
// the scorer's window, it returns captured / grazed / missed and the time of first contact.
//   scorer: envelope — the envelope's own time-of-flight test on the TRUE target state at fire time
//            (the envelope's opinion, never the physics' verdict; it never says "grazed").
//   scorer: full_net — the full net + FCL contact shot (`netcatch shoot`) on the true target state
//            at fire time: the physics' verdict (full_net_scorer.h). Built in; a factory registered
//            with RegisterShotScorer("full_net", ...) takes precedence (tests probe the runner so).
#pragma once

#include <cmath>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "netcatch/core/config.h"
#include "netcatch/core/status.h"
#include "netcatch/net/capture.h"
#include "netcatch/net/contact.h"
#include "netcatch/net/envelope.h"
#include "netcatch/net/envelope_table.h"
#include "netcatch/net/shot_cost.h"
#include "netcatch/pursuit/interfaces.h"
#include "netcatch/pursuit/target_motion.h"

namespace netcatch::pursuit {

struct GunParams {
  double pitch_deg = 45.0;                // deg, launch axis below the body x axis (paper: 45 deg down)
  Vec3d muzzle_offset{0.25, 0.0, -0.15};  // m, muzzle in the body frame

  template <class V>
  void Visit(V& v) {
    v("pitch_deg", pitch_deg, Field{"deg", "net gun axis below the body x axis"}.Range(0, 89));
    v("muzzle_offset", muzzle_offset, Field{"m", "muzzle position in the body frame"});
  }
};

struct FireParams {
  std::string test = "static";               // static (paper: inside A, outside B) | time_of_flight |
                                             // rim (the knot sheet's edge loop, envelope_table.h; a table
                                             // with a rim) | sheet (the whole sheet's reach; the same table)
  double dwell = 0.5;                        // s, capturable this long without interruption before firing
  std::string decision_state = "estimate";   // estimate (the pursuer's own) | truth (oracle, for studies)
  std::string table = "envelope/default.json";  // lookup table (data-relative or path) | none
  std::string net_scenario = "scenarios/net_default.yaml";  // net shot the envelope is built from (table: none)
  double open_fraction = 0.5;                // -, EnvelopeParams::open_fraction
  std::string after_miss = "end";            // end: the first verdict ends the trial | continue: others may shoot
  double min_track_time = 0.0;               // s, an estimate must be initialised this long before arming counts
  double rim_margin = -1;                    // m, rim test: the target's clearance inside the knot sheet
                                             //   (< 0: the table's rim_margin, the target's half-extent;
                                             //   more covers the estimate's error)

  template <class V>
  void Visit(V& v) {
    v("test", test, Field{"-", "envelope test"}.OneOf({"static", "time_of_flight", "rim", "sheet"}));
    v("dwell", dwell, Field{"s", "capturable dwell before firing"}.NonNegative());
    v("decision_state", decision_state, Field{"-", "target state the decision uses"}.OneOf({"estimate", "truth"}));
    v("table", table, Field{"-", "envelope lookup table (data-relative or path), or none"});
    v("net_scenario", net_scenario, Field{"-", "net-shot YAML the envelope is built from when table is none"});
    v("open_fraction", open_fraction, Field{"-", "envelope open fraction"}.Range(0.01, 1));
    v("after_miss", after_miss, Field{"-", "what a miss does"}.OneOf({"end", "continue"}));
    v("min_track_time", min_track_time, Field{"s", "initialised this long before the envelope counts"}.NonNegative());
    v("rim_margin", rim_margin, Field{"m", "rim test clearance inside the knot sheet (< 0: the table's)"});
  }
};

struct ScorerParams {
  std::string kind = "envelope";  // envelope | full_net (full_net_scorer.h)
  double window = 0.0;            // s, target trajectory recorded after the shot (and the full-net shot's
                                  // duration); 0 = auto: envelope t_close / the net scenario's duration
  // full_net only (full_net_scorer.h):
  std::string mesh = "meshes/target_mavic.obj";  // target mesh (data folder or path)
  std::string target_motion = "kinematic";       // kinematic (constant-acceleration path) | free (0.9 kg rigid body)
  double rate_hz = 200;                          // Hz, output rate of the shot (the verdict's hold sampling)
  ContactParams contact;                         // net-target penalty contact (net/contact.h)
  CaptureParams capture = StopAtVerdict();       // verdict criterion (net/capture.h); ends at the verdict

  template <class V>
  void Visit(V& v) {
    v("kind", kind, Field{"-", "who scores a shot"}.OneOf({"envelope", "full_net"}));
    // Upper bound (issue 13): fuzz_cli.py's 5e4..1e6 s were refused naming fire.net_scenario's
    // output rows instead of this key.
    v("window", window, Field{"s", "trajectory window after the shot, 0 = auto"}.NonNegative().AtMost(
        10, "a net flies 200 m in 10 s at 20 m/s, 25x the paper's 8 m shots"));
    v("mesh", mesh, Field{"-", "full_net: target mesh file (data folder or path)"});
    v("target_motion", target_motion, Field{"-", "full_net: target body in the shot"}.OneOf({"kinematic", "free"}));
    v("rate_hz", rate_hz, Field{"Hz", "full_net: shot output rate"}.Positive().AtMost(
        kMaxScoredShotRateHz, kMaxScoredShotRateWhy));  // (net/shot_cost.h: why)
    v.Section("contact", contact);
    v.Section("capture", capture);
  }
  static CaptureParams StopAtVerdict() {
    CaptureParams c;
    c.stop_at_verdict = true;
    return c;
  }
};

/// Shooter geometry at one instant.
struct ShooterFrameW {
  Vec3 muzzle_W = Vec3::Zero();   // m
  Mat3 R_WS = Mat3::Identity();   // shooter frame -> world
  Vec3 v_W = Vec3::Zero();        // m/s, shooter velocity (inherited by the net)
};
ShooterFrameW ShooterAt(const VehicleSnapshot& pursuer, const GunParams& gun);
/// Target position and relative velocity in S.
void ToShooter(const ShooterFrameW& s, const Vec3& p_W, const Vec3& v_W, Vec3& p_S, Vec3& v_S);

/// A fired shot and the truth the scorer needs.
struct ShotRecord {
  int shooter = 0;
  double t_fire = 0;                  // s
  VehicleSnapshot shooter_state;      // true shooter at fire time
  ShooterFrameW frame;                // shooter frame at fire time
  std::vector<double> t;              // s, since the run began: t_fire, ... t_fire + window
  std::vector<TargetState> target;    // true target state at each t
  Vec3 wind_W = Vec3::Zero();         // m/s, the wind at fire time (mean + gust; acts through the net's drag)
};

struct ShotVerdict {
  enum class Kind { kCaptured, kGrazed, kMissed };
  Kind kind = Kind::kMissed;
  double t_contact = -1;   // s (run time) of first contact, -1 = none
  double max_penetration = NAN;  // m, full_net: the shot's deepest contact (NaN: the scorer shoots no net)
  long pierced_queries = -1;     // full_net: contact queries where a thread's axis reached the target's
                                 // surface, where the net can pass through it (-1: no net shot)
  std::string scorer;      // "envelope" | "full_net" ...
  std::string detail;
  /// How the scorer's own simulation ended (full_net: the net + contact shot's status, e.g.
  /// integrator_failure with CVODE's flag; complete for the envelope scorer). A verdict whose
  /// shot did not complete was taken on part of the flight: the runner ends the trial with that
  /// status instead of counting the verdict (runner.h).
  RunStatus status;
  static std::string Name(Kind k);
};

class ShotScorer {
 public:
  virtual ~ShotScorer() = default;
  virtual std::string name() const = 0;
  /// Seconds of true target trajectory needed after the fire time.
  virtual double window() const = 0;
  virtual ShotVerdict Score(const ShotRecord& shot) = 0;
};

/// The envelope model the decision (and the envelope scorer) uses.
struct Envelope {
  std::shared_ptr<const EnvelopeTable> table;  // the lookup table (null with fire.table: none)
  std::shared_ptr<const EnvelopeModel> model;  // the table at a shooter at rest, or the single shot's
  double build_seconds = 0;   // wall time of the full-net shot + model
  std::string net_scenario;   // resolved path
  double rim_margin = -1;     // m, fire.rim_margin (< 0: the table's)
};
/// Builds the envelope from the configured net shot along the gun axis. Throws ConfigError naming
/// fire.net_scenario for a missing/bad file, or for a shot that does not complete (its status and
/// CVODE's message in the expectation).
Envelope BuildEnvelope(const FireParams& fire, const GunParams& gun, const std::string& key_prefix = "fire");

/// The table's launch conditions of a shooter: its velocity in the gun's heading frame H (x_H the
/// launch axis projected on the horizontal, z_H up) — the body frame of a level pursuer, and for a
/// tilted one the velocity at which the table's level launch moves the same way relative to its
/// S (issue 10), and the launch axis's pitch below the horizontal (the table's attitude axis).
LaunchConditions TableConditions(const ShooterFrameW& s, const Mat3& R_WB);
/// Capturability of a target state (world) for a shooter under the configured test: through the
/// table when there is one (interpolated at TableConditions), else the single model.
bool Capturable(const Envelope& env, const std::string& test, const ShooterFrameW& s, const Mat3& R_WB,
                const Vec3& p_W, const Vec3& v_W);
/// Capturability with a single model (the target's velocity relative to the shooter).
bool Capturable(const EnvelopeModel& env, const std::string& test, const ShooterFrameW& s, const Vec3& p_W,
                const Vec3& v_W);

/// scorer: envelope.
class EnvelopeScorer final : public ShotScorer {
 public:
  EnvelopeScorer(std::shared_ptr<const EnvelopeModel> env, double window) : env_(std::move(env)), window_(window) {}
  std::string name() const override { return "envelope"; }
  double window() const override { return window_; }
  ShotVerdict Score(const ShotRecord& shot) override;

 private:
  std::shared_ptr<const EnvelopeModel> env_;
  double window_;
};

/// Application hook for other scorers: factory(envelope, scorer params). A registered factory takes
/// precedence over the built-in full_net; registering nullptr removes it.
using ShotScorerFactory = std::function<std::unique_ptr<ShotScorer>(const Envelope&, const ScorerParams&)>;
void RegisterShotScorer(const std::string& kind, ShotScorerFactory f);
/// The configured scorer; throws ConfigError naming scorer.kind when it is not available.
std::unique_ptr<ShotScorer> MakeShotScorer(const ScorerParams& p, const Envelope& env, const std::string& key_prefix = "scorer");

}  // namespace netcatch::pursuit
