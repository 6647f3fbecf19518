// netcatch/net/envelope_validation.h — how often the fast envelope decision is right, judged by
// the full net + contact verdict (issue 3, deliverable 7).
//
// A seeded draw of target states relative to the shooter: position uniform in a box of the
// shooter frame S (over and beyond the envelope), velocity uniform in the ball of radius
// max_speed (any direction), heading uniform, and launch conditions uniform over the table's
// grid. Each draw is shot with the full net at a kinematic target (the truth: captured or not)
// and decided by the envelope variants:
//   static          the paper's test (inside A, outside B) at the draw's position;
//   tof_corners     the time-of-flight test against the corner quadrilateral itself (fraction 1);
//   tof             the same with the table's capture_fraction (the quadrilateral scaled about its
//                   centroid; calibrated once on a separate draw and stored with the table);
//   tof_refit       the fraction refitted on this draw: the one that maximises accuracy on the
//                   first `calibration_fraction` of the draws (train), scored on the rest only;
//   tof_refit_by_time  the same per bin of the crossing time (a time-dependent fraction);
//   tof_through_close  the quadrilateral test with the table's fraction searched past t_close
//                   (CrossingAfterOpen below);
//   rim             tables with a rim (envelope_table.h): the target inside the net's knot sheet
//                   by the table's rim_margin where the plane passes it; rim_refit: the margin
//                   with the best MCC on the training draws, scored on the rest only;
//   sheet           tables with a sheet: the same question of the whole knot sheet's reach
//                   (envelope_table.h: late in the window the edge loop recoils through the
//                   centre while the sheet still catches); sheet_refit as rim_refit;
//   loop_logged     (validation.from_runs) the run's own decision on the true target as logged.
// Rates are fractions of the scored draws: false fire = envelope fires, truth not captured;
// missed opportunity = envelope holds, truth captured; accuracy = 1 - the two.
//
// Skill (issue 10, core/skill.h): because the truth is rare in a uniform draw (a never-firing
// rule is "accurate"), every variant also carries its confusion matrix with precision, recall,
// F1, Matthews correlation and balanced accuracy, each with a 95 % interval, and the summary
// holds the same figures for the no-skill rules (never, always, random at the base rate) on the
// same draws.
//
// The skill check (issue 10, deliverable 6; core/skill.h SkillShortfalls): summary.json's
// `skill_check` judges every variant AND every no-skill rule by the same requirement — recall's
// and the Matthews correlation's lower 95 % bounds above `skill_recall_lo` / `skill_mcc_lo` —
// and lists the shortfalls (empty: met). A requirement the no-skill rules meet says nothing; the
// defaults (0.4, 0.3) are the ones the `validation` ctest asserts.
//
// The truth's own floor (issue 10): near the capture boundary the net's chaotic motion can flip
// the verdict under a tiny change. With `validation.twin` each draw is shot a second time with
// the launch speed changed by `twin_speed_change` (relative) and the integrator at
// `twin_step_factor` of its step (explicit schemes: the fixed step and the contact substep;
// CVODE: rtol and atol scaled by it). The twin's verdict, read as a predictor of the first, has
// a precision and a recall below 1 where the truth is not repeatable; an envelope cannot be asked
// to agree with the truth better than the truth agrees with itself. The summary's `truth_floor`
// reports the self-agreement and, per variant, the goal adjusted to the floor: precision >=
// min(goal_precision, 1 - floor_factor (1 - twin precision)), likewise recall.
//
// Two draw distributions (`validation.distribution`, issue 10 piece A; each run scores one and
// summary.json's `distribution` names it with its parameters):
//   box       the draw above: target position uniform in the box, the truth rare (a few per cent
//             captured), so most draws are far from any decision and say little about it.
//   boundary  most draws near the decision boundary. The net overtakes a target once (it flies
//             at ~20 m/s, targets at <= 6 m/s) and whether it captures is decided where the
//             target is when the net's plane passes it: inside the net's bunched centre it is
//             wrapped, near the rim it is grazed or missed (issue 3: captured targets sit within
//             ~0.6 m of the gun axis while the corners span ~2 m). So the draw is made in the
//             coordinates of that crossing instead of the launch position:
//               launch conditions  uniform over the table's grid (as in the box);
//               crossing time t_c  uniform in [boundary_time_min x t_open, boundary_time_max x
//                                  t_close] (the table's interpolated open / close times at those
//                                  conditions; clamped to the window): along the gun axis the
//                                  verdict changes where the net is not yet open and where it
//                                  has closed, and this span straddles both;
//               place at t_c       the net's centroid at t_c (the table's corner tracks, i.e. the
//                                  full net's own corners, linear in time between samples) plus
//                                  rho x R(t_c) along a direction uniform in the net's plane, R
//                                  the mean centroid-to-corner distance at t_c, rho uniform in
//                                  [boundary_radius_min, boundary_radius_max] (uniform in the
//                                  radius, not the area: every band of radius is drawn equally
//                                  often, so the rim of the capture region — rho ~ 0.3-0.5 — is
//                                  not swamped by the outer annulus as in an area-uniform draw);
//               velocity, heading  as in the box (uniform ball of max_speed, heading uniform);
//               launch position    p0 = place - v t_c (the target reaches the place at t_c).
//             The geometry comes from the table (the full net's corners at the grid nodes), not
//             from any decision rule, so no variant is favoured by where the draws fall; but the
//             figures are conditional on this distribution (not reweighted to the box's) and are
//             reported apart from it. Its own seeded stream ("envelope-validation-boundary"), so
//             the box draws are unchanged by its presence.
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "netcatch/core/config.h"
#include "netcatch/core/skill.h"
#include "netcatch/net/capture.h"
#include "netcatch/net/contact.h"
#include "netcatch/net/envelope_table.h"
#include "netcatch/net/shoot.h"
#include "netcatch/net/shot_cost.h"

