// The closed pursuit loop, one control step at a time; see sim.h (the step) and runner.h (the story).
#include "netcatch/pursuit/sim.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "netcatch/core/state_bound.h"
#include "netcatch/pursuit/sensing.h"

namespace netcatch::pursuit {

namespace {

constexpr double kNever = PursuerState::kNever;

Eigen::Quaterniond YawQuaternion(double yaw) { return Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Vec3::UnitZ())); }

Vec6 StackState(const Vec3& p, const Vec3& v) {
  Vec6 x;
  x << p, v;
  return x;
}

}  // namespace

PursuitSim::PursuitSim(const PursuitScenario& cfg, const RunOptions& opt)
    : cfg_(cfg), opt_(opt), n_(cfg.pursuers.count), g_(cfg.gravity), streams_(cfg.seed) {
  wall0_ = std::chrono::steady_clock::now();
  res_.seed = cfg.seed;
  const int n = n_;

  // --- Modules -------------------------------------------------------------------------------
  env_ = opt.envelope;
  if (!env_) env_ = std::make_shared<const Envelope>(BuildEnvelope(cfg.fire, cfg.gun));
  res_.envelope_build_seconds = opt.envelope ? 0 : env_->build_seconds;
  scorer_ = MakeShotScorer(cfg.scorer, *env_);
  res_.scorer = scorer_->name();

  quad_ = std::make_unique<Quadrotor>(cfg.pursuers.vehicle, g_);
  ctrl_ = std::make_unique<So3Controller>(*quad_, cfg.controller);
  mpc_ = std::make_unique<AnalyticMpc>(cfg.mpc);
  form_ = std::make_unique<Formation>(cfg.formation, n, cfg.gun.pitch_deg * M_PI / 180);
  commands_ = ParseCommands(cfg.modes.commands, n, "modes.commands");

  rng_sense_ = streams_.Stream("sensing");
  rng_comms_ = streams_.Stream("comms");
  rng_wind_ = streams_.Stream("wind");
  target_ = MakeTargetMotion(cfg.target.motion, "target", opt.scenario_dir, streams_.Stream("target"));

  for (int i = 0; i < n; ++i) sensors_.push_back(MakeBearingSensor(cfg.sensing, i));
  nets_.push_back(MakeEstimationNetwork(cfg.estimation, cfg.comms, n, opt.estimator_plugin.get()));
  res_.estimator_names.push_back(cfg.estimation.method);
  for (const auto& m : cfg.output.compare_estimators) {
    EstimationParams e = cfg.estimation;
    e.method = m;
    nets_.push_back(MakeEstimationNetwork(e, cfg.comms, n));
    res_.estimator_names.push_back(m);
    net_rngs_.push_back(streams_.Stream("comms.compare." + m + "." + std::to_string(net_rngs_.size())));
  }

  pr_.resize(n);
  gimbals_.assign(n, Gimbal(cfg.gimbal));
  for (int i = 0; i < n; ++i) {
    const double phi = cfg.pursuers.start_phase_deg * M_PI / 180 + 2 * M_PI * i / n;
    PursuerState& p = pr_[i];
    p.s.p = ToVec(cfg.pursuers.start_center) + cfg.pursuers.start_radius * Vec3(std::cos(phi), std::sin(phi), 0) +
            Vec3(0, 0, cfg.pursuers.start_height);
    p.hold_yaw = cfg.pursuers.start_radius > 0 ? phi + M_PI : 0.0;  // facing the start centre
    p.s.q = YawQuaternion(p.hold_yaw);
    p.s.f = p.s.p.z() > 0 ? quad_->HoverThrust() : 0.0;
    p.hold_p = p.s.p;
    p.fire = FireDecision(cfg.fire.dwell);
  }

  k_pc_ = cfg.PhysicsPerControl();
  k_ce_ = cfg.ControlPerEstimation();
  dt_c_ = 1.0 / cfg.rates.control_hz;
  dt_p_ = dt_c_ / k_pc_;
  dt_e_ = dt_c_ * k_ce_;
  steps_ = std::lround(cfg.duration * cfg.rates.control_hz);
  bearings_.resize(n);
  ps_.resize(n);
  vs_.resize(n);
  ts_ = target_->State();
}

