// The pursuit loop's vehicles and control (issue 4): quadrotor dynamics against closed forms, the
// SO(3) controller on a setpoint and a circle, the analytic MPC against an independent KKT solve,
// the formation geometry on a straight-flying target, the separation safety, target motions,
// the mode machine, and the config checks of the scenario.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "netcatch/pursuit/autofire.h"
#include "netcatch/pursuit/formation.h"
#include "netcatch/pursuit/gimbal.h"
#include "netcatch/pursuit/modes.h"
#include "netcatch/pursuit/mpc.h"
#include "netcatch/pursuit/quadrotor.h"
#include "netcatch/pursuit/runner.h"
#include "netcatch/pursuit/scenario.h"
#include "netcatch/pursuit/so3_controller.h"
#include "netcatch/pursuit/target_motion.h"
#include "scratch.h"

namespace netcatch::pursuit {
namespace {

QuadParams M300() {
  // data/vehicles/m300.yaml
  QuadParams p;
  p.mass = 8.0;
  p.inertia = {0.30, 0.30, 0.57};
  p.max_thrust = 157.0;
  p.max_moment = {7.5, 7.5, 1.6};
  p.motor_time_constant = 0.05;
  p.drag_coefficient = 2.4;
  p.max_tilt_deg = 30;
  return p;
}

TEST(Quadrotor, FreeFallAndHoverAreExact) {
  QuadParams qp = M300();
  qp.drag_coefficient = 0;
  const Quadrotor quad(qp, 9.81);
  // Zero thrust: p_z(t) = -g t^2 / 2, a polynomial RK4 integrates exactly.
  QuadState s;
  for (int k = 0; k < 500; ++k) quad.Step(s, {}, 0.002);
  EXPECT_NEAR(s.p.z(), -0.5 * 9.81 * 1.0 * 1.0, 1e-9);
  EXPECT_NEAR(s.v.z(), -9.81, 1e-9);
  // Hover thrust, already spun up: stays put.
  QuadState h;
  h.f = quad.HoverThrust();
  for (int k = 0; k < 500; ++k) quad.Step(h, {quad.HoverThrust(), Vec3::Zero()}, 0.002);
  EXPECT_LT(h.p.norm(), 1e-12);
}

TEST(Quadrotor, TorqueFreeRotationConservesMomentumAndEnergy) {
  const Quadrotor quad(M300(), 9.81);
  QuadState s;
  s.w = Vec3(2.0, -1.0, 3.0);  // rad/s, about no principal axis: the body tumbles
  const Mat3 J = quad.J();
  const Vec3 L0 = s.R() * J * s.w;
  const double E0 = 0.5 * s.w.dot(J * s.w);
  for (int k = 0; k < 2000; ++k) quad.Step(s, {}, 0.001);
  EXPECT_LT((s.R() * J * s.w - L0).norm() / L0.norm(), 1e-7);
  EXPECT_NEAR(0.5 * s.w.dot(J * s.w), E0, 1e-7 * E0);
  EXPECT_NEAR(s.q.norm(), 1.0, 1e-12);
  EXPECT_GT((s.w - Vec3(2.0, -1.0, 3.0)).norm(), 0.1);  // and it did tumble
}

TEST(Quadrotor, CommandsAreClampedToTheLimits) {
  const Quadrotor quad(M300(), 9.81);
  const QuadCommand c = quad.Clamp({1000.0, Vec3(100, -100, 100)});
  EXPECT_EQ(c.f, 157.0);
  EXPECT_EQ(c.tau.x(), 7.5);
  EXPECT_EQ(c.tau.y(), -7.5);
  EXPECT_EQ(c.tau.z(), 1.6);
  EXPECT_EQ(quad.Clamp({-5.0, Vec3::Zero()}).f, 0.0);
}

// Setpoint: from hover at the origin to (5, -3, 2) m with a 90 deg yaw change, through the PD law
// and the SO(3) controller, 500 Hz. Stated bounds: within 5 cm and 1 deg after 8 s; no overshoot
// beyond 1 m on the way.
TEST(So3Controller, TracksASetpoint) {
  const Quadrotor quad(M300(), 9.81);
  So3Gains g;
  const So3Controller ctrl(quad, g);
  QuadState s;
  s.f = quad.HoverThrust();
  const Vec3 goal(5, -3, 2);
  const double yaw = M_PI / 2;
  double worst_overshoot = 0;
  for (int k = 0; k < 4000; ++k) {
    const Vec3 a = ctrl.Setpoint(s, goal, Vec3::Zero());
    quad.Step(s, ctrl.Compute(s, a, yaw), 0.002);
    worst_overshoot = std::max(worst_overshoot, (s.p - goal).dot(goal.normalized()));
  }
  EXPECT_LT((s.p - goal).norm(), 0.05);
  EXPECT_LT(std::fabs(std::remainder(Heading(s.R()) - yaw, 2 * M_PI)), 1.0 * M_PI / 180);
  EXPECT_LT(s.v.norm(), 0.05);
  EXPECT_LT(worst_overshoot, 1.0);
}

// Circle: radius 5 m at 3 m/s (0.6 rad/s, 1.8 m/s^2 centripetal) with the acceleration as
// feedforward and the yaw along the path. Stated bound: after a 10 s transient the position error
// stays below 10 cm over the next lap.
TEST(So3Controller, TracksACircle) {
  const Quadrotor quad(M300(), 9.81);
  const So3Controller ctrl(quad, So3Gains{});
  const double rho = 5, w = 3.0 / rho;
  auto ref = [&](double t, Vec3& p, Vec3& v, Vec3& a) {
    p = Vec3(rho * std::cos(w * t), rho * std::sin(w * t), 10);
    v = Vec3(-rho * w * std::sin(w * t), rho * w * std::cos(w * t), 0);
    a = Vec3(-rho * w * w * std::cos(w * t), -rho * w * w * std::sin(w * t), 0);
  };
  QuadState s;
  s.p = Vec3(rho, 0, 10);
  s.f = quad.HoverThrust();
  double worst = 0;
  const double dt = 0.002;
  for (int k = 0; k < 10000 + int(2 * M_PI / w / dt); ++k) {
    Vec3 p, v, a;
    ref(k * dt, p, v, a);
    const double yaw = std::atan2(v.y(), v.x());
    quad.Step(s, ctrl.Compute(s, ctrl.Setpoint(s, p, v, a), yaw), dt);
    Vec3 p1, v1, a1;
    ref((k + 1) * dt, p1, v1, a1);
    if (k >= 5000) worst = std::max(worst, (s.p - p1).norm());
  }
  EXPECT_LT(worst, 0.10) << "worst error after the transient " << worst << " m";
}

// eq. (6): the analytic solution against a direct solve of the same QP built independently over
// the full 6-D state: decision z = [x(1..K); u(0..K-1)], cost sum ||C x(k) - p_exp(k)||^2_Q +
// ||u(k-1)||^2_R, equality constraints x(k+1) = A x(k) + B u(k), solved through its KKT system.
TEST(AnalyticMpc, EqualsADirectKktSolveOfTheQp) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> U(-5, 5), W(0.05, 3);
  for (int trial = 0; trial < 6; ++trial) {
    MpcParams p;
    p.horizon = 5 + 4 * trial;
    p.dt = 0.05 + 0.03 * trial;
    p.q = {W(rng), W(rng), W(rng)};
    p.r = {W(rng), W(rng), W(rng)};
    const AnalyticMpc mpc(p);
    Vec6 x0, xe;
    for (int i = 0; i < 6; ++i) x0[i] = U(rng), xe[i] = U(rng);
    const Eigen::MatrixXd Ua = mpc.Solve(x0, xe);
    const Vec3 u0 = mpc.FirstInput(x0, xe);

    const int K = p.horizon, nx = 6 * K, nu = 3 * K, nz = nx + nu;
    const double dt = p.dt;
    Mat6 A = Mat6::Identity();
    A.topRightCorner<3, 3>() = dt * Mat3::Identity();
    Eigen::Matrix<double, 6, 3> B;
    B << 0.5 * dt * dt * Mat3::Identity(), dt * Mat3::Identity();
    const Mat3 Q = ToVec(p.q).asDiagonal(), R = ToVec(p.r).asDiagonal();
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(nz, nz);
    Eigen::VectorXd f = Eigen::VectorXd::Zero(nz);
    Vec6 xk = xe;  // expected trajectory x_exp(k) = A^k x_exp(0)
    for (int k = 1; k <= K; ++k) {
      xk = A * xk;
      const int ix = 6 * (k - 1), iu = nx + 3 * (k - 1);
      H.block<3, 3>(ix, ix) += 2 * Q;
      f.segment<3>(ix) += -2 * Q * xk.head<3>();
      H.block<3, 3>(iu, iu) += 2 * R;
    }
    // x(k) - A x(k-1) - B u(k-1) = 0, with x(0) = x0 known.
    Eigen::MatrixXd C = Eigen::MatrixXd::Zero(nx, nz);
    Eigen::VectorXd d = Eigen::VectorXd::Zero(nx);
    for (int k = 1; k <= K; ++k) {
      const int row = 6 * (k - 1);
      C.block<6, 6>(row, 6 * (k - 1)) = Mat6::Identity();
      if (k > 1) C.block<6, 6>(row, 6 * (k - 2)) = -A;
      else d.segment<6>(row) = A * x0;
      C.block<6, 3>(row, nx + 3 * (k - 1)) = -B;
    }
    Eigen::MatrixXd KKT = Eigen::MatrixXd::Zero(nz + nx, nz + nx);
    KKT.topLeftCorner(nz, nz) = H;
    KKT.topRightCorner(nz, nx) = C.transpose();
    KKT.bottomLeftCorner(nx, nz) = C;
    Eigen::VectorXd rhs(nz + nx);
    rhs << -f, d;
    const Eigen::VectorXd sol = KKT.fullPivLu().solve(rhs);
    double worst = 0;
    for (int k = 0; k < K; ++k)
      for (int a = 0; a < 3; ++a) worst = std::max(worst, std::fabs(sol[nx + 3 * k + a] - Ua(k, a)));
    EXPECT_LT(worst, 1e-9) << "K = " << K;
    EXPECT_LT((u0 - Ua.row(0).transpose()).norm(), 1e-9);
  }
}

// A scenario with the oracle reference (modes.reference: truth) so the control is tested alone.
PursuitScenario OracleScenario() {
  PursuitScenario c;
  c.pursuers.vehicle = M300();
  c.pursuers.count = 4;
  c.modes.reference = "truth";
  c.modes.commands = {"0 surround"};
  c.output.compare_estimators.clear();
  c.sensing.fov = "none";
  return c;
}

std::shared_ptr<const Envelope> TestEnvelope() {
  static std::shared_ptr<const Envelope> env = [] {
    FireParams f;
    return std::make_shared<const Envelope>(BuildEnvelope(f, GunParams{}));
  }();
  return env;
}

struct Tracks {
  std::vector<double> t;
  std::vector<std::vector<Vec3>> p;  // [pursuer][step]
  std::vector<std::vector<double>> yaw;
  std::vector<Vec3> target;
};

Tracks Extract(const PursuitResult& r, int n) {
  Tracks tr;
  tr.p.resize(n);
  tr.yaw.resize(n);
  const auto pt = r.pursuers.Column("pursuer"), px = r.pursuers.Column("px"), py = r.pursuers.Column("py"),
             pz = r.pursuers.Column("pz"), qw = r.pursuers.Column("qw"), qx = r.pursuers.Column("qx"),
             qy = r.pursuers.Column("qy"), qz = r.pursuers.Column("qz");
  for (std::size_t k = 0; k < pt.size(); ++k) {
    const int i = int(pt[k]);
    tr.p[i].emplace_back(px[k], py[k], pz[k]);
    tr.yaw[i].push_back(Heading(Eigen::Quaterniond(qw[k], qx[k], qy[k], qz[k]).toRotationMatrix()));
  }
  tr.t = r.target.Column("t");
  const auto tx = r.target.Column("px"), ty = r.target.Column("py"), tz = r.target.Column("pz");
  for (std::size_t k = 0; k < tx.size(); ++k) tr.target.emplace_back(tx[k], ty[k], tz[k]);
  return tr;
}

// Straight-flying target at 3 m/s (waypoints): after 15 s the four pursuers hold the uniform ring:
// horizontal distance = radius, height = radius tan(45 deg) above, 90 deg apart, yawed at the
// target. Stated bounds: 0.25 m, 0.25 m, 3 deg, 3 deg.
TEST(Formation, HoldsItsGeometryOnAStraightFlyingTarget) {
  const auto dir = test::ScratchPath("formation_test");
  std::filesystem::create_directories(dir);
  {
    std::ofstream f(dir / "line.csv");
    f << "t,x,y,z\n0,-30,-10,12\n40,90,30,12\n";  // 3.16 m/s along (3, 1, 0)
  }
  PursuitScenario c = OracleScenario();
  c.duration = 30;
  c.target.motion.motion = "waypoints";
  c.target.motion.waypoints_file = (dir / "line.csv").string();
  c.pursuers.start_center = {-30, -10, 12};
  c.pursuers.start_radius = 8;
  c.pursuers.start_height = 4;
  c.Validate();
  RunOptions o;
  o.envelope = TestEnvelope();
  const PursuitResult r = RunPursuit(c, o);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  const Tracks tr = Extract(r, 4);
  const double h = c.formation.radius * std::tan(M_PI / 4);
  double worst_rho = 0, worst_h = 0, worst_gap = 0, worst_yaw = 0;
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    if (tr.t[k] < 15) continue;
    std::vector<double> ang;
    for (int i = 0; i < 4; ++i) {
      const Vec3 d = tr.p[i][k] - tr.target[k];
      worst_rho = std::max(worst_rho, std::fabs(d.head<2>().norm() - c.formation.radius));
      worst_h = std::max(worst_h, std::fabs(d.z() - h));
      ang.push_back(std::atan2(d.y(), d.x()));
      const double want_yaw = std::atan2(-d.y(), -d.x());
      worst_yaw = std::max(worst_yaw, std::fabs(std::remainder(tr.yaw[i][k] - want_yaw, 2 * M_PI)));
    }
    for (int i = 0; i < 4; ++i)
      worst_gap = std::max(worst_gap, std::fabs(std::remainder(ang[(i + 1) % 4] - ang[i], 2 * M_PI) - M_PI / 2));
  }
  EXPECT_LT(worst_rho, 0.25);
  EXPECT_LT(worst_h, 0.25);
  EXPECT_LT(worst_gap * 180 / M_PI, 3.0);
  EXPECT_LT(worst_yaw * 180 / M_PI, 3.0);
}

