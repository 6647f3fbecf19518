// Sensing, pseudo-linear measurement, cooperative estimators and comms of the pursuit loop
// (pursuit/sensing.h, estimators.h, comms.h, stream.h).
//
// The estimator claims are measured on the paper_sim stream (pursuit/stream.h) as medians over
// 10 seeds, so no single lucky seed decides a test. Bounds, with what was measured when written:
//   * exact bearings, straight-line target: every method's position error < 1e-6 m after 10 s
//     (measured ~1e-14: the constant-velocity model is exact there);
//   * exact bearings, circle: STT < 0.15 m (measured 0.081 m, the lag of the CV model with
//     forgetting), centralised KF < 0.03 m (0.012 m);
//   * 0.01 rad noise, circle: STT RMSE < per-pursuer PLKF RMSE / 10 (0.10 vs 7.3 m: one pursuer
//     moving with the target cannot see range) and < 2.5 x the centralised KF's (0.10 / 0.058);
//   * comms loss 30 %: STT RMSE grows (0.104 -> 0.119) but stays < 0.2 m; 60 %: < 0.5 m (0.19);
//   * comms latency 0.2 s: with stale compensation < 0.3 m (0.18) and better than without (0.45).
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <gtest/gtest.h>

#include "netcatch/core/config.h"
#include "netcatch/core/rng.h"
#include "netcatch/pursuit/comms.h"
#include "netcatch/pursuit/estimators.h"
#include "netcatch/pursuit/sensing.h"
#include "netcatch/pursuit/stream.h"

