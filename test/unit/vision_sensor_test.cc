// Tests of the vision bearing sensor of the pursuit loop (vision_bridge/vision_sensor.h):
// bearings against the true geometry at 20-40 m, out-of-view frames, latency, the comms-delayed
// neighbour positions, the per-thread renderer, and config errors naming the key.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <thread>

#include <Eigen/Geometry>

#include "netcatch/core/config.h"
#include "netcatch/pursuit/scenario.h"
#include "netcatch/pursuit/sensing.h"
#include "netcatch/render/camera.h"
#include "netcatch/vision_bridge/vision_sensor.h"

namespace {

using netcatch::ConfigError;
using netcatch::pursuit::Bearing;
using netcatch::pursuit::SensingParams;
using netcatch::pursuit::SensorContext;
using netcatch::pursuit::VehicleSnapshot;
using netcatch::vision_bridge::VisionBearingSensor;
namespace vb = netcatch::vision_bridge;
using Vec3 = Eigen::Vector3d;
constexpr double kDeg = std::numbers::pi / 180;

SensingParams VisionParams() {
  SensingParams p;
  p.model = "vision";
  p.latency = 0;
  return p;
}

std::unique_ptr<VisionBearingSensor> MakeSensor(const SensingParams& p) {
  const auto cfg = vb::ResolveVisionConfig(p);
  return std::make_unique<VisionBearingSensor>(p, cfg, vb::ThreadRenderer(cfg.render));
}

// Holds the thread's renderer for a test (sensors made and dropped in a loop then reuse it).
std::shared_ptr<netcatch::render::Renderer> KeepRenderer() {
  return vb::ThreadRenderer(vb::ResolveVisionConfig(VisionParams()).render);
}

// Camera of pursuer 0 at p_cam looking along `axis`; the target at p_T (level, yawed 30 deg);
// pursuers 1, 2 far behind the camera.
SensorContext Context(double t, const Vec3& p_cam, const Vec3& axis, const Vec3& p_T) {
  SensorContext c;
  c.t = t;
  c.self = 0;
  c.p_WCam = p_cam;
  c.R_WC = netcatch::render::LookRotation(axis);
  c.target.p_W = p_T;
  c.target.R_WB = Eigen::AngleAxisd(30 * kDeg, Vec3::UnitZ()).toRotationMatrix();
  VehicleSnapshot self, a, b;
  self.p_W = p_cam - Vec3(0.15, 0, -0.2);
  a.p_W = p_cam - 30 * axis.normalized() + Vec3(5, 0, 0);
  b.p_W = p_cam - 30 * axis.normalized() + Vec3(-5, 0, 0);
  c.pursuers = {self, a, b};
  return c;
}

double Angle(const Vec3& a, const Vec3& b) { return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)); }