// Four pursuers start on the ring opposite their slots, at the slots' height: their straight
// paths all cross above the target. Without the safety term they come far closer than the
// minimum separation; with it they never do.
TEST(Formation, SafetyKeepsSeparationsAboveTheMinimum) {
  auto run = [](bool safety) {
    PursuitScenario c = OracleScenario();
    c.duration = 12;
    c.target.motion.motion = "circle";
    c.target.motion.speed = 0;  // hovering target at centre + radius [cos 0, sin 0, 0]
    c.target.motion.radius = 1e-3;
    c.target.motion.center = {0, 0, 12};
    c.formation.safety = safety;
    c.pursuers.start_center = {0, 0, 12};
    c.pursuers.start_radius = c.formation.radius;
    c.pursuers.start_height = c.formation.radius;  // tan(45 deg)
    c.pursuers.start_phase_deg = 180 + 7;           // opposite the slots (and not exactly symmetric)
    c.Validate();
    RunOptions o;
    o.envelope = TestEnvelope();
    return RunPursuit(c, o);
  };
  const PursuitResult off = run(false), on = run(true);
  ASSERT_TRUE(on.status.ok());
  EXPECT_LT(off.min_separation, 0.5 * OracleScenario().formation.min_separation) << "the test must be able to fail";
  EXPECT_GE(on.min_separation, OracleScenario().formation.min_separation);
}