namespace netcatch::pursuit {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Vec3 RandomUnit(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0, 1);
  return Vec3(n(rng), n(rng), n(rng)).normalized();
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

SensorContext ContextLookingAt(const Vec3& cam, const Vec3& target, const Vec3& optical_axis) {
  SensorContext c;
  c.p_WCam = cam;
  c.target.p_W = target;
  const Vec3 f = optical_axis.normalized();
  const Vec3 x = f.cross(Vec3::UnitZ()).normalized();
  c.R_WC.col(0) = x;
  c.R_WC.col(1) = f.cross(x);
  c.R_WC.col(2) = f;
  return c;
}

// ---------------------------------------------------------------------------------------------
// Sensing

TEST(Sensing, NoiseFreeBearingIsTheTrueDirection) {
  SensingParams p;
  p.noise_sigma = 0;
  SyntheticBearingSensor s(p);
  std::mt19937_64 rng(1);
  const Vec3 cam(1, 2, 3), tgt(4, -2, 8);
  const Bearing b = s.Measure(ContextLookingAt(cam, tgt, tgt - cam), rng);
  ASSERT_TRUE(b.valid);
  EXPECT_NEAR((b.g_W - (tgt - cam).normalized()).norm(), 0, 1e-15);
  EXPECT_EQ(b.p_W, cam);
}

TEST(Sensing, NoiseIsTangentGaussianWithTheGivenSigma) {
  SensingParams p;
  p.noise_sigma = 0.01;
  SyntheticBearingSensor s(p);
  std::mt19937_64 rng(7);
  const Vec3 cam(0, 0, 0), tgt(3, 4, 5);
  const Vec3 g = (tgt - cam).normalized();
  const Vec3 e1 = g.cross(Vec3::UnitZ()).normalized(), e2 = g.cross(e1);
  const int n = 20000;
  double s1 = 0, s2 = 0, s11 = 0, s22 = 0;
  for (int k = 0; k < n; ++k) {
    const Bearing b = s.Measure(ContextLookingAt(cam, tgt, g), rng);
    EXPECT_NEAR(b.g_W.norm(), 1.0, 1e-12);
    // Small-angle components of the error along the two tangent axes.
    const double a1 = std::atan2(b.g_W.dot(e1), b.g_W.dot(g));
    const double a2 = std::atan2(b.g_W.dot(e2), b.g_W.dot(g));
    s1 += a1; s2 += a2; s11 += a1 * a1; s22 += a2 * a2;
  }
  EXPECT_NEAR(s1 / n, 0, 4 * 0.01 / std::sqrt(n));
  EXPECT_NEAR(s2 / n, 0, 4 * 0.01 / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(s11 / n), 0.01, 0.01 * 0.03);  // std within 3 % (its sampling error is 0.5 %)
  EXPECT_NEAR(std::sqrt(s22 / n), 0.01, 0.01 * 0.03);
}

TEST(Sensing, DropoutFractionMatchesProbability) {
  SensingParams p;
  p.dropout_probability = 0.25;
  SyntheticBearingSensor s(p);
  std::mt19937_64 rng(3);
  const int n = 10000;
  int missed = 0;
  for (int k = 0; k < n; ++k) missed += !s.Measure(ContextLookingAt({0, 0, 0}, {5, 0, 0}, {1, 0, 0}), rng).valid;
  EXPECT_NEAR(missed / double(n), 0.25, 4 * std::sqrt(0.25 * 0.75 / n));
}

TEST(Sensing, LatencyReturnsTheMeasurementTakenThatLongAgo) {
  SensingParams p;
  p.noise_sigma = 0;
  p.latency = 0.3;
  SyntheticBearingSensor s(p);
  std::mt19937_64 rng(1);
  const double dt = 0.1;
  for (int k = 0; k < 20; ++k) {
    const double t = k * dt;
    const Vec3 tgt(10 * t, 5, 0), cam(0, 0, 0);
    SensorContext c = ContextLookingAt(cam, tgt, tgt - cam);
    c.t = t;
    const Bearing b = s.Measure(c, rng);
    if (k < 3) {
      EXPECT_FALSE(b.valid) << "k = " << k;
      continue;
    }
    ASSERT_TRUE(b.valid) << "k = " << k;
    EXPECT_NEAR(b.t_measured, t - 0.3, 1e-12);
    const Vec3 past(10 * (t - 0.3), 5, 0);
    EXPECT_NEAR((b.g_W - past.normalized()).norm(), 0, 1e-12) << "k = " << k;
  }
}

TEST(Sensing, FieldOfViewAndRange) {
  SensingParams p;
  p.noise_sigma = 0;
  p.fov = "rect";
  p.fov_horizontal_half_angle_deg = 45;
  p.fov_vertical_half_angle_deg = 30;
  p.max_range = 50;
  SyntheticBearingSensor s(p);
  // Camera looks along world +x; optical x (right) is world -y, optical y (down) is world -z.
  const SensorContext c = ContextLookingAt({0, 0, 0}, {1, 0, 0}, {1, 0, 0});
  auto dir = [](double yaw_deg, double pitch_deg) {
    return Vec3(std::cos(pitch_deg * kDeg) * std::cos(yaw_deg * kDeg), std::cos(pitch_deg * kDeg) * std::sin(yaw_deg * kDeg),
                std::sin(pitch_deg * kDeg));
  };
  EXPECT_TRUE(s.Visible(dir(40, 0), 10, c.R_WC));
  EXPECT_TRUE(s.Visible(dir(-40, 0), 10, c.R_WC));
  EXPECT_FALSE(s.Visible(dir(50, 0), 10, c.R_WC));
  EXPECT_TRUE(s.Visible(dir(0, 25), 10, c.R_WC));
  EXPECT_FALSE(s.Visible(dir(0, -35), 10, c.R_WC));
  EXPECT_FALSE(s.Visible(dir(180, 0), 10, c.R_WC));  // behind the camera
  EXPECT_FALSE(s.Visible(dir(0, 0), 60, c.R_WC));    // beyond max range
  p.fov = "cone";
  p.fov_cone_half_angle_deg = 20;
  SyntheticBearingSensor cone(p);
  EXPECT_TRUE(cone.Visible(dir(14, 14), 10, c.R_WC));   // 19.7 deg off axis
  EXPECT_FALSE(cone.Visible(dir(15, 15), 10, c.R_WC));  // 21.1 deg off axis
  // Measure() marks an out-of-view target invalid.
  std::mt19937_64 rng(1);
  SensorContext side = c;
  side.target.p_W = 10 * dir(60, 0);
  EXPECT_FALSE(s.Measure(side, rng).valid);
}

TEST(Sensing, VisionNeedsARegisteredFactory) {
  SensingParams p;
  p.model = "vision";
  try {
    MakeBearingSensor(p, 0);
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "sensing.model");
  }
  int built_for = -1;
  RegisterBearingSensorFactory("vision", [&](const SensingParams& q, int i) {
    built_for = i;
    return std::make_unique<SyntheticBearingSensor>(q);
  });
  EXPECT_NE(MakeBearingSensor(p, 3), nullptr);
  EXPECT_EQ(built_for, 3);
  RegisterBearingSensorFactory("vision", nullptr);  // leave no factory behind for other tests
}

// ---------------------------------------------------------------------------------------------
// Pseudo-linear measurement

