// netcatch/net/calibrate.h — calibration of the launch to a measured shot (issue 9, deliverable 5;
// `netcatch net calibrate MEASURED.yaml [CONFIG]`).
//
// What is measured. A net-gun designer films a shot and reads off, from the launch (t = 0, the
// net leaving the muzzle):
//   time_to_max_opening      s    when the mouth is widest (opening.h: the mouth area, the polygon
//                                 of the edge knots projected on the plane normal to the net's
//                                 mean velocity)
//   distance_to_max_opening  m    how far the mouth is from the muzzle along the gun axis then:
//                                 the centroid of the edge knots (the rim of opening.h's pocket
//                                 definition), what a film of the net shows. Not stats.json's
//                                 axial_distance_at_max_m, the centre of mass, three quarters of
//                                 which is the corner weights (and a point no film shows). Both
//                                 see the knot speed about equally: measured on the default net,
//                                 0.061 m (mouth) and 0.054 m (centre of mass) per m/s
//   max_mouth_area           m^2  the widest mouth
//   corner_separation        m    optional, at the times corner_separation_times (s): the mean of
//                                 the two diagonals between opposite corner masses (opening.h
//                                 corner_diagonal), as a film of the corner weights shows it
//   centre_distance          m    optional, at the times centre_distance_times (s): how far the
//                                 netting's centre (its middle knot, a marker a film can follow;
//                                 the mean of the four middle knots of an even grid, CentreKnots)
//                                 is from the muzzle along the gun axis. The knot speed is what
//                                 moves it: ~t metres per m/s at time t (0.1-0.2 m per m/s while
//                                 the net opens), against 0.06 m per m/s for the mouth's distance
//                                 at the widest mouth, the only other figure that sees it well
// each with the 1-sigma error the user states (sigma section). The MEASURED.yaml format is the
// MeasuredShot schema below (README "Calibrating the launch to a measured shot").
//
// The model of each figure. One full net shot of the config (the same SimulateNet, launch model
// and integrator as `netcatch net`) and its OpeningHistory (opening.h, the metrics of opening.csv).
// The widest sample k of the mouth area is refined by the parabola through samples k-1, k, k+1
// (uniform output spacing dt): offset delta = (a[k-1] - a[k+1]) / (2 (a[k-1] - 2 a[k] + a[k+1]))
// in [-1/2, 1/2], time t[k] + delta dt, area a[k] - (a[k-1] - a[k+1]) delta / 4, and the
// mouth's distance (MouthDistance) by the quadratic through the same three samples at delta.
// Without this the time and distance would be steps of dt (1 ms, 2 cm at 20 m/s) in the
// parameters and a difference Jacobian would be zero or huge. The corner separation at a measured time is interpolated
// linearly between the two output samples around it (fixed weights: smooth in the parameters),
// and so is the centre's distance.
// The shot runs max(2 time_to_max_opening, last corner or centre time) + 0.05 s (the widest mouth must be
// inside it; the shot's own `duration` is kept for the calibrated file).
//
// The model's jitter. The net's flight is sensitive to its launch: threads snapping taut amplify
// any change (README "Integrators and performance": after opening the motion is chaotic), and
// already at the widest mouth a 0.01-deg change of the spread moves the time of the widest mouth
// by up to 1.5 ms, its area by 0.03 m^2 (1 %) and a corner diagonal by 5 mm, at random, on a trend
// of 7 ms and 6 cm per degree (drag-free default net). A measured shot is one such draw. So each
// model figure is the mean of an ensemble of 4 shots at parameters 0.01 scales apart (symmetric
// about the parameters), the standard deviation of one shot (the jitter) is measured with 8 shots
// at the start (it weights the fit) and again at the optimum (for the uncertainties), and each
// residual is r_i = (model_i - measured_i) / sqrt(sigma_i^2 + jitter_i^2 (1 + 1/4)): the stated
// measurement error, the measured shot's own draw, and the ensemble mean's.
//
// The fit. Free parameters (fit.free, any of launch.spread_angle_deg, launch.corner_speed,
// launch.speed, net.drag_coefficient) minimise sum_i r_i^2 by Levenberg-Marquardt: Eigen's
// unsupported LevenbergMarquardt module, a C++ port of MINPACK's lmder (More, Garbow, Hillstrom
// 1980; the algorithm scipy.optimize.leastsq wraps), given a Jacobian by central differences of
// whole-shot ensembles: derivative-free, no derivative of the model is needed or available (a
// 10,000-step explicit integration with threads switching between slack and taut). Why this
// library: it is already a dependency (Eigen 3.4, STACK.md), keeps the subcommand one C++ program
// without Python, and MINPACK's trust-region LM is the reference implementation of small dense
// nonlinear least squares. scipy is not installed here; a model-based DFO solver (DFO-LS, BOBYQA)
// would save shots but is not on the machine.
// Each parameter is fitted in units of its scale s (1 deg; 5 % of a speed, at least 0.5 m/s; 10 %
// of the drag coefficient, at least 0.1 for drag_model air and 1e-5 N s^2/m^2 for paper); the
// difference step is +-0.5 s, wide enough that the jitter does not dominate the quotient (the
// trend over 1 deg is ~5x the jitter of a 4-shot mean). Bounds (spread in [0, 89.9] deg, speeds
// and drag >= 0) are enforced by evaluating at the clamped value; a parameter that ends on its
// bound is reported as such.
//
// Uncertainties. J is the Jacobian of the r_i at the optimum (central differences as above). With
// Gaussian errors of those sigmas the parameters' covariance is C = (J^T J)^-1 (the linearised
// least-squares estimate). With m figures and n free parameters, chi^2 = |r|^2 and, when m > n,
// C * chi^2 / (m - n) is the covariance scaled by the residual variance (scipy's curve_fit
// default); both are reported, the first is the one to quote (the second shrinks when the fit is
// better than the sigmas say). A column-normalised J^T J whose reciprocal condition number is
// below 1e-10 means the measurement does not determine the free parameters: uncertainties
// infinite, the fit "not identified". A chi^2 above dof + 4 sqrt(2 dof) (4 standard deviations
// of the chi^2 distribution) means the model at its best does not reproduce the measurement
// within its sigmas ("inconsistent": another net, a parameter held fixed that is not). Measured (README): with the figures of a film (time 1 ms,
// distance 2 cm, area 0.02 m^2, 8 corner readings 1 cm) the spread is determined to ~0.3 deg and
// the corner speed to ~1 %, but the knot speed only to ~2-3 % when all three are free (the
// figures see it mainly through the mouth's distance); with the netting centre's distance read at
// the same 8 times (1 cm) the knot speed is determined to a fraction of a percent too.
#pragma once

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "netcatch/core/config.h"
#include "netcatch/net/net_config.h"
#include "netcatch/net/net_shot.h"