TEST(TargetMotion, CircleFigureEightRandomEvasive) {
  std::mt19937_64 rng(3);
  TargetMotionParams p;
  p.motion = "circle";
  p.radius = 10;
  p.speed = 3;
  auto m = MakeTargetMotion(p, "target", ".", rng);
  for (int k = 0; k < 1000; ++k) m->Advance(k * 0.01, 0.01, {});
  EXPECT_NEAR((m->State().p - ToVec(p.center)).norm(), 10, 1e-9);
  EXPECT_NEAR(m->State().v.norm(), 3, 1e-9);
  EXPECT_NEAR(m->State().a.norm(), 0.9, 1e-9);

  p.motion = "figure_eight";
  m = MakeTargetMotion(p, "target", ".", rng);
  double len = 0, T = 0;
  Vec3 last = m->State().p;
  for (int k = 0; k < 20000; ++k) {
    m->Advance(k * 0.001, 0.001, {});
    len += (m->State().p - last).norm();
    last = m->State().p;
    T += 0.001;
  }
  EXPECT_NEAR(len / T, 3.0, 0.05);  // mean speed over ~1 lap

  p.motion = "random";
  p.a_max = 1.0;
  p.speed = 4;
  m = MakeTargetMotion(p, "target", ".", rng);
  double amax = 0, rmax = 0;
  for (int k = 0; k < 60000; ++k) {
    m->Advance(k * 0.002, 0.002, {});
    amax = std::max(amax, m->State().a.norm());
    rmax = std::max(rmax, (m->State().p - ToVec(p.center)).head<2>().norm());
  }
  EXPECT_LE(amax, 1.0 + 1e-12);
  EXPECT_GT(amax, 0.5);
  EXPECT_LT(rmax, p.bound_radius + 5);

  p.motion = "evasive";
  p.speed = 0;
  m = MakeTargetMotion(p, "target", ".", rng);
  const Vec3 chaser = ToVec(p.center) + Vec3(-5, 0, 0);
  for (int k = 0; k < 500; ++k) m->Advance(k * 0.01, 0.01, {chaser});
  EXPECT_GT(m->State().p.x() - p.center[0], 10.0);  // ran away along +x: 1/2 a t^2 = 12.5 m
}