PursuitSim::~PursuitSim() = default;

const TargetState& PursuitSim::target() const { return target_->State(); }

void PursuitSim::Event(double t, int who, const std::string& kind, const std::string& detail) {
  res_.events.push_back({t, who, kind, detail});
  for (PursuitObserver* o : observers_) o->OnEvent(*this, res_.events.back());
}

void PursuitSim::OnEnter(PursuerState& p) {
  const Mode m = p.modes.active();
  if (m == Mode::kHold || m == Mode::kSearch) {
    p.hold_p = p.s.p;
    p.hold_yaw = Heading(p.s.R());
  } else if (m == Mode::kTakeoff) {
    p.hold_p = Vec3(p.s.p.x(), p.s.p.y(), p.s.p.z() + cfg_.modes.takeoff_height);
    p.hold_yaw = Heading(p.s.R());
  }
}

// Scores one shot and folds its verdict into the trial's.
void PursuitSim::ScoreShot(const PendingShot& sh, double t_now, const std::string& note) {
  ShotOutcome o;
  o.shooter = sh.rec.shooter;
  o.t_fire = sh.rec.t_fire;
  o.t_verdict = t_now;
  o.verdict = scorer_->Score(sh.rec);
  if (!note.empty()) o.verdict.detail += "; " + note;
  o.p_S_estimate = sh.p_S_est;
  Vec3 vS;
  ToShooter(sh.rec.frame, sh.rec.target.front().p, sh.rec.target.front().v, o.p_S_true, vS);
  Event(t_now, o.shooter, "verdict",
        ShotVerdict::Name(o.verdict.kind) + " (scorer " + o.verdict.scorer + "): " + o.verdict.detail);
  if (!o.verdict.status.ok()) {
    // The scorer's own simulation failed (a CVODE failure, a non-finite net, its solver.timeout):
    // its verdict covers part of the flight only. It is not counted; the trial ends with that
    // status (the first such shot's), so a batch records it per trial instead of a false miss.
    if (res_.status.ok()) {
      const RunStatus& s = o.verdict.status;
      res_.status.code = s.code;
      res_.status.solver_flag = s.solver_flag;
      char head[200];
      std::snprintf(head, sizeof head, "shot %zu (pursuer %d, fired at t = %.3f s): the %s scorer's shot ended with %s at +%.4f s",
                    res_.shot_list.size() + 1, o.shooter, o.t_fire, o.verdict.scorer.c_str(), s.name().c_str(), s.t_reached);
      res_.status.message = std::string(head) + (s.message.empty() ? "" : ": " + s.message);
    }
    trial_over_ = true;
  } else {
    // The trial's verdict is its best shot's: captured > grazed > missed.
    if (res_.verdict == "none" || res_.verdict == "missed" ||
        (res_.verdict == "grazed" && o.verdict.kind == ShotVerdict::Kind::kCaptured))
      res_.verdict = ShotVerdict::Name(o.verdict.kind);
    if (o.verdict.kind == ShotVerdict::Kind::kCaptured && res_.t_capture < 0)
      res_.t_capture = o.verdict.t_contact >= 0 ? o.verdict.t_contact : o.t_fire;
    if (o.verdict.kind == ShotVerdict::Kind::kCaptured || cfg_.fire.after_miss == "end") trial_over_ = true;
  }
  res_.shot_list.push_back(o);
  for (PursuitObserver* obs : observers_) obs->OnShot(*this, res_.shot_list.back());
}

void PursuitSim::ApplyCommand(const ModeCommand& mc, double t) {
  const CooperativeEstimationNetwork& net = *nets_.front();
  for (int i = 0; i < n_; ++i) {
    if (!mc.pursuers.empty() && std::find(mc.pursuers.begin(), mc.pursuers.end(), i) == mc.pursuers.end()) continue;
    PursuerState& p = pr_[i];
    const bool acquired =
        cfg_.modes.reference == "truth" || (net.Initialised(i) && t - p.last_detection <= cfg_.modes.lost_timeout);
    Mode m = mc.mode;
    if (m == Mode::kCapture && !p.has_net) m = Mode::kSurround;  // nothing left to fire
    Event(t, i, "command", p.modes.Command(m, acquired));
    if (p.modes.entered()) OnEnter(p);
  }
}

