// Calibration of the launch to a measured shot. See calibrate.h for the model, the method and the
// uncertainties.
#include "netcatch/net/calibrate.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <deque>
#include <set>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <unsupported/Eigen/LevenbergMarquardt>

#include "netcatch/net/net_shot.h"
#include "netcatch/net/opening.h"

namespace netcatch {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNoFigure = std::numeric_limits<double>::quiet_NaN();
// The half-step of the central-difference Jacobian, in units of each parameter's scale (calibrate.h).
constexpr double kJacobianStep = 0.5;
// The model of a figure is the mean of an ensemble of kEnsemble shots at offsets spaced by
// kEnsembleOffset scales around the parameters (symmetric: the trend cancels); the jitter is
// measured with kJitterShots shots (calibrate.h).
constexpr double kEnsembleOffset = 0.01;
constexpr int kEnsemble = 4;
constexpr int kJitterShots = 8;
// A shot that fails (non-finite state, integrator failure) counts as this far off in every figure
// (normalised): the trust region then shrinks away from it.
constexpr double kFailedResidual = 1e3;
// A mouth can exceed the nominal area only by the threads' stretch; corners can separate only by
// the stretched diagonal of grid + corner threads (CheckMeasurementAgainstNet). Nylon's elastic
// strain in flight is far below 5 % (E = 2.5 GPa: 5 % would be 125 MPa on the thread).
constexpr double kStretchAllowance = 1.05;

[[noreturn]] void Missing(const std::string& key, const std::string& what) {
  throw ConfigError(key, "(missing)", "is required: " + what);
}

double& ParamRef(NetShotConfig& c, const std::string& key) {
  if (key == "launch.spread_angle_deg") return c.launch.spread_angle_deg;
  if (key == "launch.corner_speed") return c.launch.corner_speed;
  if (key == "launch.speed") return c.launch.speed;
  return c.net.drag_coefficient;  // "net.drag_coefficient" (MeasuredShot::Validate checked the names)
}

std::string ParamUnit(const std::string& key, const NetShotConfig& c) {
  if (key == "launch.spread_angle_deg") return "deg";
  if (key == "net.drag_coefficient") return c.net.drag_model == "paper" ? "N s^2/m^2" : "-";
  return "m/s";
}

// The parameter's scale s (calibrate.h) and bounds.
double ParamScale(const std::string& key, double start, const NetShotConfig& c) {
  if (key == "launch.spread_angle_deg") return 1.0;
  if (key == "net.drag_coefficient")
    return std::max(0.1 * std::abs(start), c.net.drag_model == "paper" ? 1e-5 : 0.1);
  return std::max(0.05 * std::abs(start), 0.5);
}
double ParamLo(const std::string&) { return 0.0; }
// 89.9 deg: the Range of launch.spread_angle_deg in net_config.h, so a fitted value always loads.
double ParamHi(const std::string& key) { return key == "launch.spread_angle_deg" ? 89.9 : kInf; }

// The widest sample refined by a parabola (calibrate.h): its index k and the offset delta (in
// samples) of the vertex; the area there. inside = false: no refinement (k at an end).
struct Peak {
  std::size_t k = 0;
  double delta = 0, t = 0, area = 0;
  bool inside = false;
};
Peak RefinedPeak(const std::vector<OpeningSample>& h) {
  Peak p;
  if (h.empty()) return p;
  std::size_t k = 0;
  for (std::size_t i = 1; i < h.size(); ++i)
    if (h[i].mouth_area > h[k].mouth_area) k = i;
  p.k = k;
  p.t = h[k].t;
  p.area = h[k].mouth_area;
  if (k == 0 || k + 1 >= h.size()) return p;
  const double dt = h[k].t - h[k - 1].t;
  if (std::abs((h[k + 1].t - h[k].t) - dt) > 1e-9 * dt) return p;  // the off-grid last sample
  p.inside = true;
  const double am = h[k - 1].mouth_area, a0 = h[k].mouth_area, ap = h[k + 1].mouth_area;
  const double curv = am - 2 * a0 + ap;  // <= 0 at a maximum
  if (!(curv < 0)) return p;
  p.delta = std::clamp(0.5 * (am - ap) / curv, -0.5, 0.5);
  p.t = h[k].t + p.delta * dt;
  p.area = a0 - 0.25 * (am - ap) * p.delta;
  return p;
}

// The quadratic through (-1, xm), (0, x0), (1, xp) at delta.
double Quadratic(double xm, double x0, double xp, double delta) {
  return x0 + 0.5 * delta * (xp - xm) + 0.5 * delta * delta * (xp - 2 * x0 + xm);
}

// x(t) linearly between the two samples of the increasing times ts around t (held at the ends):
// fixed weights, so the figure is smooth in the parameters.
template <class F>
double InterpolateAt(const std::vector<double>& ts, const F& x, double t) {
  const auto it = std::upper_bound(ts.begin(), ts.end(), t);
  if (it == ts.begin()) return x(0);
  if (it == ts.end()) return x(ts.size() - 1);
  const std::size_t b = static_cast<std::size_t>(it - ts.begin());
  const double w = (t - ts[b - 1]) / (ts[b] - ts[b - 1]);
  return (1 - w) * x(b - 1) + w * x(b);
}

double Interpolate(const std::vector<OpeningSample>& h, double t) {
  auto it = std::upper_bound(h.begin(), h.end(), t, [](double x, const OpeningSample& s) { return x < s.t; });
  if (it == h.begin()) return h.front().corner_diagonal;
  if (it == h.end()) return h.back().corner_diagonal;
  const OpeningSample& b = *it;
  const OpeningSample& a = *(it - 1);
  const double w = (t - a.t) / (b.t - a.t);
  return (1 - w) * a.corner_diagonal + w * b.corner_diagonal;
}

const char* StopReason(Eigen::LevenbergMarquardtSpace::Status s) {
  using namespace Eigen::LevenbergMarquardtSpace;
  switch (s) {
    case RelativeReductionTooSmall: return "converged: relative reduction of chi^2 below ftol";
    case RelativeErrorTooSmall: return "converged: relative change of the parameters below xtol";
    case RelativeErrorAndReductionTooSmall: return "converged: chi^2 reduction and parameter change below tolerance";
    case CosinusTooSmall: return "converged: residuals orthogonal to the Jacobian (gtol)";
    case TooManyFunctionEvaluation: return "stopped: too many shots";
    case FtolTooSmall: return "stopped: ftol too small, no further reduction possible";
    case XtolTooSmall: return "stopped: xtol too small, no further improvement possible";
    case GtolTooSmall: return "stopped: gtol too small";
    case UserAsked: return "stopped: fit.max_shots reached";
    case ImproperInputParameters: return "not started: improper input";
    default: return "unknown";
  }
}

bool Converged(Eigen::LevenbergMarquardtSpace::Status s) {
  using namespace Eigen::LevenbergMarquardtSpace;
  return s == RelativeReductionTooSmall || s == RelativeErrorTooSmall || s == RelativeErrorAndReductionTooSmall ||
         s == CosinusTooSmall;
}

// Normalised residuals of the fit, in the fit variables z (parameter = clamp(z * scale)).
class Problem {
 public:
  Problem(const NetShotConfig& base, const MeasuredShot& m, const CalibrationProgress& progress_fn)
      : progress(progress_fn), base_(base), m_(m) {
    const auto& ms = m.measured;
    y_ = {ms.time_to_max_opening, ms.distance_to_max_opening, ms.max_mouth_area};
    sig_meas_ = {m.sigma.time_to_max_opening, m.sigma.distance_to_max_opening, m.sigma.max_mouth_area};
    for (double s : ms.corner_separation) {
      y_.push_back(s);
      sig_meas_.push_back(m.sigma.corner_separation);
    }
    for (double d : ms.centre_distance) {
      y_.push_back(d);
      sig_meas_.push_back(m.sigma.centre_distance);
    }
    jitter_.assign(y_.size(), 0.0);
    sig_ = sig_meas_;
    for (const auto& key : m.fit.free) {
      start_.push_back(ParamRef(base_, key));
      scale_.push_back(ParamScale(key, start_.back(), base_));
    }
  }
  int n() const { return static_cast<int>(scale_.size()); }
  int values() const { return static_cast<int>(y_.size()); }
  double scale(int i) const { return scale_[i]; }
  Eigen::VectorXd StartZ() const {
    Eigen::VectorXd z(n());
    for (int i = 0; i < n(); ++i) z[i] = start_[i] / scale_[i];
    return z;
  }
  double Param(const Eigen::VectorXd& z, int i) const {
    const auto& key = m_.fit.free[i];
    return std::clamp(z[i] * scale_[i], ParamLo(key), ParamHi(key));
  }
  NetShotConfig ConfigAt(const Eigen::VectorXd& z) const {
    NetShotConfig c = base_;
    for (int i = 0; i < n(); ++i) ParamRef(c, m_.fit.free[i]) = Param(z, i);
    return c;
  }
  /// The model's figures at z (raw, not normalised), cached by z.
  const ShotObservables& Observe(const Eigen::VectorXd& z) {
    for (const auto& [zc, o] : cache_)
      if (zc == z) return o;
    const auto t0 = std::chrono::steady_clock::now();
    ShotObservables o = ObserveShot(ConfigAt(z), m_.measured.corner_separation_times, m_.measured.centre_distance_times);
    seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ++shots_;
    cache_.emplace_back(z, std::move(o));
    return cache_.back().second;
  }
  /// The mean and standard deviation of each figure over `count` shots around z (the ensemble).
  struct Ensemble {
    bool ok = false, peak_inside = true;
    std::string status;
    Eigen::VectorXd mean, sd;
  };
  Ensemble Figures(const Eigen::VectorXd& z, int count) {
    Ensemble e;
    std::vector<Eigen::VectorXd> f;
    for (int k = 0; k < count; ++k) {
      Eigen::VectorXd zk = z;
      for (int i = 0; i < n(); ++i) zk[i] += kEnsembleOffset * (k - 0.5 * (count - 1)) * (i % 2 ? -1 : 1);
      const ShotObservables& o = Observe(zk);
      if (!o.ok) {
        e.status = o.status;
        return e;
      }
      e.peak_inside = e.peak_inside && o.peak_inside;
      f.push_back(FiguresOf(o));
    }
    e.ok = true;
    e.status = "complete";
    e.mean = Eigen::VectorXd::Zero(values());
    e.sd = Eigen::VectorXd::Zero(values());
    for (const auto& x : f) e.mean += x / count;
    if (count > 1)
      for (const auto& x : f) e.sd += (x - e.mean).cwiseAbs2() / (count - 1);
    e.sd = e.sd.cwiseSqrt();
    return e;
  }
  Ensemble Model(const Eigen::VectorXd& z) { return Figures(z, kEnsemble); }
  /// One shot's figures in the order of the measurement.
  Eigen::VectorXd FiguresOf(const ShotObservables& o) const {
    Eigen::VectorXd x(values());
    x[0] = o.time_to_max_opening;
    x[1] = o.distance_to_max_opening;
    x[2] = o.max_mouth_area;
    const std::size_t nc = o.corner_separation.size();
    for (std::size_t j = 0; j < nc; ++j) x[3 + j] = o.corner_separation[j];
    for (std::size_t j = 0; j < o.centre_distance.size(); ++j) x[3 + nc + j] = o.centre_distance[j];
    return x;
  }
  /// (model - measured) / sigma, sigma = sqrt(stated^2 + jitter^2 (1 + 1/kEnsemble)): the
  /// measurement is one shot, the model a mean of kEnsemble.
  Eigen::VectorXd Residuals(const Ensemble& e) const {
    if (!e.ok) return Eigen::VectorXd::Constant(values(), kFailedResidual);
    Eigen::VectorXd r(values());
    for (int i = 0; i < values(); ++i) r[i] = (e.mean[i] - y_[i]) / sig_[i];
    return r;
  }
  /// The model's own scatter of each figure (calibrate.h) from kJitterShots shots around z; it
  /// joins the stated sigmas.
  void EstimateJitter(const Eigen::VectorXd& z) {
    const Ensemble e = Figures(z, kJitterShots);
    if (!e.ok) return;
    for (int i = 0; i < values(); ++i) {
      jitter_[i] = e.sd[i];
      sig_[i] = std::sqrt(sig_meas_[i] * sig_meas_[i] + jitter_[i] * jitter_[i] * (1.0 + 1.0 / kEnsemble));
    }
  }
  double total_sigma(int i) const { return sig_[i]; }
  bool Budget() const { return shots_ + kEnsemble <= m_.fit.max_shots; }
  CalibrationProgress progress;  // after each model evaluation: shots so far, chi^2
  int shots() const { return shots_; }
  double seconds() const { return seconds_; }
  const std::vector<double>& y() const { return y_; }
  const std::vector<double>& sigma_measured() const { return sig_meas_; }
  const std::vector<double>& jitter() const { return jitter_; }