TEST(PseudoLinear, ProjectorIsAnOrthogonalProjectorOntoThePlaneNormalToG) {
  std::mt19937_64 rng(11);
  for (int k = 0; k < 100; ++k) {
    const Vec3 g = RandomUnit(rng);
    const Mat3 P = BearingProjector(g);
    EXPECT_LT((P * g).norm(), 1e-15);
    EXPECT_LT((P * P - P).norm(), 1e-15);
    EXPECT_LT((P - P.transpose()).norm(), 1e-15);
    EXPECT_NEAR(P.trace(), 2.0, 1e-14);
    const Vec3 u = RandomUnit(rng).cross(g);
    EXPECT_LT((P * u - u).norm(), 1e-15);  // vectors normal to g pass unchanged
  }
}

TEST(PseudoLinear, MeasurementIsConsistentWithTheState) {
  // A noise-free bearing satisfies z = H x exactly: P_g p_cam = P_g p_T since p_T - p_cam is along g.
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n(0, 5);
  for (int k = 0; k < 50; ++k) {
    Vec6 x;
    for (int i = 0; i < 6; ++i) x(i) = n(rng);
    const Vec3 cam(n(rng), n(rng), n(rng));
    const double tau = 0.02 * k;
    // Bearing taken tau ago, of the target's position then (constant velocity).
    const Vec3 p_then = x.head<3>() - tau * x.tail<3>();
    const Vec3 g = (p_then - cam).normalized();
    EXPECT_LT((PseudoLinearMeasurement(g, cam) - PseudoLinearH(g, tau) * x).norm(), 1e-12);
    // The residual of a wrong state is its offset projected normal to g.
    Vec6 y = x;
    y.head<3>() += Vec3(1, 0, 0);
    EXPECT_LT((PseudoLinearMeasurement(g, cam) - PseudoLinearH(g, tau) * y + BearingProjector(g) * Vec3(1, 0, 0)).norm(),
              1e-12);
  }
}

TEST(PseudoLinear, TriangulationIsExactForNoiseFreeBearingsAndRefusesParallelOnes) {
  const Vec3 tgt(3, -1, 7);
  std::vector<PseudoLinearInput> in;
  for (const Vec3& cam : {Vec3(0, 0, 0), Vec3(10, 0, 0), Vec3(0, 8, 2)}) in.push_back({(tgt - cam).normalized(), cam, 0});
  auto p = TriangulateBearings(in, 0.05);
  ASSERT_TRUE(p.has_value());
  EXPECT_LT((*p - tgt).norm(), 1e-12);
  std::vector<PseudoLinearInput> parallel{{Vec3::UnitX(), Vec3(0, 0, 0), 0}, {Vec3::UnitX(), Vec3(0, 1e-3, 0), 0}};
  EXPECT_FALSE(TriangulateBearings(parallel, 0.05).has_value());
  EXPECT_FALSE(TriangulateBearings({in[0]}, 0.05).has_value());
}

// ---------------------------------------------------------------------------------------------
// One STT step against the printed equations (paper section IV-E), written out independently.

TEST(Stt, OneStepMatchesThePrintedEquations) {
  std::mt19937_64 rng(21);
  std::normal_distribution<double> n(0, 1);
  Vec6 x0, xj;
  for (int i = 0; i < 6; ++i) {
    x0(i) = 3 * n(rng);
    xj(i) = x0(i) + 0.5 * n(rng);
  }
  Eigen::Matrix<double, 6, 6> B;
  for (int i = 0; i < 36; ++i) B(i) = n(rng);
  const Mat6 M0 = B * B.transpose() + 0.1 * Mat6::Identity();
  const double dt = 0.1;
  std::vector<PseudoLinearInput> meas;
  for (int k = 0; k < 2; ++k) meas.push_back({RandomUnit(rng), Vec3(n(rng), n(rng), n(rng)), 0.0});
  for (const std::string form : {"printed", "code"}) {
    EstimationParams p;
    p.stt.prediction = form;
    p.stt.c = 1.7;
    p.stt.gamma1 = 8.5;
    p.stt.gamma2 = 5.5;
    const double r = 123.0;
    auto stt = MakeSttEstimator(p, r);
    stt->Initialise(x0, M0);
    stt->Predict(dt);
    // Neighbour prior as sent: x^-_j.
    stt->Update(meas, {xj});

    Mat6 A = Mat6::Identity();
    for (int i = 0; i < 3; ++i) A(i, i + 3) = dt;
    const double normA = Eigen::JacobiSVD<Mat6>(A).singularValues()(0);
    const double scale = form == "printed" ? 1.0 / p.stt.gamma1 : 1.0 / ((1.0 + p.stt.gamma1) * normA);
    const Vec6 x_minus = A * x0;
    const Mat6 M_minus = scale * (A * M0 * A.transpose()).fullPivLu().inverse();
    const Mat3 R = r * Mat3::Identity();
    Vec6 e_meas = Vec6::Zero();
    Mat6 S = Mat6::Identity();
    for (const auto& m : meas) {
      Eigen::Matrix<double, 3, 6> H = Eigen::Matrix<double, 3, 6>::Zero();
      const Mat3 Pg = Mat3::Identity() - m.g * m.g.transpose();
      H.leftCols<3>() = Pg;
      const Vec3 z = Pg * m.p;
      e_meas += H.transpose() * R * (z - H * x_minus);
      S += p.stt.c * H.transpose() * R * H;
    }
    const Vec6 e_cons = 0.5 * ((xj - x_minus) + (x_minus - x_minus));  // N_i = {i, j}
    const Mat6 M = (p.stt.gamma2 * M_minus + S).fullPivLu().inverse();
    const Vec6 x = x_minus + M * (p.stt.c * e_meas + e_cons);
    EXPECT_LT((stt->State() - x).norm(), 1e-9 * (1 + x.norm())) << form;
    EXPECT_LT((stt->Covariance() - M).norm(), 1e-9 * M.norm()) << form;
  }
}