// The gimbal turns at no more than its rate limit, settles on a fixed direction, keeps roll 0
// (camera x axis horizontal) and a proper camera frame, and clamps pitch at its limit.
TEST(Gimbal, TracksWithinRateAndAngleLimits) {
  GimbalParams gp;
  Gimbal g(gp);
  const Mat3 R_WB = Eigen::AngleAxisd(0.3, Vec3::UnitZ()).toRotationMatrix() *
                    Eigen::AngleAxisd(0.1, Vec3::UnitY()).toRotationMatrix();  // yawed and pitched body
  const Vec3 d = Vec3(-3, 4, -2).normalized();
  const double dt = 0.02, rmax = gp.max_rate_deg * M_PI / 180;
  double prev_yaw = g.yaw(), prev_pitch = g.pitch();
  for (int k = 0; k < 200; ++k) {
    g.Track(d, R_WB, dt);
    EXPECT_LE(std::fabs(g.yaw() - prev_yaw), rmax * dt + 1e-12);
    EXPECT_LE(std::fabs(g.pitch() - prev_pitch), rmax * dt + 1e-12);
    prev_yaw = g.yaw();
    prev_pitch = g.pitch();
  }
  // After 4 s within 0.5 deg (the PI loop's integral leaves a slow tail, time constant kp/ki =
  // 12 s, on a static direction); after 40 s within 0.02 deg.
  EXPECT_LT(std::acos(std::min(1.0, g.Axis(R_WB).dot(d))), 0.5 * M_PI / 180);
  for (int k = 0; k < 1800; ++k) g.Track(d, R_WB, dt);
  EXPECT_LT(std::acos(std::min(1.0, g.Axis(R_WB).dot(d))), 0.02 * M_PI / 180);
  const Mat3 R = g.R_WC(R_WB);
  EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
  EXPECT_LT((R.transpose() * R - Mat3::Identity()).norm(), 1e-12);
  EXPECT_LT((R.col(2) - g.Axis(R_WB)).norm(), 1e-12);
  EXPECT_NEAR(R.col(0).z(), 0.0, 1e-12);  // roll 0: the image x axis stays horizontal
  EXPECT_GT(R.col(1).dot(Vec3(0, 0, -1)), 0.0);  // image y points down-ish
  // Straight up is beyond pitch_max_deg: the pitch stops at the limit.
  for (int k = 0; k < 200; ++k) g.Track(Vec3(0, 0, 1), R_WB, dt);
  EXPECT_NEAR(g.pitch(), gp.pitch_max_deg * M_PI / 180, 1e-12);
  // Camera centre: p_WCam = p_WB + R_WB dp_cam.
  EXPECT_LT((g.CameraPosition(Vec3(1, 2, 3), R_WB) - (Vec3(1, 2, 3) + R_WB * ToVec(gp.camera_offset))).norm(), 1e-15);
}

