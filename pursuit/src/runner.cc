// The closed pursuit loop; see runner.h for the story of one run.
#include "netcatch/pursuit/runner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "netcatch/core/rng.h"
#include "netcatch/pursuit/estimators.h"
#include "netcatch/pursuit/sensing.h"

namespace netcatch::pursuit {

std::vector<double> Table::Column(const std::string& name) const {
  const auto it = std::find(columns.begin(), columns.end(), name);
  if (it == columns.end()) throw std::out_of_range("no column " + name);
  const std::size_t c = it - columns.begin(), n = columns.size();
  std::vector<double> out;
  out.reserve(rows());
  for (std::size_t r = 0; r < rows(); ++r) out.push_back(data[r * n + c]);
  return out;
}

namespace {

constexpr double kNever = -1e300;

Eigen::Quaterniond YawQuaternion(double yaw) { return Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Vec3::UnitZ())); }

Vec6 StackState(const Vec3& p, const Vec3& v) {
  Vec6 x;
  x << p, v;
  return x;
}

// Everything one pursuer carries between control steps.
struct PursuerRuntime {
  QuadState s;
  ModeMachine modes;
  FireDecision fire;
  Vec3 hold_p = Vec3::Zero();
  double hold_yaw = 0;
  Vec3 a_des = Vec3::Zero();
  double yaw_des = 0;
  Vec3 slot_p = Vec3::Zero();       // expected position x_exp(0) (m)
  double last_detection = kNever;   // s, time of the last valid own bearing
  Vec3 last_g = Vec3::UnitX();
  double initialised_since = kNever;
  bool fired = false;               // fired this control step (mode event at the next one)
  bool has_net = true;
  double capt_since = kNever;
  QuadCommand last_cmd;
  double err_sum = 0;
  long err_n = 0;
};

struct PendingShot {
  ShotRecord rec;
  double t_end = 0;
  Vec3 p_S_est = Vec3::Zero();
};

// Columns of the log tables.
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