// ---------------------------------------------------------------------------------------------
// Estimators on the paper_sim stream

const std::vector<std::string> kMethods{"stt", "plkf", "ckf", "cmkf"};

StreamErrors RunMethod(const EstimationParams& e, const CommsParams& c, const std::vector<StreamStep>& s, double t_from,
                 std::uint64_t seed) {
  auto net = MakeEstimationNetwork(e, c, static_cast<int>(s.front().bearings.size()));
  std::mt19937_64 rng = RngStreams(seed).Stream("comms");
  return RunOnStream(*net, s, t_from, rng);
}

struct Streams {
  std::vector<std::vector<StreamStep>> noisy;  // 10 seeds, 20 s, 0.01 rad
  Streams() {
    PaperSimStreamParams p;
    p.duration = 20;
    for (int s = 0; s < 10; ++s) noisy.push_back(MakePaperSimStream(p, 100 + s));
  }
};
const Streams& GetStreams() {
  static const Streams s;
  return s;
}

double MedianRmse(const EstimationParams& e, const CommsParams& c) {
  std::vector<double> r;
  const auto& st = GetStreams().noisy;
  for (std::size_t s = 0; s < st.size(); ++s) {
    const StreamErrors err = RunMethod(e, c, st[s], 5.0, 500 + s);
    EXPECT_TRUE(err.finite);
    EXPECT_TRUE(err.all_initialised);
    r.push_back(err.finite && err.all_initialised ? err.position_rmse : INFINITY);
  }
  return Median(r);
}

TEST(Estimators, ExactBearingsOnAStraightLineConvergeToTheTruth) {
  PaperSimStreamParams p;
  p.bearing_sigma = 0;
  p.motion = "line";
  p.duration = 12;
  const auto stream = MakePaperSimStream(p, 1);
  for (const std::string m : {"stt", "ckf", "cmkf"}) {
    EstimationParams e;
    e.method = m;
    const StreamErrors err = RunMethod(e, {}, stream, 10.0, 1);
    EXPECT_TRUE(err.all_initialised) << m;
    EXPECT_LT(err.position_max, 1e-6) << m;
    EXPECT_LT(err.velocity_rmse, 1e-6) << m;
  }
}

TEST(Estimators, ExactBearingsOnTheCircleTrackWithASmallLag) {
  PaperSimStreamParams p;
  p.bearing_sigma = 0;
  p.duration = 20;
  const auto stream = MakePaperSimStream(p, 1);
  EstimationParams e;
  EXPECT_LT(RunMethod(e, {}, stream, 10.0, 1).position_max, 0.15);
  e.method = "ckf";
  EXPECT_LT(RunMethod(e, {}, stream, 10.0, 1).position_max, 0.03);
}