// The envelope scorer (the envelope's opinion): a target hovering on the gun axis in the open
// net's reach is captured, first contact within the net's flight; one 6 m to the side is missed.
TEST(EnvelopeScorer, OnAxisCapturedOffAxisMissed) {
  const auto env = TestEnvelope();
  EnvelopeScorer scorer(env->model, env->model->t_close());
  GunParams gun;
  VehicleSnapshot shooter;
  shooter.p_W = Vec3(0, 0, 10);
  shooter.R_WB = Eigen::AngleAxisd(0.7, Vec3::UnitZ()).toRotationMatrix();
  ShotRecord rec;
  rec.t_fire = 3.0;
  rec.shooter_state = shooter;
  rec.frame = ShooterAt(shooter, gun);
  TargetState on;
  on.p = rec.frame.muzzle_W + 5.0 * rec.frame.R_WS.col(0);
  rec.t = {3.0};
  rec.target = {on};
  const ShotVerdict v = scorer.Score(rec);
  EXPECT_EQ(v.kind, ShotVerdict::Kind::kCaptured);
  EXPECT_EQ(v.scorer, "envelope");
  EXPECT_GT(v.t_contact, 3.0);
  EXPECT_LT(v.t_contact, 3.0 + env->model->t_close());
  TargetState off = on;
  off.p += 6.0 * rec.frame.R_WS.col(1);
  rec.target = {off};
  EXPECT_EQ(scorer.Score(rec).kind, ShotVerdict::Kind::kMissed);
  // The gun points 45 deg below the body x axis, and the body's heading.
  EXPECT_NEAR(rec.frame.R_WS.col(0).z(), -std::sin(M_PI / 4), 1e-12);
  EXPECT_NEAR(std::atan2(rec.frame.R_WS.col(0).y(), rec.frame.R_WS.col(0).x()), 0.7, 1e-12);
}