// The target in view at 20-40 m, against the sky (camera looking up) and against the ground
// (looking down), a few degrees off the optical axis: valid, within a few mrad of the true bearing
// and 5 mrad of the true bearing, 2 mrad on average (at fx = 554 px, 1 px is 1.8 mrad: the 0.5 px
// box-centre noise per axis plus the whole-pixel box edges of a 2-9 px target; measured: mean
// 1.4 mrad, worst 3.4 mrad over these 18 views).
TEST(VisionSensor, BearingWithinFewMradOfTruthAt20To40m) {
  const auto keep = KeepRenderer();
  const Vec3 p_cam(0, 0, 15);
  int n = 0;
  double sum = 0;
  for (double range : {20.0, 30.0, 40.0}) {
    for (double elevation_deg : {12.0, -25.0}) {  // sky, ground
      for (double azimuth_deg : {0.0, 120.0, 250.0}) {
        auto s = MakeSensor(VisionParams());
        const double az = azimuth_deg * kDeg, el = elevation_deg * kDeg;
        const Vec3 los(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
        const Vec3 p_T = p_cam + range * los;
        // Optical axis 4 deg to the side and 2 deg up of the line of sight.
        const Vec3 axis = Eigen::AngleAxisd(4 * kDeg, Vec3::UnitZ()) *
                          (Eigen::AngleAxisd(-2 * kDeg, los.cross(Vec3::UnitZ()).normalized()) * los);
        std::mt19937_64 rng(n);
        const Bearing b = s->Measure(Context(0, p_cam, axis, p_T), rng);
        SCOPED_TRACE("range " + std::to_string(range) + " elevation " + std::to_string(elevation_deg) +
                     " azimuth " + std::to_string(azimuth_deg));
        ASSERT_TRUE(s->last_frame().truth[0].visible);
        ASSERT_TRUE(b.valid);
        EXPECT_LT(Angle(b.g_W, p_T - p_cam), 5e-3);
        sum += Angle(b.g_W, p_T - p_cam);
        EXPECT_NEAR(b.g_W.norm(), 1.0, 1e-12);
        EXPECT_EQ(b.p_W, p_cam);
        EXPECT_EQ(b.t_measured, 0.0);
        ++n;
      }
    }
  }
  EXPECT_LT(sum / n, 2e-3);
}

// Out of the field of view (60 x 46.8 deg): 35 deg to the side, behind the camera, 30 deg above
// the axis: no target drawn, nothing detected, an invalid bearing.
TEST(VisionSensor, InvalidWhenTargetOutOfView) {
  const auto keep = KeepRenderer();
  const Vec3 p_cam(0, 0, 15), axis(1, 0, 0.2);
  for (const Vec3& dir : {Vec3(std::cos(35 * kDeg), std::sin(35 * kDeg), 0.2), Vec3(-1, 0.1, 0.1),
                          Vec3(std::cos(35 * kDeg), 0, std::sin(35 * kDeg) + 0.2)}) {
    auto s = MakeSensor(VisionParams());
    std::mt19937_64 rng(3);
    for (int k = 0; k < 5; ++k) {  // global search every frame
      const Bearing b = s->Measure(Context(0.1 * k, p_cam, axis, p_cam + 25 * dir.normalized()), rng);
      EXPECT_FALSE(s->last_frame().truth[0].visible);
      EXPECT_FALSE(b.valid);
    }
  }
}

// sensing.latency: a bearing is delivered `latency` after the image, once (the synthetic rule).
TEST(VisionSensor, LatencyDeliversTheEarlierImage) {
  const auto keep = KeepRenderer();
  SensingParams p = VisionParams();
  p.latency = 0.1;
  auto s = MakeSensor(p);
  const Vec3 p_cam(0, 0, 15);
  std::mt19937_64 rng(1);
  const Bearing b0 = s->Measure(Context(0.0, p_cam, Vec3(1, 0, 0.2), p_cam + Vec3(25, 1, 4)), rng);
  EXPECT_FALSE(b0.valid);  // nothing is due in the first 0.1 s
  const Vec3 g0 = s->last().g_W;
  ASSERT_TRUE(s->last().valid);
  const Bearing b1 = s->Measure(Context(0.1, p_cam + Vec3(0, 1, 0), Vec3(1, 0, 0.2), p_cam + Vec3(25, 3, 4)), rng);
  ASSERT_TRUE(b1.valid);
  EXPECT_EQ(b1.t_measured, 0.0);
  EXPECT_EQ(b1.g_W, g0);      // the image of t = 0 ...
  EXPECT_EQ(b1.p_W, p_cam);   // ... taken from where the camera was then
  EXPECT_NE(s->last().g_W, g0);
}

// neighbours: comms = the broadcast positions neighbour_latency old (the start positions until the
// first has arrived), with noise; true = the current positions.
TEST(VisionSensor, NeighbourPositionsAreWhatCommsDelivers) {
  const auto keep = KeepRenderer();
  SensingParams p = VisionParams();
  p.vision.neighbour_latency = 0.2;
  p.vision.neighbour_position_sigma = 0;
  auto s = MakeSensor(p);
  const Vec3 p_cam(0, 0, 15), axis(1, 0, 0.2);
  std::mt19937_64 rng(1);
  std::vector<SensorContext> ctx;
  for (int k = 0; k < 4; ++k) {
    ctx.push_back(Context(0.1 * k, p_cam, axis, p_cam + Vec3(25, 1, 4)));
    ctx.back().pursuers[1].p_W += Vec3(k, 0, 0);  // pursuer 1 moves 1 m per step
  }
  s->Measure(ctx[0], rng);  // before the first broadcast is due: the start positions
  ASSERT_EQ(s->last_neighbours().size(), 2u);
  EXPECT_EQ(s->last_neighbours()[0], ctx[0].pursuers[1].p_W);
  s->Measure(ctx[1], rng);
  EXPECT_EQ(s->last_neighbours()[0], ctx[0].pursuers[1].p_W);
  s->Measure(ctx[2], rng);
  ASSERT_EQ(s->last_neighbours().size(), 2u);
  EXPECT_EQ(s->last_neighbours()[0], ctx[0].pursuers[1].p_W);  // sent at t = 0
  EXPECT_EQ(s->last_neighbours()[1], ctx[0].pursuers[2].p_W);
  s->Measure(ctx[3], rng);
  EXPECT_EQ(s->last_neighbours()[0], ctx[1].pursuers[1].p_W);

  p.vision.neighbours = "true";
  auto t = MakeSensor(p);
  t->Measure(ctx[3], rng);
  ASSERT_EQ(t->last_neighbours().size(), 2u);
  EXPECT_EQ(t->last_neighbours()[0], ctx[3].pursuers[1].p_W);

  // With GNSS noise the positions scatter with the configured std.
  p.vision.neighbours = "comms";
  p.vision.neighbour_latency = 0;
  p.vision.neighbour_position_sigma = 0.5;
  auto u = MakeSensor(p);
  double sum2 = 0;
  const int N = 200;
  for (int k = 0; k < N; ++k) {
    u->Measure(ctx[0], rng);
    sum2 += (u->last_neighbours()[0] - ctx[0].pursuers[1].p_W).squaredNorm();
  }
  EXPECT_NEAR(std::sqrt(sum2 / (3 * N)), 0.5, 0.05);
}

// A neighbour beside the target (same range, 1.5 m to the side) is eliminated; the target is kept.
TEST(VisionSensor, EliminatesNeighbourBesideTarget) {
  const auto keep = KeepRenderer();
  SensingParams p = VisionParams();
  p.vision.neighbours = "true";
  auto s = MakeSensor(p);
  const Vec3 p_cam(0, 0, 15);
  const Vec3 p_T = p_cam + Vec3(20, 0, 4);
  SensorContext c = Context(0, p_cam, p_T - p_cam, p_T);
  c.pursuers[1].p_W = p_T + Vec3(0, 2.5, 0);
  std::mt19937_64 rng(2);
  const Bearing b = s->Measure(c, rng);
  ASSERT_TRUE(b.valid);
  EXPECT_LT(Angle(b.g_W, p_T - p_cam), 3e-3);
  EXPECT_FALSE(s->last().eliminated.empty());
}

// The factory registered by RegisterVisionSensor builds one sensor per pursuer; the sensors of a
// thread share that thread's renderer, another thread gets its own.
TEST(VisionSensor, FactoryAndPerThreadRenderer) {
  vb::RegisterVisionSensor();
  const SensingParams p = VisionParams();
  auto a = netcatch::pursuit::MakeBearingSensor(p, 0);
  auto b = netcatch::pursuit::MakeBearingSensor(p, 1);
  ASSERT_NE(dynamic_cast<VisionBearingSensor*>(a.get()), nullptr);
  const auto cfg = vb::ResolveVisionConfig(p);
  auto r1 = vb::ThreadRenderer(cfg.render);
  EXPECT_EQ(r1, vb::ThreadRenderer(cfg.render));
  std::shared_ptr<netcatch::render::Renderer> r2;
  Bearing other;
  std::thread th([&] {
    r2 = vb::ThreadRenderer(cfg.render);
    auto s = MakeSensor(p);
    std::mt19937_64 rng(5);
    other = s->Measure(Context(0, Vec3(0, 0, 15), Vec3(1, 0, 0.2), Vec3(25, 1, 19)), rng);
  });
  th.join();
  EXPECT_NE(r1, r2);
  // Same scene, same seed, another thread and context: the same bearing.
  auto s = MakeSensor(p);
  std::mt19937_64 rng(5);
  const Bearing here = s->Measure(Context(0, Vec3(0, 0, 15), Vec3(1, 0, 0.2), Vec3(25, 1, 19)), rng);
  EXPECT_TRUE(here.valid);
  EXPECT_EQ(here.g_W, other.g_W);
}

// Bad vision keys name the key: schema keys via the scenario reader, the settings file's via the
// bridge (the scenario key first, then the file's own key).
TEST(VisionSensor, ConfigErrorsNameTheKey) {
  auto load = [](std::vector<std::string> ov) {
    return netcatch::pursuit::LoadPursuitScenario("paper_field", ov);
  };
  auto key_of = [&](std::vector<std::string> ov) -> std::string {
    try {
      load(ov);
    } catch (const ConfigError& e) {
      return e.key();
    }
    return "(no error)";
  };
  EXPECT_EQ(key_of({"sensing.vision.camera.width=8"}), "sensing.vision.camera.width");
  EXPECT_EQ(key_of({"sensing.vision.camera.hfov_deg=200"}), "sensing.vision.camera.hfov_deg");
  EXPECT_EQ(key_of({"sensing.vision.neighbours=psychic"}), "sensing.vision.neighbours");
  EXPECT_EQ(key_of({"sensing.vision.pixel_noise_px=-1"}), "sensing.vision.pixel_noise_px");
  EXPECT_EQ(key_of({"sensing.vision.foo=1"}), "sensing.vision.foo");

  SensingParams p = VisionParams();
  p.vision.settings = "scenarios/no_such_file.yaml";
  try {
    vb::ResolveVisionConfig(p);
    ADD_FAILURE() << "no error for a missing settings file";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "sensing.vision.settings");
  }
  const auto dir = std::filesystem::temp_directory_path() / ("vision_sensor_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto file = (dir / "bad.yaml").string();
  std::ofstream(file) << "detector:\n  low_threshold: 50\n";  // above threshold (30)
  p.vision.settings = file;
  try {
    vb::ResolveVisionConfig(p);
    ADD_FAILURE() << "no error for a bad settings file";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "sensing.vision.settings");
    EXPECT_NE(std::string(e.what()).find("detector.low_threshold"), std::string::npos) << e.what();
  }
  // A good settings file is read: vision_wide.yaml's render block (the camera stays the scenario's).
  std::ofstream(file) << "render:\n  sun_elevation_deg: 20\ncamera:\n  width: 1280\n";
  const auto cfg = vb::ResolveVisionConfig(p);
  EXPECT_EQ(cfg.render.sun_elevation_deg, 20);
  EXPECT_EQ(cfg.camera.width, 640);
  std::filesystem::remove_all(dir);
}

}  // namespace