TEST(Estimators, PlkfConvergesWithExactBearingsWhenTheGeometryRotates) {
  // One pursuer's bearings observe range only if its line of sight turns (here the formation
  // rotates at 0.3 rad/s around a straight-line target). With noise the pseudo-linear bias makes
  // PLKF's range collapse towards the camera (see data/estimation/README.md); without noise it
  // must converge: this pins the filter itself.
  PaperSimStreamParams p;
  p.bearing_sigma = 0;
  p.motion = "line";
  p.formation_rate = 0.3;
  p.duration = 40;
  const auto stream = MakePaperSimStream(p, 1);
  EstimationParams e;
  e.method = "plkf";
  EXPECT_LT(RunMethod(e, {}, stream, 35.0, 1).position_max, 0.05);
  p.formation_rate = 0;  // fixed geometry: the range is not observable
  EXPECT_GT(RunMethod(e, {}, MakePaperSimStream(p, 1), 35.0, 1).position_max, 1.0);
}

TEST(Estimators, CentralisedKfCovarianceIsConsistent) {
  // Mean position NEES (p_hat - p)^T P^-1 (p_hat - p) over 10 seeds on the straight line, where the
  // constant-velocity model is exact: 3 for a consistent filter; measured 2.5 (the weights from the
  // predicted range are slightly conservative). A wrong noise scaling would be off by orders.
  PaperSimStreamParams p;
  p.motion = "line";
  p.duration = 20;
  EstimationParams e;
  e.method = "ckf";
  double nees = 0;
  int count = 0;
  for (int s = 0; s < 10; ++s) {
    const auto stream = MakePaperSimStream(p, 300 + s);
    auto net = MakeEstimationNetwork(e, {}, 4);
    std::mt19937_64 rng(1);
    for (const auto& k : stream) {
      net->Step(k.t, 0.1, k.bearings, rng);
      if (k.t < 5) continue;
      const Vec3 d = net->Estimate(0).head<3>() - k.target.p_W;
      nees += d.dot(net->Covariance(0).topLeftCorner<3, 3>().ldlt().solve(d));
      ++count;
    }
  }
  nees /= count;
  EXPECT_GT(nees, 1.5);
  EXPECT_LT(nees, 4.5);
}

TEST(Estimators, SttBeatsPlkfAndIsWithinAFactorOfTheCentralisedKf) {
  EstimationParams stt, plkf, ckf, cmkf;
  plkf.method = "plkf";
  ckf.method = "ckf";
  cmkf.method = "cmkf";
  const double r_stt = MedianRmse(stt, {}), r_plkf = MedianRmse(plkf, {}), r_ckf = MedianRmse(ckf, {}),
               r_cmkf = MedianRmse(cmkf, {});
  RecordProperty("rmse_stt", std::to_string(r_stt));
  EXPECT_LT(r_stt, r_plkf / 10) << "stt " << r_stt << " plkf " << r_plkf;
  EXPECT_LT(r_stt, 2.5 * r_ckf) << "stt " << r_stt << " ckf " << r_ckf;
  EXPECT_LE(r_ckf, r_stt) << "the centralised KF is the upper bound";
  EXPECT_LE(r_ckf, r_cmkf);
  EXPECT_LT(r_cmkf, r_plkf / 10);
  EXPECT_LT(r_stt, 0.15);
}

TEST(Estimators, PrintedFormWithTheAuthorsGammaLagsAndTheCodeFormDoesNot) {
  // DESIGN.md: printed prediction with gamma1 = 6.25 forgets too little (metres of error); the
  // authors' code form with the same constants tracks to about a decimetre.
  EstimationParams printed, code;
  printed.stt.gamma1 = 6.25;
  code.stt.gamma1 = 6.25;
  code.stt.prediction = "code";
  EXPECT_GT(MedianRmse(printed, {}), 1.0);
  EXPECT_LT(MedianRmse(code, {}), 0.2);
}

TEST(Estimators, CommsLossDegradesButDoesNotBreak) {
  EstimationParams e;
  CommsParams c0, c30, c60;
  c30.loss_probability = 0.3;
  c60.loss_probability = 0.6;
  const double r0 = MedianRmse(e, c0), r30 = MedianRmse(e, c30), r60 = MedianRmse(e, c60);
  EXPECT_GT(r30, r0);
  EXPECT_GT(r60, r30);
  EXPECT_LT(r30, 0.2);
  EXPECT_LT(r60, 0.5);
}

TEST(Estimators, CommsLatencyIsCompensatedByTreatingLateBearingsAsPastMeasurements) {
  EstimationParams e;
  CommsParams late, late_raw;
  late.latency = 0.2;
  late_raw.latency = 0.2;
  late_raw.stale_compensation = false;
  const double r = MedianRmse(e, late), r_raw = MedianRmse(e, late_raw);
  EXPECT_LT(r, 0.3);
  EXPECT_LT(r, 0.7 * r_raw) << "compensated " << r << " raw " << r_raw;
}