// The plug-in point of the full-net scorer: a scorer registered by the application receives the
// shooter at fire time and the true target trajectory from the fire time over its window, at the
// physics rate; its verdict ends the trial.
TEST(ShotScorer, RegisteredScorerGetsTheTrueTrajectoryFromTheFireTime) {
  struct Probe final : ShotScorer {
    std::vector<ShotRecord>* seen;
    explicit Probe(std::vector<ShotRecord>* s) : seen(s) {}
    std::string name() const override { return "probe"; }
    double window() const override { return 0.3; }
    ShotVerdict Score(const ShotRecord& r) override {
      seen->push_back(r);
      ShotVerdict v;
      v.kind = ShotVerdict::Kind::kGrazed;
      v.scorer = "probe";
      return v;
    }
  };
  static std::vector<ShotRecord> seen;
  seen.clear();
  RegisterShotScorer("full_net", [](const Envelope&, const ScorerParams&) { return std::make_unique<Probe>(&seen); });
  PursuitScenario c = OracleScenario();
  c.duration = 15;
  c.target.motion.center = {0, 0, 12};
  c.pursuers.start_center = {0, 0, 12};
  c.pursuers.start_height = 4;
  c.modes.commands = {"0 surround", "6 capture"};
  c.scorer.kind = "full_net";
  c.Validate();
  RunOptions o;
  o.envelope = TestEnvelope();
  const PursuitResult r = RunPursuit(c, o);
  RegisterShotScorer("full_net", nullptr);
  ASSERT_FALSE(seen.empty()) << "no shot fired";
  const ShotRecord& rec = seen.front();
  EXPECT_EQ(r.verdict, "grazed");
  EXPECT_EQ(r.scorer, "probe");
  EXPECT_EQ(rec.t.front(), rec.t_fire);
  EXPECT_GE(rec.t_fire, 6.5 - 1e-9);  // armed at 6 s, 0.5 s dwell
  EXPECT_NEAR(rec.t.back() - rec.t.front(), 0.3, 1e-9);
  EXPECT_NEAR(rec.t[1] - rec.t[0], 1.0 / c.rates.physics_hz, 1e-12);
  // The first sample is the true target at the fire time (target.csv row of that time).
  const auto tt = r.target.Column("t"), tx = r.target.Column("px");
  const std::size_t k = std::lround(rec.t_fire * c.rates.control_hz);
  ASSERT_LT(k, tt.size());
  EXPECT_NEAR(tt[k], rec.t_fire, 1e-9);
  EXPECT_EQ(tx[k], rec.target.front().p.x());
}

TEST(Modes, ScriptAndEvents) {
  const auto cmds = ParseCommands({"0 takeoff", "5 search", "8 capture 0,2"}, 3, "modes.commands");
  ASSERT_EQ(cmds.size(), 3u);
  EXPECT_EQ(cmds[2].mode, Mode::kCapture);
  EXPECT_EQ(cmds[2].pursuers, (std::vector<int>{0, 2}));
  EXPECT_THROW(ParseCommands({"0 dance"}, 3, "modes.commands"), ConfigError);
  EXPECT_THROW(ParseCommands({"0 hold 3"}, 3, "modes.commands"), ConfigError);
  EXPECT_THROW(ParseCommands({"5 hold", "4 hold"}, 3, "modes.commands"), ConfigError);
  ModeMachine m(Mode::kHold);
  m.Command(Mode::kCapture, false);
  EXPECT_EQ(m.active(), Mode::kSearch);          // no target yet
  m.Update(true, false);
  EXPECT_EQ(m.active(), Mode::kCapture);         // acquired -> the commanded mode
  m.Update(false, false);
  EXPECT_EQ(m.active(), Mode::kSearch);          // lost
  m.Update(true, false);
  m.Update(true, true);
  EXPECT_EQ(m.active(), Mode::kHold);            // net fired
}