  /// Jacobian of the normalised residuals in z by central differences of step kJacobianStep
  /// (a quarter-to-half scale: wide enough to average over the model's jitter). False when the
  /// shot budget ran out first (unless `force`).
  bool Jacobian(const Eigen::VectorXd& z, Eigen::MatrixXd& J, bool force) {
    for (int j = 0; j < n(); ++j) {
      if (!force && shots_ + 2 * kEnsemble > m_.fit.max_shots) return false;
      Eigen::VectorXd zp = z, zm = z;
      zp[j] += kJacobianStep;
      zm[j] -= kJacobianStep;
      // Both sides inside the bounds: a clamped side would halve the slope.
      const std::string& key = m_.fit.free[j];
      const double hi = ParamHi(key) / scale_[j], lo = ParamLo(key) / scale_[j];
      if (zp[j] > hi) { zp[j] = hi; zm[j] = hi - 2 * kJacobianStep; }
      if (zm[j] < lo) { zm[j] = lo; zp[j] = lo + 2 * kJacobianStep; }
      J.col(j) = (Residuals(Model(zp)) - Residuals(Model(zm))) / (zp[j] - zm[j]);
    }
    return true;
  }

 private:
  NetShotConfig base_;
  const MeasuredShot& m_;
  std::vector<double> y_, sig_meas_, jitter_, sig_, start_, scale_;
  std::deque<std::pair<Eigen::VectorXd, ShotObservables>> cache_;  // deque: references stay valid
  int shots_ = 0;
  double seconds_ = 0;
};

struct LmFunctor : Eigen::DenseFunctor<double> {
  LmFunctor(Problem& p) : Eigen::DenseFunctor<double>(p.n(), p.values()), p_(p) {}
  int operator()(const Eigen::VectorXd& z, Eigen::VectorXd& f) const {
    if (!p_.Budget()) return -1;
    f = p_.Residuals(p_.Model(z));
    if (p_.progress) p_.progress(p_.shots(), f.squaredNorm());
    return 0;
  }
  int df(const Eigen::VectorXd& z, Eigen::MatrixXd& J) const { return p_.Jacobian(z, J, false) ? 0 : -1; }
  Problem& p_;
};

// An optional series of readings `name` at the times `name`_times with one sigma (MEASURED.yaml):
// one value per time, the times increasing, the sigma given (> 0) with readings.
void CheckTimedReadings(const std::string& name, const char* what, const char* kind, const std::vector<double>& times,
                        const std::vector<double>& values, double sigma) {
  if (values.size() != times.size())
    throw ConfigError("measured." + name, FormatValue(values),
                      "has " + std::to_string(values.size()) + " readings but measured." + name + "_times has " +
                          std::to_string(times.size()) + " times: give one " + what + " (m) per time (s)");
  for (std::size_t i = 1; i < times.size(); ++i)
    if (!(times[i] > times[i - 1]))
      throw ConfigError("measured." + name + "_times", FormatValue(times), "must increase strictly (s from the launch)");
  if (!values.empty() && !(sigma > 0))
    throw ConfigError("sigma." + name, sigma == 0 ? "(missing)" : FormatValue(sigma),
                      std::string("is required with ") + kind + " readings: the 1-sigma error of each reading, m, > 0");
}

}  // namespace