TEST(Estimators, EveryMethodHandlesSensorDropoutAndLatency) {
  PaperSimStreamParams p;
  p.duration = 20;
  p.dropout_probability = 0.3;
  p.sensor_latency = 0.1;
  const auto stream = MakePaperSimStream(p, 9);
  for (const auto& m : kMethods) {
    EstimationParams e;
    e.method = m;
    const StreamErrors err = RunMethod(e, {}, stream, 5.0, 9);
    EXPECT_TRUE(err.finite && err.all_initialised) << m;
    if (m != "plkf") {
      EXPECT_LT(err.position_rmse, 0.5) << m;
    }
  }
}

TEST(Estimators, SameSeedGivesIdenticalEstimates) {
  const auto& stream = GetStreams().noisy[0];
  for (const auto& m : kMethods) {
    EstimationParams e;
    e.method = m;
    CommsParams c;
    c.loss_probability = 0.3;  // the comms draws matter
    auto a = MakeEstimationNetwork(e, c, 4), b = MakeEstimationNetwork(e, c, 4), d = MakeEstimationNetwork(e, c, 4);
    std::mt19937_64 ra(42), rb(42), rd(43);
    bool differs = false;
    for (const auto& s : stream) {
      a->Step(s.t, 0.1, s.bearings, ra);
      b->Step(s.t, 0.1, s.bearings, rb);
      d->Step(s.t, 0.1, s.bearings, rd);
      for (int i = 0; i < 4; ++i) {
        ASSERT_EQ(a->Estimate(i), b->Estimate(i)) << m;
        ASSERT_EQ(a->Covariance(i), b->Covariance(i)) << m;
        differs = differs || a->Estimate(i) != d->Estimate(i);
      }
    }
    EXPECT_EQ(a->Stats().messages_dropped, b->Stats().messages_dropped);
    if (m == "stt" || m == "cmkf") {
      EXPECT_TRUE(differs) << m << ": another comms seed should change the losses";
    }
  }
}

TEST(Estimators, LastInputsRecordWhatEachEstimatorConsumed) {
  const auto& stream = GetStreams().noisy[1];
  EstimationParams e;
  auto net = MakeEstimationNetwork(e, {}, 4);
  std::mt19937_64 rng(1);
  for (int k = 0; k < 3; ++k) net->Step(stream[k].t, 0.1, stream[k].bearings, rng);
  for (int i = 0; i < 4; ++i) {
    const EstimatorInputs& in = net->LastInputs(i);
    EXPECT_EQ(in.t, stream[2].t);
    EXPECT_EQ(in.own.g_W, stream[2].bearings[i].g_W);
    ASSERT_EQ(in.received.size(), 1u);
    EXPECT_EQ(in.received[0].sender, (i + 1) % 4);  // ring of one: i hears i + 1
    EXPECT_EQ(in.received[0].bearing.g_W, stream[2].bearings[(i + 1) % 4].g_W);
    EXPECT_TRUE(in.received[0].prior_valid);
  }
}

TEST(Estimators, InitialisesByTriangulationOnTheFirstStep) {
  PaperSimStreamParams p;
  p.bearing_sigma = 0;
  const auto stream = MakePaperSimStream(p, 1);
  auto net = MakeEstimationNetwork({}, {}, 4);
  std::mt19937_64 rng(1);
  for (int i = 0; i < 4; ++i) EXPECT_FALSE(net->Initialised(i));
  net->Step(0, 0.1, stream[0].bearings, rng);
  for (int i = 0; i < 4; ++i) {
    EXPECT_TRUE(net->Initialised(i));
    EXPECT_TRUE(net->LastInputs(i).initialised_now);
    EXPECT_LT((net->Estimate(i).head<3>() - stream[0].target.p_W).norm(), 1e-9);
  }
  // plkf hears nobody: it starts from the prior along its own bearing.
  EstimationParams pl;
  pl.method = "plkf";
  auto lone = MakeEstimationNetwork(pl, {}, 4);
  lone->Step(0, 0.1, stream[0].bearings, rng);
  const Bearing& b = stream[0].bearings[0];
  EXPECT_LT((lone->Estimate(0).head<3>() - (b.p_W + pl.init.prior_range * b.g_W)).norm(), 1e-12);
}