void PursuitSim::Command(Mode mode, const std::vector<int>& pursuers) {
  for (int i : pursuers)
    if (i < 0 || i >= n_)
      throw std::out_of_range("PursuitSim::Command: pursuer " + std::to_string(i) + " of " + std::to_string(n_));
  ModeCommand mc;
  mc.mode = mode;
  mc.pursuers = pursuers;
  injected_.push_back(mc);
}

void PursuitSim::SetTargetWaypoint(const Vec3& p_W, double speed) {
  if (!p_W.allFinite() || !(speed > 0))
    throw std::invalid_argument("PursuitSim::SetTargetWaypoint: needs a finite point and a speed > 0 m/s");
  next_target_ = MakeGoToMotion(target_->State(), p_W, speed, cfg_.target.motion.a_max);
}

// Bearings and estimation (every k_ce-th control step).
void PursuitSim::Estimate(double t) {
  const TargetState& ts = ts_;
  const VehicleSnapshot target_snap = ts.Snapshot(g_);
  for (int i = 0; i < n_; ++i) {
    SensorContext ctx;
    ctx.t = t;
    ctx.self = i;
    const Mat3 R = pr_[i].s.R();
    ctx.p_WCam = gimbals_[i].CameraPosition(pr_[i].s.p, R);
    ctx.R_WC = gimbals_[i].R_WC(R);
    ctx.target = target_snap;
    ctx.pursuers.reserve(n_);
    for (int j = 0; j < n_; ++j) ctx.pursuers.push_back(pr_[j].s.Snapshot());
    bearings_[i] = sensors_[i]->Measure(ctx, rng_sense_);
    if (bearings_[i].valid) {
      pr_[i].last_detection = t;
      pr_[i].last_g = bearings_[i].g_W;
    }
  }
  CooperativeEstimationNetwork& net = *nets_.front();
  net.Step(t, dt_e_, bearings_, rng_comms_);
  for (std::size_t k = 1; k < nets_.size(); ++k) nets_[k]->Step(t, dt_e_, bearings_, net_rngs_[k - 1]);
  for (int i = 0; i < n_; ++i)
    if (net.Initialised(i) && pr_[i].initialised_since == kNever) pr_[i].initialised_since = t;
  for (PursuitObserver* o : observers_) o->OnEstimation(*this);
  for (int i = 0; i < n_; ++i)
    if (net.Initialised(i)) {
      pr_[i].err_sum += (net.Estimate(i).head<3>() - ts.p).norm();
      ++pr_[i].err_n;
    }
}

