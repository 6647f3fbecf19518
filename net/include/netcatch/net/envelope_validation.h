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
//   tof_refit_by_time  the same per bin of the crossing time (a time-dependent fraction).
// Rates are fractions of the scored draws: false fire = envelope fires, truth not captured;
// missed opportunity = envelope holds, truth captured; accuracy = 1 - the two.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "netcatch/core/config.h"
#include "netcatch/net/capture.h"
#include "netcatch/net/contact.h"
#include "netcatch/net/envelope_table.h"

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

  template <class V>
  void Visit(V& v) {
    v("table", table, Field{"-", "envelope table (data folder or path)"});
    v("draws", draws, Field{"-", "number of target states"}.AtLeast(1));
    v("jobs", jobs, Field{"-", "worker threads (0 = all cores)"}.AtLeast(0));
    v("box_min", box_min, Field{"m", "draw box lower corner, shooter frame"});
    v("box_max", box_max, Field{"m", "draw box upper corner, shooter frame"});
    v("max_speed", max_speed, Field{"m/s", "target speed bound"}.NonNegative());
    v("window", window, Field{"s", "flight simulated per truth shot"}.Positive());
    v("calibration_fraction", calibration_fraction, Field{"-", "draws used to fit the calibrated variant"}.Range(0.05, 0.95));
    v("output_rate_hz", output_rate_hz, Field{"Hz", "sampling of the truth shots"}.Positive());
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

struct ValidationDraw {
  LaunchConditions conditions;
  Eigen::Vector3d p_S = Eigen::Vector3d::Zero(), v_S = Eigen::Vector3d::Zero();  // m, m/s
  double yaw = 0;                     // rad, target heading
  CaptureVerdict::Outcome truth = CaptureVerdict::Outcome::kMissed;
  double first_contact_time = -1;
  bool fire_static = false;
  std::vector<double> tof;            // crossing time per candidate capture fraction (< 0: hold)
  double tof_table = -1;              // crossing time with the table's capture fraction
  bool calibration = false;           // in the training part
  std::string status;                 // truth shot status ("complete", ...)
};

struct VariantScore {
  std::string name;
  int n = 0, tp = 0, fp = 0, fn = 0, tn = 0;
  double capture_fraction = 1;  // tof variants
  double accuracy() const { return n ? double(tp + tn) / n : 0; }
  double false_fire_rate() const { return n ? double(fp) / n : 0; }
  double missed_opportunity_rate() const { return n ? double(fn) / n : 0; }
  nlohmann::json ToJson() const;
};

struct ValidationResult {
  std::vector<ValidationDraw> draws;
  std::vector<double> fractions;      // candidate capture fractions
  std::vector<std::pair<double, double>> fraction_by_time;  // (bin centre s, fitted fraction)
  std::vector<VariantScore> variants; // static, tof_corners, tof, tof_refit
  int truth_captured = 0, truth_grazed = 0, truth_missed = 0, failed = 0;
  double wall_seconds = 0;
  nlohmann::json Summary() const;     // what summary.json holds
};

/// Runs the validation (truth shots in `jobs` threads). progress(done, total).
ValidationResult ValidateEnvelope(const ValidationConfig& cfg, const EnvelopeTable& table,
                                  const std::function<void(int, int)>& progress = {});

/// Resolves a data-folder-relative path (absolute or existing paths as given).
std::string ResolveDataPath(const std::string& p);

}  // namespace netcatch