namespace netcatch {

struct ValidationParams {
  std::string table = "envelope/default.json";  // data folder or path
  int draws = 2000;                              // target states drawn
  int jobs = 2;                                  // worker threads (0 = all cores)
  Vec3d box_min{1.0, -2.0, -2.0};                // m, draw box in S
  Vec3d box_max{13.0, 2.0, 2.0};                 // m
  double max_speed = 6.0;                        // m/s, target speed bound
  double window = 1.0;                           // s, simulated flight per shot
  double calibration_fraction = 0.5;             // -, share of draws that fit tof_calibrated
  double output_rate_hz = 200;                   // Hz, sampling of the truth shots
  bool twin = true;                              // shoot a perturbed twin of every draw (truth floor)
  double twin_speed_change = 1e-6;               // -, relative change of launch.speed for the twin
  double twin_step_factor = 0.5;                 // -, the twin's integrator step (or tolerances) x this
  int bootstrap = 2000;                          // resamples for the MCC / F1 / balanced-accuracy intervals
  double goal_precision = 0.95;                  // -, issue 10's goals (reported, never asserted here)
  double goal_recall = 0.90;                     // -
  double floor_factor = 1.5;                     // -, allowed error = this x the truth's own disagreement
  std::string distribution = "box";              // box | boundary (see the header comment)
  double boundary_time_min = 0.5;                // -, earliest crossing time / the table's t_open
  double boundary_time_max = 1.5;                // -, latest crossing time / the table's t_close
  double boundary_radius_min = 0.0;              // -, crossing offset from the net's centroid / R(t_c)
  double boundary_radius_max = 0.8;              // -
  double skill_recall_lo = 0.4;                  // -, skill check: floor on recall's lower 95 % bound
  double skill_mcc_lo = 0.3;                     // -, skill check: floor on the MCC's lower 95 % bound
  std::vector<std::string> from_runs;            // loop decision states: run / batch folders (distribution runs)
  double min_coverage = 0.99;                    // -, runs: share of the logged states the table's grid must cover

  /// summary.json's `distribution`: the name and the parameters of the draw.
  nlohmann::json DistributionJson() const;