// Control: modes, formation + MPC + safety, gimbal, envelope test, fire.
void PursuitSim::Control(double t) {
  const TargetState& ts = ts_;
  const CooperativeEstimationNetwork& net = *nets_.front();
  bool any_capturable = false;
  for (int i = 0; i < n_; ++i) {
    PursuerState& p = pr_[i];
    const bool truth_ref = cfg_.modes.reference == "truth";
    const bool init = truth_ref || net.Initialised(i);
    const Vec6 xhat = truth_ref ? StackState(ts.p, ts.v) : net.Estimate(i);
    const bool detected_recently = t - p.last_detection <= cfg_.modes.lost_timeout;
    const bool acquired = truth_ref || (init && detected_recently);
    const std::string ev = p.modes.Update(acquired, p.fired);
    p.fired = false;
    if (!ev.empty()) Event(t, i, "mode", ev);
    if (p.modes.entered()) OnEnter(p);
    const Mode mode = p.modes.active();

    Vec6 x_exp;
    if (mode == Mode::kTrack || mode == Mode::kSurround || mode == Mode::kCapture) {
      const double widen = mode == Mode::kTrack ? cfg_.formation.track_radius_factor : 1.0;
      Vec3 slot = xhat.head<3>() + form_->Offset(i, t, widen);
      slot.z() = std::max(slot.z(), cfg_.formation.min_altitude);
      x_exp = StackState(slot, xhat.tail<3>());
      p.yaw_des = Formation::YawTowards(p.s.p, xhat.head<3>());
    } else {
      x_exp = StackState(p.hold_p, Vec3::Zero());
      p.yaw_des = (mode == Mode::kHold && init) ? Formation::YawTowards(p.s.p, xhat.head<3>()) : p.hold_yaw;
    }
    p.slot_p = x_exp.head<3>();
    // Reference governor: the MPC sees an expected position at most max_position_error away.
    const Vec3 e = x_exp.head<3>() - p.s.p;
    if (e.norm() > cfg_.mpc.max_position_error) x_exp.head<3>() = p.s.p + cfg_.mpc.max_position_error * e.normalized();
    const Vec3 u = form_->Guard(i, mpc_->FirstInput(StackState(p.s.p, p.s.v), x_exp), ps_, vs_) + form_->Safety(i, ps_, vs_);
    p.a_des = ctrl_->LimitAccel(u);
    // Speed limit of the vehicle: no acceleration along the velocity beyond max_speed.
    const double sp = p.s.v.norm();
    if (sp > cfg_.pursuers.vehicle.max_speed && p.a_des.dot(p.s.v) > 0) p.a_des -= p.a_des.dot(p.s.v) / (sp * sp) * p.s.v;

    // Gimbal: the latest detection, else the estimate, else scan (search) or hold still.
    const Mat3 R = p.s.R();
    const Vec3 p_cam = gimbals_[i].CameraPosition(p.s.p, R);
    const bool use_bearing = cfg_.gimbal.reference == "bearing" && t - p.last_detection <= cfg_.gimbal.bearing_hold;
    if (use_bearing) gimbals_[i].Track(p.last_g, R, dt_c_);
    else if (init && net.Initialised(i)) gimbals_[i].Track(net.Estimate(i).head<3>() - p_cam, R, dt_c_);
    else if (init && truth_ref && detected_recently) gimbals_[i].Track(p.last_g, R, dt_c_);
    else if (mode == Mode::kSearch || mode == Mode::kTrack || mode == Mode::kSurround || mode == Mode::kCapture)
      gimbals_[i].Scan(R, dt_c_);
    const Vec3 g_true = (ts.p - p_cam).normalized();
    p.gimbal_error = std::acos(std::clamp(gimbals_[i].Axis(R).dot(g_true), -1.0, 1.0));

    // Envelope test in the shooter frame (logged for everyone; fires only when armed).
    const VehicleSnapshot snap = p.s.Snapshot();
    const ShooterFrameW frame = ShooterAt(snap, cfg_.gun);
    const bool capt_true = Capturable(*env_, cfg_.fire.test, frame, snap.R_WB, ts.p, ts.v);
    const bool capt_est = init && Capturable(*env_, cfg_.fire.test, frame, snap.R_WB, xhat.head<3>(), xhat.tail<3>());
    p.capturable_true = capt_true;
    p.capturable_est = capt_est;
    any_capturable = any_capturable || capt_true;
    const bool decide = cfg_.fire.decision_state == "truth" ? capt_true : capt_est;
    const bool tracked_long =
        truth_ref || (p.initialised_since != kNever && t - p.initialised_since >= cfg_.fire.min_track_time);
    const bool armed = mode == Mode::kCapture && p.has_net && !trial_over_;
    p.armed = armed;
    if (decide && p.capt_since == kNever) p.capt_since = t;
    if (!decide) p.capt_since = kNever;
    if (armed && tracked_long) {
      if (p.fire.Update(t, decide)) {
        PendingShot sh;
        sh.rec.shooter = i;
        sh.rec.t_fire = t;
        sh.rec.shooter_state = snap;
        sh.rec.frame = frame;
        sh.rec.wind_W = wind();
        sh.rec.t.push_back(t);
        sh.rec.target.push_back(ts);
        Vec3 vS;
        ToShooter(frame, xhat.head<3>(), xhat.tail<3>(), sh.p_S_est, vS);
        sh.t_end = t + scorer_->window();
        pending_.push_back(std::move(sh));
        ++res_.shots;
        if (res_.t_first_fire < 0) res_.t_first_fire = t;
        p.fired = true;
        p.has_net = false;
        char buf[200];
        std::snprintf(buf, sizeof buf, "net fired; estimate in S [%.2f, %.2f, %.2f] m; scored by %s after %.3f s",
                      pending_.back().p_S_est.x(), pending_.back().p_S_est.y(), pending_.back().p_S_est.z(),
                      scorer_->name().c_str(), scorer_->window());
        Event(t, i, "fire", buf);
      }
    } else {
      p.fire.Reset();
    }
  }
  capturable_steps_ += any_capturable;
  ++control_steps_;
}