void MeasuredShot::Validate() const {
  const auto& ms = measured;
  if (std::isnan(ms.time_to_max_opening)) Missing("measured.time_to_max_opening", "the time from the launch to the widest mouth, s, > 0");
  if (std::isnan(ms.distance_to_max_opening))
    Missing("measured.distance_to_max_opening", "the distance along the gun axis to the widest mouth, m, > 0");
  if (std::isnan(ms.max_mouth_area)) Missing("measured.max_mouth_area", "the widest mouth area, m^2, > 0");
  if (std::isnan(sigma.time_to_max_opening)) Missing("sigma.time_to_max_opening", "its 1-sigma error, s, > 0");
  if (std::isnan(sigma.distance_to_max_opening)) Missing("sigma.distance_to_max_opening", "its 1-sigma error, m, > 0");
  if (std::isnan(sigma.max_mouth_area)) Missing("sigma.max_mouth_area", "its 1-sigma error, m^2, > 0");
  CheckTimedReadings("corner_separation", "separation", "corner", ms.corner_separation_times, ms.corner_separation,
                     sigma.corner_separation);
  CheckTimedReadings("centre_distance", "distance", "centre", ms.centre_distance_times, ms.centre_distance,
                     sigma.centre_distance);
  std::string choices;
  for (const auto& k : CalibrationParameterKeys()) choices += (choices.empty() ? "" : ", ") + k;
  if (fit.free.empty())
    throw ConfigError("fit.free", "[]", "must list the launch parameters to fit, among " + choices);
  std::set<std::string> seen;
  for (const auto& k : fit.free)
    if (!seen.insert(k).second) throw ConfigError("fit.free", FormatValue(fit.free), "lists " + k + " twice");
  if (static_cast<int>(fit.free.size()) > num_values())
    throw ConfigError("fit.free", FormatValue(fit.free),
                      "has " + std::to_string(fit.free.size()) + " free parameters but the measurement gives only " +
                          std::to_string(num_values()) +
                          " figures: free at most that many, or add corner_separation or centre_distance readings");
}