TEST(Estimators, FallsBackToThePriorWhenNoMessageEverArrives) {
  const auto& stream = GetStreams().noisy[2];
  EstimationParams e;
  e.init.triangulation_timeout = 1.0;
  CommsParams dead;
  dead.loss_probability = 1.0;
  auto net = MakeEstimationNetwork(e, dead, 4);
  std::mt19937_64 rng(1);
  for (std::size_t k = 0; k < stream.size(); ++k) {
    net->Step(stream[k].t, 0.1, stream[k].bearings, rng);
    for (int i = 0; i < 4; ++i) EXPECT_EQ(net->Initialised(i), stream[k].t >= 1.0 - 1e-9) << "t = " << stream[k].t;
  }
  e.init.triangulation_timeout = 0;  // wait forever
  auto waiting = MakeEstimationNetwork(e, dead, 4);
  for (const auto& s : stream) waiting->Step(s.t, 0.1, s.bearings, rng);
  for (int i = 0; i < 4; ++i) EXPECT_FALSE(waiting->Initialised(i));
}

// ---------------------------------------------------------------------------------------------
// Comms

TEST(Comms, TopologiesGiveTheDocumentedNeighbours) {
  CommsParams c;
  auto g = BuildCommsGraph(c, 4);
  EXPECT_EQ(g, (std::vector<std::vector<int>>{{1}, {2}, {3}, {0}}));
  c.ring_neighbours = 2;
  g = BuildCommsGraph(c, 5);
  EXPECT_EQ(g[0], (std::vector<int>{1, 4}));
  EXPECT_EQ(g[3], (std::vector<int>{4, 2}));
  c.ring_neighbours = 10;  // capped at n - 1
  EXPECT_EQ(BuildCommsGraph(c, 3)[0].size(), 2u);
  c.topology = "complete";
  EXPECT_EQ(BuildCommsGraph(c, 3), (std::vector<std::vector<int>>{{1, 2}, {0, 2}, {0, 1}}));
  c.topology = "listed";
  c.neighbours = {{2}, {}, {0, 1}};
  EXPECT_EQ(BuildCommsGraph(c, 3), c.neighbours);
}

TEST(Comms, CountsRateLatencyAndLoss) {
  CommsParams c;
  c.topology = "complete";
  c.rate_hz = 5;      // every other step of 0.1 s
  c.latency = 0.25;
  CommsNetwork net(c, 4);
  std::vector<EstimateMessage> out(4);
  for (int j = 0; j < 4; ++j) out[j].sender = j;
  std::mt19937_64 rng(1);
  std::vector<int> arrivals;
  for (int k = 0; k < 10; ++k) {
    const double t = 0.1 * k;
    for (auto& m : out) m.t_sent = t;
    net.Broadcast(t, out, rng);
    const auto got = net.Receive(0, t);
    for (const auto& m : got) EXPECT_NEAR(t - m.t_sent, 0.3, 1e-9);  // 0.25 s, seen at the next step
    arrivals.push_back(static_cast<int>(got.size()));
  }
  // Broadcasts at k = 0, 2, 4, 6, 8; each reaches pursuer 0 from its 3 neighbours 3 steps later.
  EXPECT_EQ(arrivals, (std::vector<int>{0, 0, 0, 3, 0, 3, 0, 3, 0, 3}));
  EXPECT_EQ(net.Stats().messages_sent, 5 * 12);
  EXPECT_EQ(net.Stats().bytes_sent, 5 * 12 * EstimateMessage::kWireBytes);
  EXPECT_EQ(net.Stats().messages_dropped, 0);

  CommsParams lossy;
  lossy.topology = "complete";
  lossy.loss_probability = 0.3;
  CommsNetwork l(lossy, 4);
  const int steps = 2000;
  for (int k = 0; k < steps; ++k) {
    l.Broadcast(0.1 * k, out, rng);
    for (int i = 0; i < 4; ++i) l.Receive(i, 0.1 * k);
  }
  const auto& s = l.Stats();
  EXPECT_EQ(s.messages_sent, steps * 12);
  EXPECT_EQ(s.messages_sent, s.messages_delivered + s.messages_dropped);
  EXPECT_NEAR(s.messages_dropped / double(s.messages_sent), 0.3, 4 * std::sqrt(0.21 / s.messages_sent));
}

TEST(Comms, EstimationNetworkTrafficOfThePaperRing) {
  const auto& stream = GetStreams().noisy[0];
  auto net = MakeEstimationNetwork({}, {}, 4);
  std::mt19937_64 rng(1);
  for (const auto& s : stream) net->Step(s.t, 0.1, s.bearings, rng);
  EXPECT_EQ(net->Stats().messages_sent, static_cast<std::int64_t>(stream.size()) * 4);
  EXPECT_EQ(net->Stats().messages_delivered, net->Stats().messages_sent);
  EstimationParams pl;
  pl.method = "plkf";
  auto lone = MakeEstimationNetwork(pl, {}, 4);
  for (const auto& s : stream) lone->Step(s.t, 0.1, s.bearings, rng);
  EXPECT_EQ(lone->Stats().messages_sent, 0);
}