TEST(Scenario, PhysicsRateMustBeAMultipleOfTheControlRate) {
  PursuitScenario c;
  c.rates.physics_hz = 333;
  try {
    c.Validate();
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "rates.physics_hz");
  }
  c.rates.physics_hz = 500;
  c.rates.estimation_hz = 15;
  try {
    c.Validate();
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "rates.control_hz");
  }
}

// The resolved scenario reads back to itself (lists of words included), and a wrong list is
// rejected with the element's key.
TEST(Scenario, ResolvedConfigRoundTripsAndListsAreChecked) {
  const LoadedScenario l = LoadPursuitScenario("paper_field", {});
  const std::string y = ToYaml(l.cfg);
  const PursuitScenario back = ReadConfig<PursuitScenario>(YAML::Load(y));
  EXPECT_EQ(ToYaml(back), y);
  EXPECT_EQ(back.modes.commands, l.cfg.modes.commands);
  EXPECT_EQ(back.output.compare_estimators, (std::vector<std::string>{"plkf", "ckf"}));
  try {
    LoadPursuitScenario("paper_field", {"output.compare_estimators=[ckf, magic]"});
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "output.compare_estimators[1]");
  }
}

// Faults in a batch (issue 13 D6): a trial that throws is recorded with status `error` and its
// message while the other trials run and count. The scorer throws on the shots whose true target
// x at fire time has an odd millimetre, a property of the shot itself, so the same trials throw
// whichever thread runs them; each row must equal the same trial run alone.
TEST(Batch, ATrialThatThrowsIsRecordedAndTheOthersRun) {
  struct Flaky final : ShotScorer {
    static bool Throws(const ShotRecord& r) {
      return static_cast<long long>(std::floor(std::fabs(r.target.front().p.x()) * 1000)) % 2 == 1;
    }
    std::string name() const override { return "flaky"; }
    double window() const override { return 0.2; }
    ShotVerdict Score(const ShotRecord& r) override {
      if (Throws(r)) throw std::runtime_error("flaky scorer: shot at t = " + std::to_string(r.t_fire));
      ShotVerdict v;
      v.kind = ShotVerdict::Kind::kGrazed;
      v.scorer = "flaky";
      return v;
    }
  };
  RegisterShotScorer("full_net", [](const Envelope&, const ScorerParams&) { return std::make_unique<Flaky>(); });
  PursuitScenario c = OracleScenario();
  c.duration = 8;
  c.target.motion.motion = "random";  // each seed its own target path, so its own shots
  c.target.motion.center = {0, 0, 12};
  c.pursuers.start_center = {0, 0, 12};
  c.pursuers.start_height = 4;
  c.modes.commands = {"0 surround", "6 capture 0"};  // one shooter: one shot per trial
  c.scorer.kind = "full_net";
  c.fire.after_miss = "end";
  c.Validate();
  const int trials = 8;
  const BatchResult b = RunBatch(c, trials, 2, ".", {}, TestEnvelope());
  int threw = 0, ran = 0, fired = 0;
  for (int i = 0; i < trials; ++i) {
    PursuitScenario ci = c;
    ci.seed = c.seed + i;
    RunOptions o;
    o.envelope = TestEnvelope();
    o.log = false;
    const BatchRow& row = b.rows[i];
    EXPECT_EQ(row.trial, i);
    EXPECT_EQ(row.seed, ci.seed);
    try {
      const PursuitResult r = RunPursuit(ci, o);
      ++ran;
      fired += r.shots > 0;
      EXPECT_EQ(row.status, r.status.name()) << "trial " << i;
      EXPECT_EQ(row.verdict, r.verdict) << "trial " << i;
      EXPECT_EQ(row.shots, r.shots) << "trial " << i;
    } catch (const std::runtime_error& e) {
      ++threw;
      EXPECT_EQ(row.status, "error") << "trial " << i;
      EXPECT_EQ(row.verdict, "none") << "trial " << i;
      EXPECT_EQ(row.message, e.what()) << "trial " << i;
    }
  }
  RegisterShotScorer("full_net", nullptr);
  // The rule must split the trials, or the test shows nothing.
  ASSERT_GT(threw, 0);
  ASSERT_GT(ran, 0);
  ASSERT_GT(fired, 0) << "no trial that ran fired a shot";
  EXPECT_EQ(b.failed, threw);
  EXPECT_EQ(b.valid, ran);
  EXPECT_EQ(b.grazed + b.captures + b.missed + b.not_scored, ran);
  const nlohmann::json j = BatchJson(b);
  EXPECT_EQ(j.at("failed_trials").get<int>(), threw);
  EXPECT_EQ(j.at("failed_by_status").at("error").get<int>(), threw);
  EXPECT_EQ(j.at("per_trial").size(), std::size_t(trials));
}