void CheckMeasurementAgainstNet(const MeasuredShot& m, const NetShotConfig& cfg) {
  const double side = cfg.net.side_length;
  const double nominal = side * side;
  char buf[320];
  if (m.measured.max_mouth_area > kStretchAllowance * nominal) {
    std::snprintf(buf, sizeof buf,
                  "m^2 is wider than the net can open: its nominal area is net.side_length^2 = %.4g m^2 and a "
                  "mouth exceeds it only by the threads' stretch (at most %.0f %% allowed)",
                  nominal, 100 * (kStretchAllowance - 1));
    throw ConfigError("measured.max_mouth_area", FormatValue(m.measured.max_mouth_area), buf);
  }
  const double diag = std::sqrt(2.0) * side + 2 * cfg.net.corner_thread_length;
  for (std::size_t i = 0; i < m.measured.corner_separation.size(); ++i)
    if (m.measured.corner_separation[i] > kStretchAllowance * diag) {
      std::snprintf(buf, sizeof buf,
                    "m is farther apart than opposite corner masses can be: the net's diagonal plus both corner "
                    "threads is %.4g m (net.side_length %.4g m, net.corner_thread_length %.4g m), %.0f %% stretch "
                    "allowed",
                    diag, side, cfg.net.corner_thread_length, 100 * (kStretchAllowance - 1));
      throw ConfigError("measured.corner_separation[" + std::to_string(i) + "]",
                        FormatValue(m.measured.corner_separation[i]), buf);
    }
  for (const auto& k : m.fit.free) {
    if (k == "net.drag_coefficient" && cfg.net.drag_model == "none")
      throw ConfigError("fit.free", k,
                        "is not used by the config's net.drag_model none: use drag_model air or paper "
                        "(--set net.drag_model=air) or do not fit it");
    if (k == "launch.speed" && cfg.launch.model == "packed")
      throw ConfigError("fit.free", k, "is not used by launch.model packed (the knots start at rest): do not fit it");
  }
}