namespace netcatch {

/// The launch parameters `net calibrate` can fit (fit.free), as config keys.
inline const std::vector<std::string>& CalibrationParameterKeys() {
  static const std::vector<std::string> k{"launch.spread_angle_deg", "launch.corner_speed", "launch.speed",
                                          "net.drag_coefficient"};
  return k;
}

/// MEASURED.yaml (README "Calibrating the launch to a measured shot"). Every key is required
/// except the corner separation and centre distance pairs and fit.max_shots; a missing one is a ConfigError naming it.
struct MeasuredShot {
  static constexpr double kMissing = std::numeric_limits<double>::quiet_NaN();
  struct Measured {
    double time_to_max_opening = kMissing;      // s, from the launch
    double distance_to_max_opening = kMissing;  // m, net centre along the gun axis
    double max_mouth_area = kMissing;           // m^2
    std::vector<double> corner_separation_times;  // s, increasing
    std::vector<double> corner_separation;        // m, one per time
    std::vector<double> centre_distance_times;    // s, increasing
    std::vector<double> centre_distance;          // m, one per time
    template <class V>
    void Visit(V& v) {
      v("time_to_max_opening", time_to_max_opening, Field{"s", "time from the launch to the widest mouth"}.Positive());
      v("distance_to_max_opening", distance_to_max_opening,
        Field{"m", "distance of the mouth (edge centroid) from the muzzle along the gun axis at the widest mouth"}.Positive());
      v("max_mouth_area", max_mouth_area,
        Field{"m^2", "widest mouth area, projected on the plane normal to the flight"}.Positive());
      v("corner_separation_times", corner_separation_times,
        Field{"s", "times of the corner-separation readings (optional)"}.Positive());
      v("corner_separation", corner_separation,
        Field{"m", "mean distance between opposite corner masses at those times (optional)"}.Positive());
      v("centre_distance_times", centre_distance_times,
        Field{"s", "times of the netting-centre readings (optional)"}.Positive());
      v("centre_distance", centre_distance,
        Field{"m", "distance of the netting's middle knot from the muzzle along the gun axis at those times (optional)"}
            .Positive());
    }
  };
  struct Sigma {
    double time_to_max_opening = kMissing;      // s
    double distance_to_max_opening = kMissing;  // m
    double max_mouth_area = kMissing;           // m^2
    double corner_separation = 0;               // m, each reading (required, > 0, with readings; 0 = not given)
    double centre_distance = 0;                 // m, each reading (required, > 0, with readings; 0 = not given)
    template <class V>
    void Visit(V& v) {
      v("time_to_max_opening", time_to_max_opening, Field{"s", "1-sigma error of the time"}.Positive());
      v("distance_to_max_opening", distance_to_max_opening, Field{"m", "1-sigma error of the distance"}.Positive());
      v("max_mouth_area", max_mouth_area, Field{"m^2", "1-sigma error of the area"}.Positive());
      v("corner_separation", corner_separation,
        Field{"m", "1-sigma error of each corner-separation reading (> 0 with readings)"}.NonNegative());
      v("centre_distance", centre_distance,
        Field{"m", "1-sigma error of each netting-centre reading (> 0 with readings)"}.NonNegative());
    }
  };
  struct Fit {
    std::vector<std::string> free;  // keys of CalibrationParameterKeys()
    int max_shots = 400;            // net shots the fit may run (each ~0.02-0.1 s)
    template <class V>
    void Visit(V& v) {
      v("free", free, Field{"-", "launch parameters to fit"}.OneOf(CalibrationParameterKeys()));
      v("max_shots", max_shots, Field{"-", "most net shots the fit may run"}.AtLeast(1));
    }
  };
  Measured measured;
  Sigma sigma;
  Fit fit;