// Physics: attitude loop + RK4 of each pursuer; the target moves.
void PursuitSim::Physics(double t) {
  // Wind gust: first-order (Ornstein-Uhlenbeck) process, exact discretisation over one control step.
  if (cfg_.wind.gust_sigma > 0) {
    const double a = std::exp(-dt_c_ / cfg_.wind.gust_time), b = cfg_.wind.gust_sigma * std::sqrt(1 - a * a);
    for (int k = 0; k < 3; ++k) gust_[k] = a * gust_[k] + b * normal_(rng_wind_);
  }
  const Vec3 wind = ToVec(cfg_.wind.mean) + gust_;
  if (next_target_) target_ = std::move(next_target_);
  for (int k = 0; k < k_pc_; ++k) {
    const double tp = t + k * dt_p_;
    for (int i = 0; i < n_; ++i) {
      PursuerState& p = pr_[i];
      p.last_cmd = ctrl_->Compute(p.s, p.a_des, p.yaw_des);
      quad_->Step(p.s, p.last_cmd, dt_p_, wind);
      if (p.s.p.z() < 0) {  // the ground
        p.s.p.z() = 0;
        p.s.v.z() = std::max(0.0, p.s.v.z());
      }
      ps_[i] = p.s.p;
    }
    target_->Advance(tp, dt_p_, ps_);
    for (auto& sh : pending_) {
      sh.rec.t.push_back(tp + dt_p_);
      sh.rec.target.push_back(target_->State());
    }
  }
}

bool PursuitSim::Step() {
  if (ended_) return false;
  const long c = step_;
  const double t = c * dt_c_;
  t_ = t;
  if (opt_.cancel && opt_.cancel->load()) {
    res_.status.code = RunStatus::Code::kTimeout;
    res_.status.message = "cancelled";
    End();
    return false;
  }
  ts_ = target_->State();
  for (int i = 0; i < n_; ++i) {
    ps_[i] = pr_[i].s.p;
    vs_[i] = pr_[i].s.v;
  }
  // Separation bookkeeping.
  for (int i = 0; i < n_; ++i)
    for (int j = i + 1; j < n_; ++j) {
      const double d = (ps_[i] - ps_[j]).norm();
      if (d < cfg_.formation.min_separation && res_.min_separation >= cfg_.formation.min_separation)
        Event(t, i, "separation",
              "pursuers " + std::to_string(i) + " and " + std::to_string(j) + " closer than formation.min_separation");
      res_.min_separation = std::min(res_.min_separation, d);
    }
  // Score the shots whose window is over (their true target trajectory is recorded at the
  // physics rate, from the fire time on).
  for (auto it = pending_.begin(); it != pending_.end();) {
    if (t + 1e-9 < it->t_end) {
      ++it;
      continue;
    }
    const PendingShot sh = std::move(*it);
    it = pending_.erase(it);
    ScoreShot(sh, t, "");
  }
  if (trial_over_ && pending_.empty()) {
    End();
    return false;
  }

  // Ground-station commands due now: the script, then what was injected since the last step.
  for (; next_cmd_ < commands_.size() && commands_[next_cmd_].t <= t + 1e-9; ++next_cmd_) ApplyCommand(commands_[next_cmd_], t);
  if (!injected_.empty()) {
    const std::vector<ModeCommand> now = std::move(injected_);
    injected_.clear();
    for (const ModeCommand& mc : now) ApplyCommand(mc, t);
  }

  if (c % k_ce_ == 0) {
    try {
      Estimate(t);
    } catch (const EstimatorError& e) {
      res_.status.code = RunStatus::Code::kEstimatorError;
      res_.status.message = e.what();
      End();
      return false;
    }
  }
  Control(t);
  for (PursuitObserver* o : observers_) o->OnControl(*this);
  if (c == steps_) {
    End();
    return false;
  }

  Physics(t);
  // Every vehicle's state bounded (core/state_bound.h): finiteness alone let a finitely diverging
  // pursuer (an unstable motor lag) run on with thrusts of 1e100 N and end "complete".
  bool bounded = true;
  for (int i = 0; i < n_; ++i) bounded = bounded && pr_[i].s.Bounded();
  const TargetState& ts = target_->State();
  bounded = bounded && ts.p.allFinite() && StateBounded(ts.v.data(), 3) && StateBounded(ts.a.data(), 3);
  if (!bounded) {
    res_.status.code = RunStatus::Code::kNonFinite;
    res_.status.message = kVehicleStateBoundFailure;
    t_ = t + dt_c_;
    End();
    return false;
  }
  step_ = c + 1;
  t_ = step_ * dt_c_;
  return true;
}