double MouthDistance(const std::vector<int>& knots, const double* r, const LaunchParams& launch) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int i : knots) c += Eigen::Vector3d(r[3 * i], r[3 * i + 1], r[3 * i + 2]);
  c /= static_cast<double>(knots.size());
  const Eigen::Vector3d axis = Eigen::Vector3d(launch.direction[0], launch.direction[1], launch.direction[2]).normalized();
  return (c - Eigen::Vector3d(launch.muzzle_position[0], launch.muzzle_position[1], launch.muzzle_position[2])).dot(axis);
}

std::vector<int> CentreKnots(const NetModel& m) {
  const int h = m.ns / 2;
  if (m.ns % 2) return {m.knot(h, h)};
  return {m.knot(h - 1, h - 1), m.knot(h - 1, h), m.knot(h, h - 1), m.knot(h, h)};
}

double CalibrationDuration(const MeasuredShot& m) {
  const auto& t = m.measured.corner_separation_times;
  const auto& tc = m.measured.centre_distance_times;
  return std::max({2 * m.measured.time_to_max_opening, t.empty() ? 0.0 : t.back(), tc.empty() ? 0.0 : tc.back()}) + 0.05;
}

ShotObservables ObserveTrajectory(const NetModel& model, const NetTrajectory& traj, const LaunchParams& launch,
                                  const std::vector<double>& separation_times, const std::vector<double>& centre_times) {
  ShotObservables o;
  o.ok = true;
  o.status = "complete";
  const std::vector<OpeningSample> h = OpeningHistory(model, traj, launch.direction);
  const Peak p = RefinedPeak(h);
  o.time_to_max_opening = p.t;
  const std::vector<int> edge = EdgeLoop(model);
  auto mouth = [&](std::size_t k) { return MouthDistance(edge, traj.at(k), launch); };
  o.distance_to_max_opening =
      p.inside ? Quadratic(mouth(p.k - 1), mouth(p.k), mouth(p.k + 1), p.delta) : mouth(p.k);
  o.max_mouth_area = p.area;
  o.peak_inside = p.inside;
  for (double t : separation_times) o.corner_separation.push_back(Interpolate(h, t));
  const std::vector<int> centre = CentreKnots(model);
  const auto centre_at = [&](std::size_t k) { return MouthDistance(centre, traj.at(k), launch); };
  for (double t : centre_times) o.centre_distance.push_back(InterpolateAt(traj.t, centre_at, t));
  return o;
}