  template <class V>
  void Visit(V& v) {
    v.Section("measured", measured);
    v.Section("sigma", sigma);
    v.Section("fit", fit);
  }
  /// Missing keys, list lengths and order, free-parameter list; throws ConfigError naming the key.
  void Validate() const;
  /// Number of measured figures (3 + corner readings + centre readings).
  int num_values() const {
    return 3 + static_cast<int>(measured.corner_separation.size() + measured.centre_distance.size());
  }
};

/// Checks the measurement against the net it is to calibrate (a mouth wider than the net, corners
/// farther apart than its stretched diagonal, a free parameter the config's models do not use, more
/// free parameters than measured figures); throws ConfigError naming the MEASURED.yaml key.
void CheckMeasurementAgainstNet(const MeasuredShot& m, const NetShotConfig& cfg);

/// The model's figures of one shot (see the header comment).
struct ShotObservables {
  double time_to_max_opening = 0;      // s
  double distance_to_max_opening = 0;  // m
  double max_mouth_area = 0;           // m^2
  std::vector<double> corner_separation;  // m, at the requested times
  std::vector<double> centre_distance;    // m, at the requested times
  bool peak_inside = false;  // the widest sample was neither the first nor the last
  bool ok = false;           // the shot completed (RunStatus ok)
  std::string status;        // RunStatus name
};

/// The figures of a recorded shot (uniform output times; separation_times and centre_times within them).
ShotObservables ObserveTrajectory(const NetModel& model, const NetTrajectory& traj, const LaunchParams& launch,
                                  const std::vector<double>& separation_times,
                                  const std::vector<double>& centre_times = {});

/// Runs the shot `cfg` (its duration as given) and measures it; the times in [0, duration].
ShotObservables ObserveShot(const NetShotConfig& cfg, const std::vector<double>& separation_times,
                            const std::vector<double>& centre_times = {});

/// The distance from the muzzle along the gun axis (m) of the centroid of the knots `knots` in
/// positions r, projected on launch.direction from muzzle_position: the mouth's distance with the
/// edge knots (opening.h EdgeLoop), the netting centre's with CentreKnots.
double MouthDistance(const std::vector<int>& knots, const double* r, const LaunchParams& launch);

/// The netting's middle knot (odd grids), or the four middle knots (even grids; their centroid).
std::vector<int> CentreKnots(const NetModel& m);

/// The shot length the fit uses for a measurement (header comment).
double CalibrationDuration(const MeasuredShot& m);

struct CalibratedParameter {
  std::string key, unit;
  double start = 0, value = 0;
  double sigma = 0;         // from the stated measurement sigmas (inf: not determined)
  double sigma_scaled = 0;  // scaled by chi^2 / (m - n) (NaN when m == n)
  bool at_bound = false;
};

struct CalibrationResidual {
  std::string name, unit;
  double measured = 0, sigma = 0;  // as stated in MEASURED.yaml
  double jitter = 0;               // the model's own scatter of this figure (one shot) at the fit
  double start = 0, fitted = 0;    // model (ensemble means) at the start and at the fit
  double shot = 0;                 // the one shot at the fitted values (the calibrated file's)
  int ensemble = 1;                // shots per model value (calibrate.cc kEnsemble)
  double total_sigma() const { return std::sqrt(sigma * sigma + jitter * jitter * (1.0 + 1.0 / ensemble)); }
  double normalised() const { return (fitted - measured) / total_sigma(); }
};

struct CalibrationResult {
  NetShotConfig config;  // CONFIG with the fitted values (its own duration)
  std::vector<CalibratedParameter> params;
  std::vector<CalibrationResidual> residuals;
  Eigen::MatrixXd covariance;   // n x n, parameter units, from the stated sigmas
  Eigen::MatrixXd correlation;  // n x n
  double chi2_start = 0, chi2 = 0;
  int dof = 0;          // m - n
  int shots = 0;        // net shots run (fit + final Jacobian)
  int iterations = 0;   // LM iterations
  std::string stop;     // why the LM stopped (MINPACK's reason)
  bool converged = false;
  bool identified = true;   // J^T J well conditioned
  bool consistent = true;   // chi^2 <= dof + 4 sqrt(2 max(dof, 1)): the model reproduces the measurement
  double rcond = 0;         // reciprocal condition number of J^T J (scaled parameters)
  double seconds = 0;       // wall time of all shots
  nlohmann::json ToJson() const;
};

/// Called after every model evaluation with the number of shots run so far and its chi^2.
using CalibrationProgress = std::function<void(int shots, double chi2)>;

/// Fits the free parameters of `start` to `m` (CheckMeasurementAgainstNet first). Throws
/// ConfigError for a measurement the net cannot produce or a starting shot that fails.
CalibrationResult CalibrateLaunch(const NetShotConfig& start, const MeasuredShot& m,
                                  const CalibrationProgress& progress = {});

/// The calibrated net file: the whole config as commented YAML (every key, its unit and meaning;
/// the fitted keys marked "fitted: value +- sigma unit (start ...)"), loadable by `netcatch net`.
std::string CalibratedConfigYaml(const CalibrationResult& r, const std::string& measured_path);

}  // namespace netcatch