PursuitResult RunPursuit(const PursuitScenario& cfg, const RunOptions& opt) {
  const auto wall0 = std::chrono::steady_clock::now();
  PursuitResult res;
  res.seed = cfg.seed;
  const int n = cfg.pursuers.count;
  const double g = cfg.gravity;

  // --- Modules -------------------------------------------------------------------------------
  std::shared_ptr<const Envelope> env = opt.envelope;
  if (!env) env = std::make_shared<const Envelope>(BuildEnvelope(cfg.fire, cfg.gun));
  res.envelope_build_seconds = opt.envelope ? 0 : env->build_seconds;
  std::unique_ptr<ShotScorer> scorer = MakeShotScorer(cfg.scorer, *env);
  res.scorer = scorer->name();

  const Quadrotor quad(cfg.pursuers.vehicle, g);
  const So3Controller ctrl(quad, cfg.controller);
  const AnalyticMpc mpc(cfg.mpc);
  const Formation form(cfg.formation, n, cfg.gun.pitch_deg * M_PI / 180);
  const std::vector<ModeCommand> commands = ParseCommands(cfg.modes.commands, n, "modes.commands");

  RngStreams streams(cfg.seed);
  std::mt19937_64 rng_sense = streams.Stream("sensing");
  std::mt19937_64 rng_comms = streams.Stream("comms");
  std::mt19937_64 rng_wind = streams.Stream("wind");
  std::unique_ptr<TargetMotion> target = MakeTargetMotion(cfg.target.motion, "target", opt.scenario_dir, streams.Stream("target"));

  std::vector<std::unique_ptr<BearingSensor>> sensors;
  for (int i = 0; i < n; ++i) sensors.push_back(MakeBearingSensor(cfg.sensing, i));
  std::vector<std::unique_ptr<CooperativeEstimationNetwork>> nets;
  std::vector<std::mt19937_64> net_rngs;
  nets.push_back(MakeEstimationNetwork(cfg.estimation, cfg.comms, n));
  res.estimator_names.push_back(cfg.estimation.method);
  for (const auto& m : cfg.output.compare_estimators) {
    EstimationParams e = cfg.estimation;
    e.method = m;
    nets.push_back(MakeEstimationNetwork(e, cfg.comms, n));
    res.estimator_names.push_back(m);
    net_rngs.push_back(streams.Stream("comms.compare." + m + "." + std::to_string(net_rngs.size())));
  }
  CooperativeEstimationNetwork& net = *nets.front();

  std::vector<PursuerRuntime> pr(n);
  std::vector<Gimbal> gimbals(n, Gimbal(cfg.gimbal));
  for (int i = 0; i < n; ++i) {
    const double phi = cfg.pursuers.start_phase_deg * M_PI / 180 + 2 * M_PI * i / n;
    PursuerRuntime& p = pr[i];
    p.s.p = ToVec(cfg.pursuers.start_center) + cfg.pursuers.start_radius * Vec3(std::cos(phi), std::sin(phi), 0) +
            Vec3(0, 0, cfg.pursuers.start_height);
    p.hold_yaw = cfg.pursuers.start_radius > 0 ? phi + M_PI : 0.0;  // facing the start centre
    p.s.q = YawQuaternion(p.hold_yaw);
    p.s.f = p.s.p.z() > 0 ? quad.HoverThrust() : 0.0;
    p.hold_p = p.s.p;
    p.fire = FireDecision(cfg.fire.dwell);
  }

  if (opt.log) {
    res.pursuers.columns = kPursuerCols;
    res.target.columns = kTargetCols;
    res.estimates.columns = kEstimateCols;
    res.inputs.columns = kInputCols;
    res.messages.columns = kMessageCols;
  }

  // --- Time stepping ---------------------------------------------------------------------------
  const int k_pc = cfg.PhysicsPerControl(), k_ce = cfg.ControlPerEstimation();
  const double dt_c = 1.0 / cfg.rates.control_hz, dt_p = dt_c / k_pc, dt_e = dt_c * k_ce;
  const long steps = std::lround(cfg.duration * cfg.rates.control_hz);
  Vec3 gust = Vec3::Zero();
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<PendingShot> pending;
  std::vector<Bearing> bearings(n);
  std::vector<Vec3> ps(n), vs(n);
  std::size_t next_cmd = 0;
  bool trial_over = false;
  long capturable_steps = 0, control_steps = 0;
  double t = 0;

  auto event = [&](double te, int who, const std::string& kind, const std::string& detail) {
    res.events.push_back({te, who, kind, detail});
  };
  auto on_enter = [&](PursuerRuntime& p) {
    const Mode m = p.modes.active();
    if (m == Mode::kHold || m == Mode::kSearch) {
      p.hold_p = p.s.p;
      p.hold_yaw = Heading(p.s.R());
    } else if (m == Mode::kTakeoff) {
      p.hold_p = Vec3(p.s.p.x(), p.s.p.y(), p.s.p.z() + cfg.modes.takeoff_height);
      p.hold_yaw = Heading(p.s.R());
    }
  };

  // Scores one shot and folds its verdict into the trial's.
  auto score_shot = [&](const PendingShot& sh, double t_now, const std::string& note) {
    ShotOutcome o;
    o.shooter = sh.rec.shooter;
    o.t_fire = sh.rec.t_fire;
    o.t_verdict = t_now;
    o.verdict = scorer->Score(sh.rec);
    if (!note.empty()) o.verdict.detail += "; " + note;
    o.p_S_estimate = sh.p_S_est;
    Vec3 vS;
    ToShooter(sh.rec.frame, sh.rec.target.front().p, sh.rec.target.front().v, o.p_S_true, vS);
    event(t_now, o.shooter, "verdict", ShotVerdict::Name(o.verdict.kind) + " (scorer " + o.verdict.scorer + "): " + o.verdict.detail);
    // The trial's verdict is its best shot's: captured > grazed > missed.
    if (res.verdict == "none" || res.verdict == "missed" || (res.verdict == "grazed" && o.verdict.kind == ShotVerdict::Kind::kCaptured))
      res.verdict = ShotVerdict::Name(o.verdict.kind);
    if (o.verdict.kind == ShotVerdict::Kind::kCaptured && res.t_capture < 0)
      res.t_capture = o.verdict.t_contact >= 0 ? o.verdict.t_contact : o.t_fire;
    if (o.verdict.kind == ShotVerdict::Kind::kCaptured || cfg.fire.after_miss == "end") trial_over = true;
    res.shot_list.push_back(o);
  };

  for (long c = 0; c <= steps; ++c) {
    t = c * dt_c;
    if (opt.cancel && opt.cancel->load()) {
      res.status.code = RunStatus::Code::kTimeout;
      res.status.message = "cancelled";
      break;
    }
    const TargetState ts = target->State();
    const VehicleSnapshot target_snap = ts.Snapshot(g);
    for (int i = 0; i < n; ++i) {
      ps[i] = pr[i].s.p;
      vs[i] = pr[i].s.v;
    }
    // Separation bookkeeping.
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j) {
        const double d = (ps[i] - ps[j]).norm();
        if (d < cfg.formation.min_separation && res.min_separation >= cfg.formation.min_separation)
          event(t, i, "separation", "pursuers " + std::to_string(i) + " and " + std::to_string(j) + " closer than formation.min_separation");
        res.min_separation = std::min(res.min_separation, d);
      }
    // Score the shots whose window is over (their true target trajectory is recorded at the
    // physics rate, from the fire time on).
    for (auto it = pending.begin(); it != pending.end();) {
      if (t + 1e-9 < it->t_end) {
        ++it;
        continue;
      }
      score_shot(*it, t, "");
      it = pending.erase(it);
    }
    if (trial_over && pending.empty()) break;

    // Ground-station commands due now.
    for (; next_cmd < commands.size() && commands[next_cmd].t <= t + 1e-9; ++next_cmd) {
      const ModeCommand& mc = commands[next_cmd];
      for (int i = 0; i < n; ++i) {
        if (!mc.pursuers.empty() && std::find(mc.pursuers.begin(), mc.pursuers.end(), i) == mc.pursuers.end()) continue;
        PursuerRuntime& p = pr[i];
        const bool acquired = cfg.modes.reference == "truth" ||
                              (net.Initialised(i) && t - p.last_detection <= cfg.modes.lost_timeout);
        Mode m = mc.mode;
        if (m == Mode::kCapture && !p.has_net) m = Mode::kSurround;  // nothing left to fire
        event(t, i, "command", p.modes.Command(m, acquired));
        if (p.modes.entered()) on_enter(p);
      }
    }

    // Bearings and estimation.
    if (c % k_ce == 0) {
      for (int i = 0; i < n; ++i) {
        SensorContext ctx;
        ctx.t = t;
        ctx.self = i;
        const Mat3 R = pr[i].s.R();
        ctx.p_WCam = gimbals[i].CameraPosition(pr[i].s.p, R);
        ctx.R_WC = gimbals[i].R_WC(R);
        ctx.target = target_snap;
        ctx.pursuers.reserve(n);
        for (int j = 0; j < n; ++j) ctx.pursuers.push_back(pr[j].s.Snapshot());
        bearings[i] = sensors[i]->Measure(ctx, rng_sense);
        if (bearings[i].valid) {
          pr[i].last_detection = t;
          pr[i].last_g = bearings[i].g_W;
        }
      }
      net.Step(t, dt_e, bearings, rng_comms);
      for (std::size_t k = 1; k < nets.size(); ++k) nets[k]->Step(t, dt_e, bearings, net_rngs[k - 1]);
      for (int i = 0; i < n; ++i)
        if (net.Initialised(i) && pr[i].initialised_since == kNever) pr[i].initialised_since = t;
      if (opt.log) {
        for (int i = 0; i < n; ++i) {
          const EstimatorInputs& in = net.LastInputs(i);
          const Bearing& b = in.own;
          res.inputs.Row({t, double(i), double(b.valid), b.t_measured, b.g_W.x(), b.g_W.y(), b.g_W.z(), b.p_W.x(), b.p_W.y(),
                          b.p_W.z(), double(in.received.size())});
          for (const EstimateMessage& m : in.received)
            res.messages.Row({t, double(i), double(m.sender), m.t_sent, double(m.bearing.valid), m.bearing.t_measured,
                              m.bearing.g_W.x(), m.bearing.g_W.y(), m.bearing.g_W.z(), m.bearing.p_W.x(), m.bearing.p_W.y(),
                              m.bearing.p_W.z(), double(m.prior_valid), m.x_prior[0], m.x_prior[1], m.x_prior[2],
                              m.x_prior[3], m.x_prior[4], m.x_prior[5], double(EstimateMessage::kWireBytes)});
        }
        for (std::size_t k = 0; k < nets.size(); ++k)
          for (int i = 0; i < n; ++i) {
            const bool init = nets[k]->Initialised(i);
            const Vec6 x = nets[k]->Estimate(i);
            const double ep = init ? (x.head<3>() - ts.p).norm() : NAN, ev = init ? (x.tail<3>() - ts.v).norm() : NAN;
            const double tr = init ? nets[k]->Covariance(i).topLeftCorner<3, 3>().trace() : NAN;
            res.estimates.Row({t, double(i), double(k), double(init), x[0], x[1], x[2], x[3], x[4], x[5], ep, ev, tr});
          }
      }
      for (int i = 0; i < n; ++i)
        if (net.Initialised(i)) {
          pr[i].err_sum += (net.Estimate(i).head<3>() - ts.p).norm();
          ++pr[i].err_n;
        }
    }

    // Control: modes, formation + MPC + safety, gimbal, envelope test, fire.
    bool any_capturable = false;
    for (int i = 0; i < n; ++i) {
      PursuerRuntime& p = pr[i];
      const bool truth_ref = cfg.modes.reference == "truth";
      const bool init = truth_ref || net.Initialised(i);
      const Vec6 xhat = truth_ref ? StackState(ts.p, ts.v) : net.Estimate(i);
      const bool detected_recently = t - p.last_detection <= cfg.modes.lost_timeout;
      const bool acquired = truth_ref || (init && detected_recently);
      const std::string ev = p.modes.Update(acquired, p.fired);
      p.fired = false;
      if (!ev.empty()) event(t, i, "mode", ev);
      if (p.modes.entered()) on_enter(p);
      const Mode mode = p.modes.active();

      Vec6 x_exp;
      if (mode == Mode::kTrack || mode == Mode::kSurround || mode == Mode::kCapture) {
        const double widen = mode == Mode::kTrack ? cfg.formation.track_radius_factor : 1.0;
        Vec3 slot = xhat.head<3>() + form.Offset(i, t, widen);
        slot.z() = std::max(slot.z(), cfg.formation.min_altitude);
        x_exp = StackState(slot, xhat.tail<3>());
        p.yaw_des = Formation::YawTowards(p.s.p, xhat.head<3>());
      } else {
        x_exp = StackState(p.hold_p, Vec3::Zero());
        p.yaw_des = (mode == Mode::kHold && init) ? Formation::YawTowards(p.s.p, xhat.head<3>()) : p.hold_yaw;
      }
      p.slot_p = x_exp.head<3>();
      // Reference governor: the MPC sees an expected position at most max_position_error away.
      const Vec3 e = x_exp.head<3>() - p.s.p;
      if (e.norm() > cfg.mpc.max_position_error) x_exp.head<3>() = p.s.p + cfg.mpc.max_position_error * e.normalized();
      const Vec3 u = form.Guard(i, mpc.FirstInput(StackState(p.s.p, p.s.v), x_exp), ps, vs) + form.Safety(i, ps, vs);
      p.a_des = ctrl.LimitAccel(u);
      // Speed limit of the vehicle: no acceleration along the velocity beyond max_speed.
      const double sp = p.s.v.norm();
      if (sp > cfg.pursuers.vehicle.max_speed && p.a_des.dot(p.s.v) > 0) p.a_des -= p.a_des.dot(p.s.v) / (sp * sp) * p.s.v;

      // Gimbal: the latest detection, else the estimate, else scan (search) or hold still.
      const Mat3 R = p.s.R();
      const Vec3 p_cam = gimbals[i].CameraPosition(p.s.p, R);
      const bool use_bearing = cfg.gimbal.reference == "bearing" && t - p.last_detection <= cfg.gimbal.bearing_hold;
      if (use_bearing) gimbals[i].Track(p.last_g, R, dt_c);
      else if (init && net.Initialised(i)) gimbals[i].Track(net.Estimate(i).head<3>() - p_cam, R, dt_c);
      else if (init && truth_ref && detected_recently) gimbals[i].Track(p.last_g, R, dt_c);
      else if (mode == Mode::kSearch || mode == Mode::kTrack || mode == Mode::kSurround || mode == Mode::kCapture)
        gimbals[i].Scan(R, dt_c);
      const Vec3 g_true = (ts.p - p_cam).normalized();
      const double gimbal_err = std::acos(std::clamp(gimbals[i].Axis(R).dot(g_true), -1.0, 1.0));

      // Envelope test in the shooter frame (logged for everyone; fires only when armed).
      const VehicleSnapshot snap = p.s.Snapshot();
      const ShooterFrameW frame = ShooterAt(snap, cfg.gun);
      const bool capt_true = Capturable(*env, cfg.fire.test, frame, snap.R_WB, ts.p, ts.v);
      const bool capt_est = init && Capturable(*env, cfg.fire.test, frame, snap.R_WB, xhat.head<3>(), xhat.tail<3>());
      any_capturable = any_capturable || capt_true;
      const bool decide = cfg.fire.decision_state == "truth" ? capt_true : capt_est;
      const bool tracked_long = truth_ref || (p.initialised_since != kNever && t - p.initialised_since >= cfg.fire.min_track_time);
      const bool armed = mode == Mode::kCapture && p.has_net && !trial_over;
      if (decide && p.capt_since == kNever) p.capt_since = t;
      if (!decide) p.capt_since = kNever;
      if (armed && tracked_long) {
        if (p.fire.Update(t, decide)) {
          PendingShot sh;
          sh.rec.shooter = i;
          sh.rec.t_fire = t;
          sh.rec.shooter_state = snap;
          sh.rec.frame = frame;
          sh.rec.t.push_back(t);
          sh.rec.target.push_back(ts);
          Vec3 vS;
          ToShooter(frame, xhat.head<3>(), xhat.tail<3>(), sh.p_S_est, vS);
          sh.t_end = t + scorer->window();
          pending.push_back(std::move(sh));
          ++res.shots;
          if (res.t_first_fire < 0) res.t_first_fire = t;
          p.fired = true;
          p.has_net = false;
          char buf[200];
          std::snprintf(buf, sizeof buf, "net fired; estimate in S [%.2f, %.2f, %.2f] m; scored by %s after %.3f s",
                        pending.back().p_S_est.x(), pending.back().p_S_est.y(), pending.back().p_S_est.z(),
                        scorer->name().c_str(), scorer->window());
          event(t, i, "fire", buf);
        }
      } else {
        p.fire.Reset();
      }
      if (opt.log) {
        const auto& q = p.s.q;
        res.pursuers.Row({t, double(i), double(static_cast<int>(mode)), double(static_cast<int>(p.modes.commanded())),
                          p.s.p.x(), p.s.p.y(), p.s.p.z(), p.s.v.x(), p.s.v.y(), p.s.v.z(), q.w(), q.x(), q.y(), q.z(),
                          p.s.w.x(), p.s.w.y(), p.s.w.z(), p.s.f, p.last_cmd.f, p.last_cmd.tau.x(), p.last_cmd.tau.y(),
                          p.last_cmd.tau.z(), p.a_des.x(), p.a_des.y(), p.a_des.z(), p.yaw_des, p.slot_p.x(),
                          p.slot_p.y(), p.slot_p.z(), gimbals[i].yaw(), gimbals[i].pitch(), gimbal_err, double(capt_est),
                          double(capt_true), double(armed), p.capt_since == kNever ? 0.0 : t - p.capt_since});
      }
    }
    if (opt.log) res.target.Row({t, ts.p.x(), ts.p.y(), ts.p.z(), ts.v.x(), ts.v.y(), ts.v.z(), ts.a.x(), ts.a.y(), ts.a.z()});
    capturable_steps += any_capturable;
    ++control_steps;
    if (c == steps) break;

    // Wind gust: first-order (Ornstein-Uhlenbeck) process, exact discretisation over one control step.
    if (cfg.wind.gust_sigma > 0) {
      const double a = std::exp(-dt_c / cfg.wind.gust_time), b = cfg.wind.gust_sigma * std::sqrt(1 - a * a);
      for (int k = 0; k < 3; ++k) gust[k] = a * gust[k] + b * normal(rng_wind);
    }
    const Vec3 wind = ToVec(cfg.wind.mean) + gust;

    // Physics: attitude loop + RK4 of each pursuer; the target moves.
    bool finite = true;
    for (int k = 0; k < k_pc; ++k) {
      const double tp = t + k * dt_p;
      for (int i = 0; i < n; ++i) {
        PursuerRuntime& p = pr[i];
        p.last_cmd = ctrl.Compute(p.s, p.a_des, p.yaw_des);
        quad.Step(p.s, p.last_cmd, dt_p, wind);
        if (p.s.p.z() < 0) {  // the ground
          p.s.p.z() = 0;
          p.s.v.z() = std::max(0.0, p.s.v.z());
        }
        ps[i] = p.s.p;
      }
      target->Advance(tp, dt_p, ps);
      for (auto& sh : pending) {
        sh.rec.t.push_back(tp + dt_p);
        sh.rec.target.push_back(target->State());
      }
    }
    for (int i = 0; i < n; ++i) finite = finite && pr[i].s.Finite();
    finite = finite && target->State().p.allFinite();
    if (!finite) {
      res.status.code = RunStatus::Code::kNonFinite;
      res.status.message = "a vehicle state became non-finite";
      t += dt_c;
      break;
    }
  }

  // Shots still in flight when the run ends (fired within a scoring window of `duration`): both
  // scorers judge from the true state at fire time, so they are scored on what was recorded.
  if (res.status.ok())
    for (const PendingShot& sh : pending) {
      char note[120];
      std::snprintf(note, sizeof note, "scored at the end of the run, %.3f s of its %.3f s window recorded",
                    sh.rec.t.back() - sh.rec.t_fire, scorer->window());
      score_shot(sh, t, note);
    }
  res.status.t_reached = t;
  res.sim_seconds = t;
  for (int i = 0; i < n; ++i) res.mean_position_error.push_back(pr[i].err_n ? pr[i].err_sum / pr[i].err_n : NAN);
  res.capturable_fraction = control_steps ? double(capturable_steps) / control_steps : 0.0;
  res.comms = net.Stats();
  res.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return res;
}

}  // namespace netcatch::pursuit