ShotObservables ObserveShot(const NetShotConfig& cfg, const std::vector<double>& separation_times,
                            const std::vector<double>& centre_times) {
  const NetShotResult r = SimulateNet(cfg);
  if (!r.status.ok()) {
    ShotObservables o;
    o.status = r.status.name();
    return o;
  }
  return ObserveTrajectory(r.model, r.trajectory, cfg.launch, separation_times, centre_times);
}

CalibrationResult CalibrateLaunch(const NetShotConfig& start, const MeasuredShot& m,
                                  const CalibrationProgress& progress) {
  CheckMeasurementAgainstNet(m, start);
  NetShotConfig base = start;
  base.duration = CalibrationDuration(m);
  base.Validate();
  Problem prob(base, m, progress);
  const int n = prob.n(), M = prob.values();
  CalibrationResult res;
  res.dof = M - n;

  Eigen::VectorXd z0 = prob.StartZ();
  const ShotObservables first = prob.Observe(z0);
  if (!first.ok)
    throw ConfigError("(config)", first.status,
                      "the starting shot did not complete: the fit needs a config whose shot runs (try `netcatch net` on it)");
  // The model's jitter at the start weights the fit; at the optimum, the uncertainties.
  prob.EstimateJitter(z0);
  res.chi2_start = prob.Residuals(prob.Model(z0)).squaredNorm();

  LmFunctor f(prob);
  Eigen::LevenbergMarquardt<LmFunctor> lm(f);
  lm.setXtol(1e-3);
  lm.setFtol(1e-4);
  lm.setGtol(0);
  lm.setFactor(1.0);
  lm.setMaxfev(std::max(1, m.fit.max_shots));
  Eigen::VectorXd z = z0;
  const auto status = lm.minimize(z);  // z: the last accepted iterate
  res.iterations = static_cast<int>(lm.iterations());
  res.stop = StopReason(status);
  res.converged = Converged(status);
  const Eigen::VectorXd zb = z;

  // Uncertainties at the optimum: the jitter there, then a fresh central-difference Jacobian.
  prob.EstimateJitter(zb);
  Eigen::MatrixXd J(M, n);
  prob.Jacobian(zb, J, true);
  for (int j = 0; j < n; ++j) J.col(j) /= prob.scale(j);  // d r / d parameter
  const Eigen::MatrixXd JtJ = J.transpose() * J;
  const Eigen::VectorXd d = JtJ.diagonal().cwiseSqrt();
  Eigen::MatrixXd normed = JtJ;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) normed(i, j) = d[i] > 0 && d[j] > 0 ? JtJ(i, j) / (d[i] * d[j]) : 0.0;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(normed);
  const Eigen::VectorXd ev = es.eigenvalues();
  res.rcond = ev.maxCoeff() > 0 ? std::max(0.0, ev.minCoeff()) / ev.maxCoeff() : 0;
  res.identified = res.rcond > 1e-10 && d.minCoeff() > 0;
  if (res.identified) {
    // (J^T J)^-1 through the column-normalised matrix, which is far better conditioned.
    const Eigen::MatrixXd inv = normed.inverse();
    res.covariance.resize(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) res.covariance(i, j) = inv(i, j) / (d[i] * d[j]);
  } else {
    res.covariance = Eigen::MatrixXd::Constant(n, n, kInf);
  }
  res.correlation.resize(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      res.correlation(i, j) = res.identified ? res.covariance(i, j) / std::sqrt(res.covariance(i, i) * res.covariance(j, j)) : kNoFigure;

  const auto fo = prob.Model(zb), so = prob.Model(z0);
  const ShotObservables& shot = prob.Observe(zb);  // the one shot of the calibrated file
  res.chi2 = prob.Residuals(fo).squaredNorm();
  res.consistent = res.chi2 <= res.dof + 4 * std::sqrt(2.0 * std::max(res.dof, 1));
  const double var_scale = res.dof > 0 ? res.chi2 / res.dof : kNoFigure;
  res.config = start;
  for (int i = 0; i < n; ++i) {
    CalibratedParameter p;
    p.key = m.fit.free[i];
    p.unit = ParamUnit(p.key, start);
    p.start = ParamRef(res.config, p.key);
    p.value = prob.Param(zb, i);
    ParamRef(res.config, p.key) = p.value;
    p.sigma = std::sqrt(res.covariance(i, i));
    p.sigma_scaled = std::sqrt(res.covariance(i, i) * var_scale);
    p.at_bound = p.value <= ParamLo(p.key) || p.value >= ParamHi(p.key);
    res.params.push_back(p);
  }
  const std::vector<std::string> names = [&] {
    std::vector<std::string> v{"time_to_max_opening", "distance_to_max_opening", "max_mouth_area"};
    for (double t : m.measured.corner_separation_times) {
      char name[64];
      std::snprintf(name, sizeof name, "corner_separation@%gs", t);
      v.push_back(name);
    }
    for (double t : m.measured.centre_distance_times) {
      char name[64];
      std::snprintf(name, sizeof name, "centre_distance@%gs", t);
      v.push_back(name);
    }
    return v;
  }();
  const Eigen::VectorXd shot_figures = prob.FiguresOf(shot);
  for (int i = 0; i < M; ++i)
    res.residuals.push_back({names[i], i == 2 ? "m^2" : i == 0 ? "s" : "m", prob.y()[i], prob.sigma_measured()[i],
                             prob.jitter()[i], so.ok ? so.mean[i] : kNoFigure, fo.ok ? fo.mean[i] : kNoFigure,
                             shot.ok ? shot_figures[i] : kNoFigure, kEnsemble});
  if (!fo.peak_inside) res.stop += "; warning: the fitted shot's widest mouth is at the edge of the simulated window";
  res.shots = prob.shots();
  res.seconds = prob.seconds();
  return res;
}