// A CVODE failure inside a full-net scoring shot (BDF-KLU allowed 5 steps per output interval: it
// gives up with CV_TOO_MUCH_WORK in the first 5 ms) is the trial's status, integrator_failure with
// CVODE's flag, not a miss hidden in the verdict text; the batch records it per trial and counts
// none of those trials. The same trial with the explicit solver completes. The scoring shots fly
// 0.3 s: the working one need only complete (at 0.6 s its contact with the target took 70 % of the
// test's CPU: 2.2 -> 1.0 s in release, ~50 s under the sanitizers before).
TEST(Batch, ACvodeFailureInAScoringShotIsTheTrialsStatus) {
  const auto dir = std::filesystem::temp_directory_path() / "netcatch_batch_cvode_fault";
  std::filesystem::create_directories(dir);
  auto net_yaml = [&](const std::string& name, const std::string& solver) {
    const std::string path = (dir / name).string();
    std::ofstream(path) << "duration: 0.3\nsolver:\n" << solver;
    return path;
  };
  auto env_for = [&](const std::string& yaml) {
    auto e = std::make_shared<Envelope>(*TestEnvelope());
    e->table = nullptr;  // the scorer shoots e->net_scenario's net
    e->net_scenario = yaml;
    return std::shared_ptr<const Envelope>(e);
  };
  const auto failing = env_for(net_yaml("failing.yaml", "  method: bdf-klu\n  max_num_steps: 5\n"));
  const auto working = env_for(net_yaml("working.yaml", "  method: explicit\n"));
  PursuitScenario c = OracleScenario();
  c.duration = 8;
  c.target.motion.center = {0, 0, 12};
  c.pursuers.start_center = {0, 0, 12};
  c.pursuers.start_height = 4;
  c.modes.commands = {"0 surround", "6 capture 0"};  // one shooter: one shot per trial
  c.scorer.kind = "full_net";
  c.Validate();

  RunOptions o;
  o.log = false;
  o.envelope = working;
  const PursuitResult ok = RunPursuit(c, o);
  ASSERT_TRUE(ok.status.ok()) << ok.status.message;
  ASSERT_GE(ok.shots, 1) << "no shot fired: the scenario tests nothing";
  EXPECT_TRUE(ok.shot_list.front().verdict.status.ok());

  o.envelope = failing;
  const PursuitResult bad = RunPursuit(c, o);
  EXPECT_EQ(bad.status.code, RunStatus::Code::kIntegratorFailure) << bad.status.name() << ": " << bad.status.message;
  EXPECT_EQ(bad.status.solver_flag, -1);  // CV_TOO_MUCH_WORK (cvode.h)
  EXPECT_NE(bad.status.message.find("shot 1 (pursuer"), std::string::npos) << bad.status.message;
  EXPECT_NE(bad.status.message.find("CV_TOO_MUCH_WORK"), std::string::npos) << bad.status.message;
  ASSERT_EQ(bad.shot_list.size(), 1u);
  EXPECT_EQ(bad.shot_list.front().verdict.status.code, RunStatus::Code::kIntegratorFailure);
  EXPECT_EQ(bad.verdict, "none") << "a verdict on 5 ms of flight was counted";
  // The trial ended at that shot's verdict, not at `duration`.
  EXPECT_LT(bad.status.t_reached, c.duration - 0.5);
  EXPECT_EQ(SummaryJson(bad).at("shots").at(0).at("shot_status").at("status"), "integrator_failure");

  const BatchResult b = RunBatch(c, 3, 2, ".", {}, failing);
  EXPECT_EQ(b.failed, 3);
  EXPECT_EQ(b.valid, 0);
  for (const BatchRow& row : b.rows) {
    EXPECT_EQ(row.status, "integrator_failure") << "trial " << row.trial;
    EXPECT_NE(row.message.find("CV_TOO_MUCH_WORK"), std::string::npos) << row.message;
  }
  EXPECT_EQ(BatchJson(b).at("failed_by_status").at("integrator_failure").get<int>(), 3);
}

}  // namespace
}  // namespace netcatch::pursuit