  template <class V>
  void Visit(V& v) {
    v("table", table, Field{"-", "envelope table (data folder or path)"});
    // Upper bound (issue 13): a draw is one truth shot (~0.1-0.4 s of CPU); fuzz_cli.py's 65536
    // ran for hours. 20,000 is 10x the full draw (2,000): a 95 % interval on a rate is
    // then +-0.7 % wide at most.
    v("draws", draws, Field{"-", "number of target states"}.AtLeast(1).AtMost(
        20000, "10x the full validation's 2,000 draws, hours of CPU; intervals narrower than +-0.7 % gain nothing"));
    v("jobs", jobs, Field{"-", "worker threads (0 = all cores)"}.AtLeast(0));
    v("box_min", box_min, Field{"m", "draw box lower corner, shooter frame"});
    v("box_max", box_max, Field{"m", "draw box upper corner, shooter frame"});
    v("max_speed", max_speed, Field{"m/s", "target speed bound"}.NonNegative());
    v("window", window, Field{"s", "flight simulated per truth shot"}.Positive().AtMost(
        100, "the truth shot's duration (net duration's bound)"));
    v("calibration_fraction", calibration_fraction, Field{"-", "draws used to fit the calibrated variant"}.Range(0.05, 0.95));
    v("output_rate_hz", output_rate_hz, Field{"Hz", "sampling of the truth shots"}.Positive().AtMost(
        kMaxScoredShotRateHz, kMaxScoredShotRateWhy));  // (shot_cost.h: why)
    v("twin", twin, Field{"-", "shoot a perturbed twin of every draw (the truth's self-agreement)"});
    v("twin_speed_change", twin_speed_change, Field{"-", "twin: relative change of launch.speed"}.Range(-0.1, 0.1));
    v("twin_step_factor", twin_step_factor, Field{"-", "twin: integrator step (or tolerances) times this"}.Range(0.01, 1.0));
    // At most 1e5 (a few seconds on 2,000 draws): 1e9, found by test/fuzz/fuzz_cli.py, ran for hours.
    v("bootstrap", bootstrap, Field{"-", "bootstrap resamples for MCC / F1 / balanced accuracy intervals"}.Range(0, 100000));
    v("goal_precision", goal_precision, Field{"-", "precision goal (reported)"}.Range(0, 1));
    v("goal_recall", goal_recall, Field{"-", "recall goal (reported)"}.Range(0, 1));
    v("floor_factor", floor_factor, Field{"-", "allowed error as a multiple of the truth's disagreement"}.Range(1, 100));
    v("distribution", distribution, Field{"-", "draw distribution: box (uniform box) or boundary (near the decision boundary)"}.OneOf({"box", "boundary"}));
    v("boundary_time_min", boundary_time_min, Field{"-", "boundary draw: earliest crossing time as a multiple of t_open"}.Range(0, 10));
    v("boundary_time_max", boundary_time_max, Field{"-", "boundary draw: latest crossing time as a multiple of t_close"}.Range(0, 10));
    v("boundary_radius_min", boundary_radius_min, Field{"-", "boundary draw: least crossing offset from the net's centroid / corner radius"}.Range(0, 10));
    v("boundary_radius_max", boundary_radius_max, Field{"-", "boundary draw: largest crossing offset from the net's centroid / corner radius"}.Range(0, 10));
    v("skill_recall_lo", skill_recall_lo, Field{"-", "skill check: floor on the lower 95 % bound of recall"}.Range(0, 1));
    v("skill_mcc_lo", skill_mcc_lo, Field{"-", "skill check: floor on the lower 95 % bound of the Matthews correlation"}.Range(-1, 1));
    v("from_runs", from_runs, Field{"-", "folders of pursuit runs / batches with decision logs (output.decision_states); non-empty: validate on those states"});
    v("min_coverage", min_coverage, Field{"-", "from_runs: least share of the logged states inside the table's grid"}.Range(0, 1));
  }
};

/// `netcatch envelope validate` config.
struct ValidationConfig {
  ValidationParams validation;
  ContactParams contact;
  CaptureParams capture;
  std::string target_mesh = "meshes/target_mavic.obj";
  std::uint64_t seed = 1;