nlohmann::json CalibrationResult::ToJson() const {
  auto num = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); };
  nlohmann::json ps = nlohmann::json::array(), rs = nlohmann::json::array();
  for (const auto& p : params)
    ps.push_back({{"key", p.key}, {"unit", p.unit}, {"start", p.start}, {"value", p.value}, {"sigma", num(p.sigma)},
                  {"sigma_scaled", num(p.sigma_scaled)}, {"at_bound", p.at_bound}});
  for (const auto& r : residuals)
    rs.push_back({{"name", r.name}, {"unit", r.unit}, {"measured", r.measured}, {"sigma", r.sigma},
                  {"model_jitter", r.jitter}, {"total_sigma", r.total_sigma()}, {"fitted_shot", num(r.shot)},
                  {"model_start", num(r.start)}, {"model_fit", num(r.fitted)}, {"normalised", num(r.normalised())}});
  nlohmann::json cov = nlohmann::json::array(), cor = nlohmann::json::array();
  for (int i = 0; i < covariance.rows(); ++i) {
    nlohmann::json a = nlohmann::json::array(), b = nlohmann::json::array();
    for (int j = 0; j < covariance.cols(); ++j) {
      a.push_back(num(covariance(i, j)));
      b.push_back(num(correlation(i, j)));
    }
    cov.push_back(a);
    cor.push_back(b);
  }
  return {{"parameters", ps},   {"residuals", rs},         {"covariance", cov},   {"correlation", cor},
          {"chi2_start", chi2_start}, {"chi2", chi2},         {"dof", dof},          {"shots", shots},
          {"iterations", iterations}, {"stop", stop},         {"converged", converged},
          {"identified", identified}, {"consistent", consistent}, {"rcond", rcond},       {"shot_seconds", seconds},
          {"method", "Levenberg-Marquardt (Eigen unsupported, MINPACK port), central-difference Jacobian"}};
}