bool PursuitSim::RunUntil(double t_end) {
  while (!ended_ && t_ < t_end) Step();
  if (ended_) Finish();
  return !ended_;
}

void PursuitSim::Run() { RunUntil(std::numeric_limits<double>::infinity()); }

const PursuitResult& PursuitSim::Finish() {
  if (finished_) return res_;
  ended_ = true;
  finished_ = true;
  const double t = t_;
  // Shots still in flight when the run ends (fired within a scoring window of `duration`): both
  // scorers judge from the true state at fire time, so they are scored on what was recorded.
  if (res_.status.ok()) {
    const std::vector<PendingShot> left = std::move(pending_);
    pending_.clear();
    for (const PendingShot& sh : left) {
      char note[120];
      std::snprintf(note, sizeof note, "scored at the end of the run, %.3f s of its %.3f s window recorded",
                    sh.rec.t.back() - sh.rec.t_fire, scorer_->window());
      ScoreShot(sh, t, note);
    }
  }
  res_.status.t_reached = t;
  res_.sim_seconds = t;
  res_.mean_position_error.clear();
  for (int i = 0; i < n_; ++i) res_.mean_position_error.push_back(pr_[i].err_n ? pr_[i].err_sum / pr_[i].err_n : NAN);
  res_.capturable_fraction = control_steps_ ? double(capturable_steps_) / control_steps_ : 0.0;
  res_.comms = nets_.front()->Stats();
  res_.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0_).count();
  for (PursuitObserver* o : observers_) o->OnFinish(*this);
  return res_;
}

// ---------------------------------------------------------------------------------------------
// TableLogger: the CSV/NPZ tables of `netcatch run`.

namespace {
const std::vector<std::string> kPursuerCols = {
    "t", "pursuer", "mode", "commanded", "px", "py", "pz", "vx", "vy", "vz", "qw", "qx", "qy", "qz", "wx", "wy", "wz",
    "thrust", "thrust_cmd", "tau_cmd_x", "tau_cmd_y", "tau_cmd_z", "ax_des", "ay_des", "az_des", "yaw_des",
    "slot_x", "slot_y", "slot_z", "gimbal_yaw", "gimbal_pitch", "gimbal_error", "capturable_est", "capturable_true",
    "armed", "dwell"};
const std::vector<std::string> kTargetCols = {"t", "px", "py", "pz", "vx", "vy", "vz", "ax", "ay", "az"};
const std::vector<std::string> kEstimateCols = {"t", "pursuer", "estimator", "initialised", "px", "py", "pz", "vx", "vy",
                                                "vz", "err_p", "err_v", "cov_trace_p"};
const std::vector<std::string> kInputCols = {"t", "pursuer", "valid", "t_measured", "gx", "gy", "gz",
                                             "px", "py", "pz", "received"};
const std::vector<std::string> kMessageCols = {"t", "receiver", "sender", "t_sent", "bearing_valid", "t_measured",
                                               "gx", "gy", "gz", "px", "py", "pz", "prior_valid",
                                               "x_px", "x_py", "x_pz", "x_vx", "x_vy", "x_vz", "bytes"};
}  // namespace