// ---------------------------------------------------------------------------------------------
// Config

std::string ErrorKey(const std::string& yaml, int n_pursuers = 4) {
  try {
    const auto c = ReadConfig<EstimationStackConfig>(YAML::Load(yaml));
    MakeEstimationNetwork(c.estimation, c.comms, n_pursuers);
    MakeBearingSensor(c.sensing, 0);
  } catch (const ConfigError& e) {
    return e.key();
  }
  return "(no error)";
}

TEST(Config, BadValuesNameTheKey) {
  EXPECT_EQ(ErrorKey("{}"), "(no error)");
  EXPECT_EQ(ErrorKey("sensing: {noise_sigma: -0.01}"), "sensing.noise_sigma");
  EXPECT_EQ(ErrorKey("sensing: {dropout_probability: 1.5}"), "sensing.dropout_probability");
  EXPECT_EQ(ErrorKey("sensing: {latency: -1}"), "sensing.latency");
  EXPECT_EQ(ErrorKey("sensing: {fov: square}"), "sensing.fov");
  EXPECT_EQ(ErrorKey("sensing: {model: lidar}"), "sensing.model");
  EXPECT_EQ(ErrorKey("sensing: {model: vision}"), "sensing.model");  // no vision factory here
  EXPECT_EQ(ErrorKey("comms: {loss_probability: 1.2}"), "comms.loss_probability");
  EXPECT_EQ(ErrorKey("comms: {latency: -0.1}"), "comms.latency");
  EXPECT_EQ(ErrorKey("comms: {rate_hz: -5}"), "comms.rate_hz");
  EXPECT_EQ(ErrorKey("comms: {topology: star}"), "comms.topology");
  EXPECT_EQ(ErrorKey("comms: {ring_neighbours: 0}"), "comms.ring_neighbours");
  EXPECT_EQ(ErrorKey("comms: {topology: listed, neighbours: [[1], [2], [3], [4]]}"), "comms.neighbours");
  EXPECT_EQ(ErrorKey("comms: {topology: listed, neighbours: [[1], [2], [3], [-1]]}"), "comms.neighbours");
  EXPECT_EQ(ErrorKey("comms: {topology: listed, neighbours: [[1], [2], [3]]}"), "comms.neighbours");
  EXPECT_EQ(ErrorKey("comms: {topology: listed, neighbours: [[0], [2], [3], [0]]}"), "comms.neighbours");
  EXPECT_EQ(ErrorKey("comms: {topology: listed}"), "comms.neighbours");
  EXPECT_EQ(ErrorKey("comms: {neighbours: [1, 2]}"), "comms.neighbours");
  EXPECT_EQ(ErrorKey("comms: {topology: listed, neighbours: [[1, 3], [2], [3], [0]]}"), "(no error)");
  EXPECT_EQ(ErrorKey("estimation: {method: ukf}"), "estimation.method");
  EXPECT_EQ(ErrorKey("estimation: {bearing_sigma: 0}"), "estimation.bearing_sigma");
  EXPECT_EQ(ErrorKey("estimation: {stt: {gamma1: -8}}"), "estimation.stt.gamma1");
  EXPECT_EQ(ErrorKey("estimation: {stt: {prediction: matlab}}"), "estimation.stt.prediction");
  EXPECT_EQ(ErrorKey("estimation: {stt: {r_weight: -1}}"), "estimation.stt.r_weight");
  EXPECT_EQ(ErrorKey("estimation: {init: {mode: guess}}"), "estimation.init.mode");
  EXPECT_EQ(ErrorKey("estimation: {stt: {gama1: 8}}"), "estimation.stt.gama1");  // unknown key
}

TEST(Config, AdjacencyListRoundTripsThroughYaml) {
  EstimationStackConfig c;
  c.comms.topology = "listed";
  c.comms.neighbours = {{1, 3}, {}, {0}, {2, 1}};
  const auto back = ReadConfig<EstimationStackConfig>(YAML::Load(ToYaml(c)));
  EXPECT_EQ(back.comms.neighbours, c.comms.neighbours);
  EXPECT_EQ(FormatValue(c.comms.neighbours), "[[1, 3], [], [0], [2, 1]]");
}

}  // namespace
}  // namespace netcatch::pursuit