  template <class V>
  void Visit(V& v) {
    v.Section("validation", validation);
    v.Section("contact", contact);
    v.Section("capture", capture);
    v("target_mesh", target_mesh, Field{"-", "target mesh"});
    v("seed", seed, Field{"-", "draw seed"});
  }
  void Validate() const;
};

/// One decision state of the pursuit loop (issue 10, deliverable 3): an armed pursuer at one
/// control step, as the loop's DecisionStateLogger writes it (pursuit/decision_log.h; the
/// columns are DecisionStateColumns()). World frame unless said otherwise.
struct LoopDecisionState {
  int source = 0;                      // index into the folders given
  int trial = 0, pursuer = 0;
  double t = 0;                        // s, run time of the control step
  Eigen::Vector3d muzzle_W = Eigen::Vector3d::Zero();   // m, the gun's muzzle
  Eigen::Vector3d axis_W = Eigen::Vector3d::UnitX();    // -, the launch axis x_S
  Eigen::Vector3d shooter_v_W = Eigen::Vector3d::Zero();  // m/s, inherited by the net
  Eigen::Vector3d body_v = Eigen::Vector3d::Zero();     // m/s, the same in the body frame (the table's axes)
  Eigen::Vector3d level_v = Eigen::Vector3d::Zero();    // m/s, in the gun's heading frame H (x_H: the axis
                                                        //   projected on the horizontal, z_H up)
  Eigen::Vector3d wind_W = Eigen::Vector3d::Zero();     // m/s, the wind of the step (mean + gust)
  double roll = 0, pitch = 0;          // rad, body attitude (ZYX)
  double axis_pitch_deg = 45;          // deg, the launch axis below the horizontal
  bool capturable_est = false, capturable_true = false;  // the run's own envelope decisions
  std::vector<TargetPathSample> path;  // the target's logged true path, times since t (first: t)
  double path_end = 0;                 // s after t the log covers (beyond: the last sample's parabola)
};
/// Column names of decisions.csv and decision_paths.csv, and the format of decisions.json.
const std::vector<std::string>& DecisionStateColumns();
const std::vector<std::string>& DecisionPathColumns();
inline constexpr const char* kDecisionFormat = "netcatch-decision-states";

/// The decision states of the folders (each with decisions.json, decisions.csv,
/// decision_paths.csv), the target path of each cut to `window` s. Checks the table hash the run
/// decided with against `table_hash`. Throws ConfigError naming the file (or the key
/// table_hash) for a folder without decision logs, a malformed file, no states, or another net.
std::vector<LoopDecisionState> LoadLoopStates(const std::vector<std::string>& dirs, const std::string& table_hash,
                                              double window);
/// The truth shot of a loop state: the table's net launched from the logged muzzle along the
/// logged axis with the shooter's velocity and the step's wind, at the target on its logged path.
ShootConfig LoopStateShot(const EnvelopeBuildConfig& net, const LoopDecisionState& s);

struct ValidationDraw {
  LaunchConditions conditions;
  int loop_state = -1;                // runs: index into ValidationResult::loop_states (-1: a drawn state)
  Eigen::Vector3d p_S = Eigen::Vector3d::Zero(), v_S = Eigen::Vector3d::Zero();  // m, m/s
  double yaw = 0;                     // rad, target heading
  double cross_time = NAN;            // s, boundary draw: the drawn crossing time t_c (box: NaN)
  double cross_radius = NAN;          // -, boundary draw: the drawn offset rho (box: NaN)
  CaptureVerdict::Outcome truth = CaptureVerdict::Outcome::kMissed;
  double first_contact_time = -1;
  double max_penetration = 0;         // m, the truth shot's deepest contact (ShotResult::max_penetration)
  long pierced_queries = 0;           // its contact queries where a thread's axis reached the surface
  bool fire_static = false;
  std::vector<double> tof;            // crossing time per candidate capture fraction (< 0: hold)
  double tof_table = -1;              // crossing time with the table's capture fraction
  std::vector<double> rim;            // rim test per candidate margin (ValidationResult::rim_margins; < 0: hold)
  std::vector<double> sheet;          // sheet test per candidate margin (the same margins; < 0: hold)
  RimCrossing rim_cross;              // where the rim / sheet tests judge: crossing time, offset, both radii
  double t_open = NAN, t_close = NAN; // s, the table's open / close times at the draw's conditions
  double late_cross_time = -1;        // s, CrossingAfterOpen: first crossing after t_open (< 0: none)
  double late_gauge = NAN;            // -, its gauge (the least capture fraction that contains it)
  bool calibration = false;           // in the training part
  std::string status;                 // truth shot status ("complete", ...)
  bool has_twin = false;              // the perturbed twin was shot
  CaptureVerdict::Outcome twin_truth = CaptureVerdict::Outcome::kMissed;  // its verdict
  std::string twin_status;
  bool captured() const { return truth == CaptureVerdict::Outcome::kCaptured; }
  bool twin_captured() const { return twin_truth == CaptureVerdict::Outcome::kCaptured; }
};

struct VariantScore {
  std::string name;
  int n = 0, tp = 0, fp = 0, fn = 0, tn = 0;
  double capture_fraction = 1;  // tof variants
  bool test_only = false;       // scored on the test split only (refitted variants)
  BinarySkill skill;            // the same confusion matrix with precision, recall, MCC, ... and intervals
  double accuracy() const { return n ? double(tp + tn) / n : 0; }
  double false_fire_rate() const { return n ? double(fp) / n : 0; }
  double missed_opportunity_rate() const { return n ? double(fn) / n : 0; }
  nlohmann::json ToJson() const;
};

/// The truth against its perturbed twin (see the header comment).
struct TruthFloor {
  int n = 0;                  // draws with a twin (both shots complete)
  int agree = 0;              // same captured / not-captured verdict
  BinarySkill twin;           // the twin's verdict as a predictor of the first
  double agreement() const { return n ? double(agree) / n : 0; }
  nlohmann::json ToJson() const;
};

struct ValidationResult {
  std::vector<ValidationDraw> draws;
  std::vector<LoopDecisionState> loop_states;  // runs: the states scored (draws[i].loop_state)
  nlohmann::json by_source;           // runs: the variants' skill per folder
  nlohmann::json coverage;            // runs: share of all logged states inside the grid, per axis
  std::vector<double> fractions;      // candidate capture fractions
  std::vector<double> rim_margins;    // candidate rim margins (m; the first: the table's)
  std::vector<std::pair<double, double>> fraction_by_time;  // (bin centre s, fitted fraction)
  std::vector<VariantScore> variants; // static, tof_corners, tof, tof_refit
  NoSkillRules no_skill;              // never / always / random on all draws
  NoSkillRules no_skill_test;         // the same on the test split (compare with test-only variants)
  TruthFloor floor;                   // the truth's self-agreement (validation.twin)
  double goal_precision = 0.95, goal_recall = 0.90, floor_factor = 1.5;
  int truth_captured = 0, truth_grazed = 0, truth_missed = 0, failed = 0;
  int truth_pierced = 0;          // truth shots with pierced_queries > 0 (the contact let a thread through)
  double truth_max_penetration = 0;  // m, the deepest contact over every truth shot
  double wall_seconds = 0;
  std::string table_hash;             // the validated table's (summary.json: a replay checks it)
  nlohmann::json distribution;        // ValidationParams::DistributionJson() of the run
  SkillRequirement requirement;       // validation.skill_recall_lo / skill_mcc_lo
  // Where the truth shots ran when not in ValidateEnvelope's validation.jobs threads (netcatch.
  // envelope_validate on Dask: engine, workers, tasks, and that validation.jobs was not used);
  // null: summary.json has no "engine" (the CLI's path). Run metadata, as wall_seconds.
  nlohmann::json engine;
  nlohmann::json Summary() const;     // what summary.json holds
};

/// Where the net's plane first overtakes a target at p0_S moving at v_S (m, m/s, in S), searched
/// along the corner track `tr` from t_lo to t_hi (s) — not only up to t_close as the table's
/// time-of-flight test does: after its corners have closed the net is a bag that still catches a
/// target near its centre (issue 10 notes: 24 of 55 captures of a boundary draw cross after
/// t_close). The plane at each sample: normal along the diagonals' cross product, oriented along
/// +x_S, through the corners' centroid (as envelope.cc); linear between samples. `gauge` is the
/// least capture fraction kappa whose quadrilateral (the corners scaled by kappa about the
/// centroid) contains the crossing point: for a convex quad with edges d_i = q_{i+1} - q_i,
/// orientation s, a_i = s (d_i x (x - c)).n and b_i = s (d_i x (q_i - c)).n < 0, the point is
/// inside the kappa-quad iff a_i - kappa b_i >= 0 for all i, so gauge = max(0, max_i a_i / b_i)
/// (x off the plane does not matter: (d x n).n = 0). time < 0: no crossing in the span (the
/// target not ahead of the net at t_lo, or still ahead at t_hi).
struct NetCrossing {
  double time = -1;   // s
  double gauge = NAN; // -
};
NetCrossing CrossingAfterOpen(const CornerTrack& tr, const Eigen::Vector3d& p0_S, const Eigen::Vector3d& v_S,
                              double t_lo, double t_hi);

/// The draw of `vp.distribution` (positions, velocities, headings, launch conditions; no shots),
/// from the per-run seeded stream of that distribution. Throws ConfigError for an unknown one.
std::vector<ValidationDraw> DrawValidationStates(const ValidationParams& vp, const EnvelopeTable& table,
                                                 std::uint64_t seed);

/// Runs the validation (truth shots in `jobs` threads). progress(done, total).
/// ValidateEnvelope = PrepareValidation, ShootValidationDraw for every draw, ScoreValidation:
/// apart so that the truth shots can run elsewhere (netcatch.envelope_validate on Dask workers,
/// each preparing the same draws from the same seed) and be scored here with the same result.
ValidationResult ValidateEnvelope(const ValidationConfig& cfg, const EnvelopeTable& table,
                                  const std::function<void(int, int)>& progress = {});
/// The draws (or the loop's decision states) with their calibration split; no shots.
ValidationResult PrepareValidation(const ValidationConfig& cfg, const EnvelopeTable& table);
/// Shoots draw d of a prepared validation res (the truth, its twin) and evaluates the table's
/// tests on it: fills d's outcome fields (status .. late_gauge) only; reads res's candidate
/// fractions, margins and loop states (distinct draws may be shot in parallel).
void ShootValidationDraw(const ValidationConfig& cfg, const EnvelopeTable& table, const TriangleMesh& mesh,
                         const ValidationResult& res, ValidationDraw& d);
/// Counts the truths and scores every variant, the no-skill rules and the truth floor on the
/// shot draws (everything of ValidationResult but wall_seconds).
void ScoreValidation(const ValidationConfig& cfg, const EnvelopeTable& table, ValidationResult& res);
/// Writes `envelope validate --out`'s files into the folder `dir`: config.resolved.yaml,
/// summary.json, draws.csv (one row per draw) and corners_S.csv (the table's corner tracks at the
/// grid's centre conditions). The picture is the caller's (the CLI runs plot_envelope.py).
void WriteValidationFiles(const std::string& dir, const ValidationConfig& cfg, const EnvelopeTable& table,
                          const ValidationResult& r);

/// The perturbed twin of a truth shot `s` whose first run gave `first` (see the header comment).
ShootConfig TwinShot(const ShootConfig& s, const ShotResult& first, const ValidationParams& vp);

/// A numeric CSV (a header line, then numbers; "nan" allowed) as columns by name. ReadNumericCsv
/// throws ConfigError naming the file: missing (expected: `what`), malformed, a row of another
/// width; Col a missing column ("the columns of `what`").
struct NumericCsv {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  std::string what;
  std::size_t Col(const std::string& name, const std::string& path) const;
};
NumericCsv ReadNumericCsv(const std::string& path, const std::string& what);

/// The truth shot of draw `d` (ValidateEnvelope's and `netcatch envelope replay`'s): the full net
/// of the table's config + contact at a kinematic target, to the verdict, within validation.window.
/// A drawn state: the table's launch at d.conditions (muzzle at the origin, wind along x), the
/// target at d.p_S, d.v_S (shooter frame) with heading d.yaw. A loop state: LoopStateShot(`loop`).
ShootConfig DrawShot(const ValidationConfig& cfg, const EnvelopeTable& table, const ValidationDraw& d,
                     const LoopDecisionState* loop);

/// draws.csv of `netcatch envelope validate --out` (README "draws.csv"): one row per draw in draw
/// order, every input of its truth shot (draw, position, velocity, yaw, launch conditions; loop
/// states: source folder, trial, pursuer, t_run) and its outcomes. Codes: truth / twin_truth
/// 0 missed, 1 grazed, 2 captured (CaptureVerdict::Outcome; twin_truth nan without a twin);
/// fire_* and calibration 1 yes, 0 no; first_contact_time -1 without contact.
const std::vector<std::string>& DrawColumns();
void WriteDrawsCsv(const std::string& path, const ValidationResult& r);

/// One draw of a validation folder set up again (`netcatch envelope replay DIR --draw N`): `dir`'s
/// config.resolved.yaml and draws.csv row `index` (the column `draw`), the table of
/// validation.table (its hash checked against summary.json's table_hash), for a loop state the
/// decision logs of validation.from_runs. `recorded` holds what draws.csv says (inputs, truth,
/// twin_truth, first contact); `shot` is DrawShot of it. Throws ConfigError: `--draw` for an index
/// not in draws.csv, the file or key for anything else.
struct DrawReplay {
  ValidationConfig cfg;
  EnvelopeTable table;
  ValidationDraw recorded;
  std::vector<LoopDecisionState> loop;  // the loop state (one) or empty
  ShootConfig shot;
  long draws = 0;                       // rows in draws.csv
};
DrawReplay LoadDrawReplay(const std::string& dir, long index);

/// Resolves a data-folder-relative path (absolute or existing paths as given).
std::string ResolveDataPath(const std::string& p);

}  // namespace netcatch