TableLogger::TableLogger() {
  pursuers.columns = kPursuerCols;
  target.columns = kTargetCols;
  estimates.columns = kEstimateCols;
  inputs.columns = kInputCols;
  messages.columns = kMessageCols;
}

void TableLogger::OnEstimation(const PursuitSim& sim) {
  const double t = sim.time();
  const TargetState& ts = sim.target();
  const CooperativeEstimationNetwork& net = sim.network(0);
  for (int i = 0; i < sim.num_pursuers(); ++i) {
    const EstimatorInputs& in = net.LastInputs(i);
    const Bearing& b = in.own;
    inputs.Row({t, double(i), double(b.valid), b.t_measured, b.g_W.x(), b.g_W.y(), b.g_W.z(), b.p_W.x(), b.p_W.y(),
                b.p_W.z(), double(in.received.size())});
    for (const EstimateMessage& m : in.received)
      messages.Row({t, double(i), double(m.sender), m.t_sent, double(m.bearing.valid), m.bearing.t_measured,
                    m.bearing.g_W.x(), m.bearing.g_W.y(), m.bearing.g_W.z(), m.bearing.p_W.x(), m.bearing.p_W.y(),
                    m.bearing.p_W.z(), double(m.prior_valid), m.x_prior[0], m.x_prior[1], m.x_prior[2], m.x_prior[3],
                    m.x_prior[4], m.x_prior[5], double(EstimateMessage::kWireBytes)});
  }
  for (std::size_t k = 0; k < sim.num_networks(); ++k)
    for (int i = 0; i < sim.num_pursuers(); ++i) {
      const CooperativeEstimationNetwork& nk = sim.network(k);
      const bool init = nk.Initialised(i);
      const Vec6 x = nk.Estimate(i);
      const double ep = init ? (x.head<3>() - ts.p).norm() : NAN, ev = init ? (x.tail<3>() - ts.v).norm() : NAN;
      const double tr = init ? nk.Covariance(i).topLeftCorner<3, 3>().trace() : NAN;
      estimates.Row({t, double(i), double(k), double(init), x[0], x[1], x[2], x[3], x[4], x[5], ep, ev, tr});
    }
}

void TableLogger::OnControl(const PursuitSim& sim) {
  const double t = sim.time();
  for (int i = 0; i < sim.num_pursuers(); ++i) {
    const PursuerState& p = sim.pursuer(i);
    const Gimbal& gb = sim.gimbal(i);
    const auto& q = p.s.q;
    pursuers.Row({t, double(i), double(static_cast<int>(p.modes.active())), double(static_cast<int>(p.modes.commanded())),
                  p.s.p.x(), p.s.p.y(), p.s.p.z(), p.s.v.x(), p.s.v.y(), p.s.v.z(), q.w(), q.x(), q.y(), q.z(),
                  p.s.w.x(), p.s.w.y(), p.s.w.z(), p.s.f, p.last_cmd.f, p.last_cmd.tau.x(), p.last_cmd.tau.y(),
                  p.last_cmd.tau.z(), p.a_des.x(), p.a_des.y(), p.a_des.z(), p.yaw_des, p.slot_p.x(), p.slot_p.y(),
                  p.slot_p.z(), gb.yaw(), gb.pitch(), p.gimbal_error, double(p.capturable_est),
                  double(p.capturable_true), double(p.armed), p.Dwell(t)});
  }
  const TargetState& ts = sim.target();
  target.Row({t, ts.p.x(), ts.p.y(), ts.p.z(), ts.v.x(), ts.v.y(), ts.v.z(), ts.a.x(), ts.a.y(), ts.a.z()});
}

void TableLogger::MoveInto(PursuitResult& r) {
  r.pursuers = std::move(pursuers);
  r.target = std::move(target);
  r.estimates = std::move(estimates);
  r.inputs = std::move(inputs);
  r.messages = std::move(messages);
}

}  // namespace netcatch::pursuit