std::string CalibratedConfigYaml(const CalibrationResult& r, const std::string& measured_path) {
  std::string head = "# Calibrated by `netcatch net calibrate " + measured_path + "`: the free launch parameters\n";
  char buf[256];
  std::snprintf(buf, sizeof buf, "# fitted to the measured shot; chi^2 %.4g for %d degrees of freedom (start %.4g), %d shots.\n",
                r.chi2, r.dof, r.chi2_start, r.shots);
  head += buf;
  head += "# Fitted keys carry [fitted: value +- 1 sigma from the stated measurement sigmas]. Run it: netcatch net FILE\n";
  if (!r.converged) head += "# WARNING: " + r.stop + "\n";
  if (!r.identified) head += "# WARNING: the measurement does not determine the free parameters\n";
  if (!r.consistent) head += "# WARNING: chi^2 far above its degrees of freedom: the model does not reproduce the measurement\n";
  const auto note = [&r](const std::string& key) -> std::string {
    for (const auto& p : r.params)
      if (p.key == key) {
        char b[200];
        std::snprintf(b, sizeof b, "fitted: %.6g +- %.2g %s, residual-scaled +- %.2g; start %.6g%s", p.value, p.sigma,
                      p.unit.c_str(), p.sigma_scaled, p.start, p.at_bound ? "; AT ITS BOUND" : "");
        return b;
      }
    return {};
  };
  return head + ToCommentedYaml(r.config, note);
}

}  // namespace netcatch
