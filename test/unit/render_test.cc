// render/: camera geometry (projection and back-projection), ground-truth boxes against the pixels
// actually drawn, determinism and a golden image (both backends), the detector on sky and ground at
// stated ranges, the global-local search, neighbour elimination and the bearing pipeline.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <random>
#include <sstream>

#include <Eigen/Geometry>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "netcatch/core/output.h"
#include "netcatch/render/detector.h"
#include "netcatch/render/neighbours.h"
#include "netcatch/render/renderer.h"
#include "netcatch/render/vision_pipeline.h"
#include "netcatch/render/vision_scenes.h"

namespace netcatch::render {
namespace {

constexpr double kDeg = M_PI / 180.0;

Eigen::Matrix3d RandomRotation(std::mt19937_64& rng) {
  std::normal_distribution<double> n;
  return Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized().toRotationMatrix();
}

// --- geometry --------------------------------------------------------------------------------
TEST(Camera, ProjectionAndBackProjectionRoundTrip) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 200; ++trial) {
    Intrinsics K;
    K.width = 1000;
    K.height = 700;
    K.fx = 800 + 400 * u(rng);
    K.fy = K.fx * (1 + 0.1 * u(rng));
    K.cx = 500 + 20 * u(rng);
    K.cy = 350 + 20 * u(rng);
    CameraPose cam{RandomRotation(rng), Eigen::Vector3d(10 * u(rng), 10 * u(rng), 10 * u(rng))};
    // A world point in front of the camera.
    const Eigen::Vector3d p_C(3 * u(rng), 3 * u(rng), 5 + 4 * (1 + u(rng)));
    const Eigen::Vector3d p_W = cam.R_WC * p_C + cam.p_WCam;
    const auto px = Project(K, cam, p_W);
    ASSERT_TRUE(px.has_value());
    // Independent pinhole formula: x = fx X / Z + cx.
    EXPECT_NEAR(px->x(), K.fx * p_C.x() / p_C.z() + K.cx, 1e-9);
    EXPECT_NEAR(px->y(), K.fy * p_C.y() / p_C.z() + K.cy, 1e-9);
    // Back-projection gives the unit direction camera -> point (world).
    const Eigen::Vector3d g = PixelBearing(K, cam, *px);
    EXPECT_NEAR(g.norm(), 1.0, 1e-12);
    EXPECT_LT((g - (p_W - cam.p_WCam).normalized()).norm(), 1e-12);
    // And projecting any point along the bearing lands on the same pixel.
    const auto px2 = Project(K, cam, cam.p_WCam + 37.0 * g);
    ASSERT_TRUE(px2.has_value());
    EXPECT_LT((*px2 - *px).norm(), 1e-8);
    // K^-1 is the inverse of K.
    EXPECT_LT((K.K() * K.KInverse() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
    // Behind the camera: no pixel.
    EXPECT_FALSE(Project(K, cam, cam.R_WC * Eigen::Vector3d(0, 0, -1) + cam.p_WCam).has_value());
  }
}

TEST(Camera, LookRotationIsAnOpticalFrameWithZeroRoll) {
  for (const Eigen::Vector3d& f : {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(1, 2, 0.5), Eigen::Vector3d(-1, 0.3, -2)}) {
    const Eigen::Matrix3d R = LookRotation(f);
    EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 1e-12);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
    EXPECT_LT((R.col(2) - f.normalized()).norm(), 1e-12);  // z forward
    EXPECT_NEAR(R.col(0).z(), 0.0, 1e-12);                  // x right is horizontal (roll 0)
    EXPECT_LT(R.col(1).z(), 0.0);                           // y points down
  }
  // GimbalRotation(yaw 90 deg, pitch 0) looks north with x pointing east... right of north is east.
  const Eigen::Matrix3d R = GimbalRotation(M_PI / 2, 0);
  EXPECT_LT((R.col(2) - Eigen::Vector3d::UnitY()).norm(), 1e-12);
  EXPECT_LT((R.col(0) - Eigen::Vector3d::UnitX()).norm(), 1e-12);
  // p_WCam = p_WB + R_WB dp_cam^B
  const Eigen::Matrix3d R_WB = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_LT((CameraCentre({1, 2, 3}, R_WB, {0.2, 0, -0.1}) - Eigen::Vector3d(1, 2.2, 2.9)).norm(), 1e-12);
}

// --- rendering -------------------------------------------------------------------------------
RenderConfig Cfg(const char* backend = "osmesa") {
  RenderConfig c;
  c.backend = backend;
  return c;
}

// A camera at altitude looking at a target at `range` along (az, el), with the target offset in
// the image by (ox, oy) rad.
struct Shot {
  SceneSnapshot scene;
  CameraPose cam;
};
Shot LookAtTarget(double range, double el_deg, double az_deg = 30, double ox = 0, double oy = 0, double cam_z = 30) {
  Shot s;
  s.cam.p_WCam = {0, 0, cam_z};
  const Eigen::Vector3d los(std::cos(el_deg * kDeg) * std::cos(az_deg * kDeg),
                            std::cos(el_deg * kDeg) * std::sin(az_deg * kDeg), std::sin(el_deg * kDeg));
  s.scene.target.p_W = s.cam.p_WCam + range * los;
  s.scene.target.R_WB = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                        Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  s.cam.R_WC = LookRotation(LookRotation(los) * Eigen::Vector3d(std::tan(ox), std::tan(oy), 1));
  return s;
}

// Pixels where two images differ: their bounding box [i0, i1] x [j0, j1] (inclusive), or empty.
cv::Rect DiffBox(const Image& a, const Image& b) {
  cv::Mat d;
  cv::absdiff(AsMat(a), AsMat(b), d);
  cv::Mat g;
  cv::cvtColor(d, g, cv::COLOR_RGB2GRAY);
  std::vector<cv::Point> pts;
  cv::findNonZero(g > 0, pts);
  return pts.empty() ? cv::Rect() : cv::boundingRect(pts);
}

TEST(Renderer, TruthBoxMatchesTheDrawnPixels) {
  auto r = MakeRenderer(Cfg());
  const Intrinsics K = Intrinsics::FromHorizontalFov(640, 480, 40 * kDeg);
  int checked = 0;
  double mean_x = 0, mean_y = 0, shift_x = 0, shift_y = 0;
  for (const auto& [range, el, ox, oy] : {std::tuple{6.0, 20.0, 0.05, -0.03}, std::tuple{15.0, -30.0, -0.1, 0.08},
                                          std::tuple{25.0, 35.0, 0.0, 0.0}, std::tuple{9.0, -45.0, 0.12, 0.1}}) {
    Shot s = LookAtTarget(range, el, 30, ox, oy);
    const Frame with = r->Render(s.scene, K, s.cam);
    SceneSnapshot empty = s.scene;
    empty.target.p_W = s.cam.p_WCam - 50 * s.cam.R_WC.col(2);  // behind the camera
    const Frame without = r->Render(empty, K, s.cam);
    const ObjectTruth& t = with.truth.front();
    ASSERT_TRUE(t.visible && t.in_front);
    const cv::Rect d = DiffBox(with.image, without.image);
    ASSERT_GT(d.area(), 0);
    // Pixel i is drawn when its centre (x = i) lies inside a triangle: the drawn pixels' extent
    // [i0 - 0.5, i1 + 0.5] equals the projected box to within a pixel.
    EXPECT_NEAR(d.x - 0.5, t.box.x0, 1.0) << range;
    EXPECT_NEAR(d.x + d.width - 0.5, t.box.x1, 1.0) << range;
    EXPECT_NEAR(d.y - 0.5, t.box.y0, 1.0) << range;
    EXPECT_NEAR(d.y + d.height - 0.5, t.box.y1, 1.0) << range;
    // Without a systematic shift: edges inside the box by a fraction of a pixel on average.
    mean_x += (d.x - 0.5 - t.box.x0) - (d.x + d.width - 0.5 - t.box.x1);
    mean_y += (d.y - 0.5 - t.box.y0) - (d.y + d.height - 0.5 - t.box.y1);
    shift_x += (d.x - 0.5 - t.box.x0) + (d.x + d.width - 0.5 - t.box.x1);
    shift_y += (d.y - 0.5 - t.box.y0) + (d.y + d.height - 0.5 - t.box.y1);
    ++checked;
  }
  EXPECT_EQ(checked, 4);
  // A half-pixel error of the projection (pixel centres vs corners) would move every edge by 0.5.
  EXPECT_LT(std::abs(shift_x / (2 * checked)), 0.25);
  EXPECT_LT(std::abs(shift_y / (2 * checked)), 0.25);
  EXPECT_LT(std::abs(mean_x / (2 * checked)), 0.4);
  EXPECT_LT(std::abs(mean_y / (2 * checked)), 0.4);
}

TEST(Renderer, TruthBoxIsClippedAndFlagsObjectsBehind) {
  const Intrinsics K = Intrinsics::FromHorizontalFov(640, 480, 40 * kDeg);
  const std::vector<Eigen::Vector3d> cube = {{-1, -1, -1}, {1, 1, 1}, {1, -1, 1}, {-1, 1, -1}};
  SceneSnapshot scene;
  CameraPose cam;  // identity: looking along world x... optical z = world z here
  scene.target.p_W = {0, 0, 10};
  scene.pursuers.push_back({});
  scene.pursuers[0].p_W = {0, 0, -10};  // behind
  auto t = GroundTruthBoxes(K, cam, scene, cube, cube, 0.05);
  ASSERT_EQ(t.size(), 2u);
  EXPECT_TRUE(t[0].visible);
  EXPECT_NEAR(t[0].box.x0, K.cx - K.fx / 9, 1e-9);  // vertex (-1, ., -1) at depth 9
  EXPECT_NEAR(t[0].box.x1, K.cx + K.fx / 11, 1e-9);  // farthest face at z = 11
  EXPECT_FALSE(t[1].in_front);
  EXPECT_FALSE(t[1].visible);
  // Partly outside the image: clipped to [-0.5, W - 0.5].
  scene.target.p_W = {4, 0, 10};
  t = GroundTruthBoxes(K, cam, scene, cube, cube, 0.05);
  EXPECT_TRUE(t[0].visible);
  EXPECT_DOUBLE_EQ(t[0].box.x1, K.width - 0.5);
  EXPECT_GT(t[0].box_unclipped.x1, K.width - 0.5);
}

// A small fixed scene: sky, clouds, ground, the target and a pursuer.
Frame FixedScene(Renderer& r) {
  const Intrinsics K = Intrinsics::FromHorizontalFov(160, 120, 50 * kDeg);
  Shot s = LookAtTarget(8, 5, 30, 0.1, 0.05, 6);
  BodyPose p;
  p.p_W = s.cam.p_WCam + 12 * (s.cam.R_WC * Eigen::Vector3d(-0.25, 0.05, 1).normalized());
  s.scene.pursuers.push_back(p);
  return r.Render(s.scene, K, s.cam);
}

// core's WritePng (the netcatch program's only PNG writer) against an independent decoder, OpenCV's
// libpng reader: grey, RGB and RGBA images of odd sizes, from a padded buffer (stride), come back
// byte for byte; bad sizes and channel counts are refused.
TEST(Png, WritePngRoundTripsThroughOpenCvsDecoder) {
  const std::string dir = (std::filesystem::temp_directory_path() / ("netcatch_png_" + std::to_string(::getpid()))).string();
  std::filesystem::create_directories(dir);
  std::mt19937_64 rng(7);
  for (const int channels : {1, 3, 4}) {
    for (const auto& [w, h] : {std::pair{1, 1}, {17, 5}, {160, 121}}) {
      const std::size_t stride = static_cast<std::size_t>(w * channels + 3);  // padded rows
      std::vector<unsigned char> buf(stride * static_cast<std::size_t>(h), 0xAB);
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w * channels; ++x)  // smooth ramps (compressible) plus noise
          buf[static_cast<std::size_t>(y) * stride + static_cast<std::size_t>(x)] =
              static_cast<unsigned char>((x * 3 + y * 5 + (rng() % 7 == 0 ? rng() : 0)) & 0xFF);
      const std::string path = dir + "/img_" + std::to_string(channels) + "_" + std::to_string(w) + ".png";
      WritePng(path, w, h, channels, buf.data(), stride);
      const cv::Mat m = cv::imread(path, cv::IMREAD_UNCHANGED);
      ASSERT_FALSE(m.empty()) << path;
      ASSERT_EQ(m.cols, w);
      ASSERT_EQ(m.rows, h);
      ASSERT_EQ(m.channels(), channels);
      ASSERT_EQ(m.depth(), CV_8U);
      cv::Mat rgb = m;  // OpenCV returns B G R (A): back to our order
      if (channels == 3) cv::cvtColor(m, rgb, cv::COLOR_BGR2RGB);
      if (channels == 4) cv::cvtColor(m, rgb, cv::COLOR_BGRA2RGBA);
      int wrong = 0;
      for (int y = 0; y < h; ++y)
        wrong += std::memcmp(rgb.ptr(y), buf.data() + static_cast<std::size_t>(y) * stride,
                             static_cast<std::size_t>(w * channels)) != 0;
      EXPECT_EQ(wrong, 0) << channels << " channels, " << w << " x " << h;
    }
  }
  const unsigned char px[4] = {0, 0, 0, 0};
  EXPECT_THROW(WritePng(dir + "/bad.png", 0, 1, 3, px), std::invalid_argument);
  EXPECT_THROW(WritePng(dir + "/bad.png", 1, 1, 2, px), std::invalid_argument);
  EXPECT_THROW(WritePng(dir + "/bad.png", 2, 1, 1, px, 1), std::invalid_argument);
  EXPECT_FALSE(std::filesystem::exists(dir + "/bad.png"));
  EXPECT_THROW(WritePng(dir + "/no/such/folder/x.png", 1, 1, 1, px), std::runtime_error);
  std::filesystem::remove_all(dir);
}

void CompareWithGolden(const char* backend) {
  auto r = MakeRenderer(Cfg(backend));
  const Frame f = FixedScene(*r);
  const Frame g = FixedScene(*r);
  ASSERT_EQ(f.image.rgb, g.image.rgb) << "renders are not deterministic";
  const std::string golden = std::string(NETCATCH_TEST_GOLDEN_DIR) + "/render_fixed_160x120.png";
  cv::Mat bgr;
  cv::cvtColor(AsMat(f.image), bgr, cv::COLOR_RGB2BGR);
  if (std::getenv("NETCATCH_REGEN_GOLDEN")) {
    // Regeneration is not a check: write the file and report the test as skipped (never passed).
    ASSERT_TRUE(cv::imwrite(golden, bgr)) << golden;
    GTEST_SKIP() << "regenerated " << golden << " (" << backend << "): review the image, then rerun without "
                 << "NETCATCH_REGEN_GOLDEN";
  }
  const cv::Mat ref = cv::imread(golden, cv::IMREAD_COLOR);
  ASSERT_FALSE(ref.empty()) << golden;
  ASSERT_EQ(ref.size(), bgr.size());
  cv::Mat d;
  cv::absdiff(ref, bgr, d);
  double max_diff = 0;
  cv::minMaxLoc(d.reshape(1), nullptr, &max_diff);
  const double mean_diff = cv::mean(d)[0];
  // Within a small per-pixel tolerance (room for another llvmpipe build's rounding).
  EXPECT_LE(max_diff, 6) << backend;
  EXPECT_LE(mean_diff, 0.5) << backend;
  // The scene is not trivially empty: the target and the pursuer are in it.
  ASSERT_EQ(f.truth.size(), 2u);
  EXPECT_TRUE(f.truth[0].visible);
  EXPECT_TRUE(f.truth[1].visible);
}

TEST(Renderer, GoldenImageOsmesa) { CompareWithGolden("osmesa"); }
TEST(Renderer, GoldenImageEgl) { CompareWithGolden("egl"); }

// Several renderers of one backend live side by side, and one's end does not break another.
TEST(Renderer, RenderersOfOneBackendCoexist) {
  for (const char* backend : {"osmesa", "egl"}) {
    auto a = MakeRenderer(Cfg(backend));
    const Frame fa = FixedScene(*a);
    {
      auto b = MakeRenderer(Cfg(backend));
      EXPECT_EQ(FixedScene(*b).image.rgb, fa.image.rgb) << backend;
    }
    EXPECT_EQ(FixedScene(*a).image.rgb, fa.image.rgb) << backend;
  }
}

TEST(Renderer, BadMeshAndBackendNameTheKey) {
  RenderConfig c;
  c.target_mesh = "meshes/no_such_mesh.obj";
  try {
    MakeRenderer(c);
    FAIL() << "no error for a missing mesh";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "render.target_mesh");
  }
}

// Issue 13: the largest image the context reports (MaxImageSide) is what it draws: a frame that
// wide renders, one pixel wider is what the frame buffer refuses; CheckImageSize refuses the
// camera above it naming camera.width / camera.height (fuzz_cli.py: width 1e5 was exit 1).
TEST(Renderer, TheLargestImageSideIsWhatTheContextDraws) {
  auto r = MakeRenderer(Cfg());
  const int max = r->MaxImageSide();
  ASSERT_GE(max, 4096) << r->Description();
  Shot s = LookAtTarget(8, 5, 30, 0.1, 0.05, 6);
  const Frame f = r->Render(s.scene, Intrinsics::FromHorizontalFov(max, 16, 50 * kDeg), s.cam);
  EXPECT_EQ(f.image.width, max);
  EXPECT_THROW(r->Render(s.scene, Intrinsics::FromHorizontalFov(max + 1, 16, 50 * kDeg), s.cam), std::runtime_error);
  CameraConfig c;
  c.width = max;
  EXPECT_NO_THROW(CheckImageSize(*r, c, "camera"));
  for (const bool wide : {true, false}) {
    CameraConfig big;
    (wide ? big.width : big.height) = max + 1;
    try {
      CheckImageSize(*r, big, "camera");
      ADD_FAILURE() << "no error for a side of " << max + 1;
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.key(), wide ? "camera.width" : "camera.height");
      EXPECT_NE(std::string(e.what()).find("must be <= " + std::to_string(max) + " px"), std::string::npos) << e.what();
    }
  }
}

// --- detection -------------------------------------------------------------------------------
bool Matches(const PixelBox& d, const PixelBox& t) { return IoU(d, t) >= 0.5; }

// The zoom camera finds the target against the sky and the ground at 10, 30 and 60 m, with a box
// within a couple of pixels of the truth and nothing else reported.
TEST(Detector, FindsTheTargetOnSkyAndGroundAtStatedRanges) {
  auto r = MakeRenderer(Cfg());
  CameraConfig cc;  // 1280x720, 30 deg
  const Intrinsics K = cc.Resolve();
  DetectorConfig dc;
  ClassicalDetector det(dc);
  for (double el : {25.0, -35.0})  // sky, ground
    for (double range : {10.0, 30.0, 60.0}) {
      const Shot s = LookAtTarget(range, el, 60, 0.04, -0.02);
      const Frame f = r->Render(s.scene, K, s.cam);
      const ObjectTruth& t = f.truth.front();
      ASSERT_TRUE(t.visible);
      const std::vector<Detection> d = det.Detect(AsMat(f.image));
      ASSERT_EQ(d.size(), 1u) << "el " << el << " range " << range;
      EXPECT_TRUE(Matches(d[0].box, t.box)) << "el " << el << " range " << range;
      EXPECT_NEAR(d[0].box.cx(), t.box.cx(), 2.0) << "el " << el << " range " << range;
      EXPECT_NEAR(d[0].box.cy(), t.box.cy(), 2.0) << "el " << el << " range " << range;
      // The local window around the target finds it too.
      const cv::Rect roi(int(t.box.cx()) - 160, int(t.box.cy()) - 160, 320, 320);
      const std::vector<Detection> dl = det.Detect(AsMat(f.image), roi);
      ASSERT_EQ(dl.size(), 1u);
      EXPECT_NEAR(dl[0].box.cx(), d[0].box.cx(), 1.0);
    }
}

TEST(Detector, GlobalLocalSearch) {
  DetectorConfig dc;
  dc.max_misses = 2;
  GlobalLocalTracker tr(dc);
  EXPECT_EQ(tr.NextRoi(1280, 720), cv::Rect(0, 0, 1280, 720));
  Detection a;
  a.box = {1200, 20, 1210, 30};
  a.score = 0.5;
  Detection b;
  b.box = {600, 300, 610, 310};
  b.score = 0.9;
  auto c = tr.Update({a, b});  // global: best score
  ASSERT_TRUE(c);
  EXPECT_DOUBLE_EQ(c->box.x0, 600);
  EXPECT_EQ(tr.NextRoi(1280, 720), cv::Rect(445, 145, 320, 320));  // centred on (605, 305)
  b.box = {640, 300, 650, 310};
  a.box = {600, 280, 610, 290};
  a.score = 0.1;
  c = tr.Update({b, a});  // local: nearest to the last detection, not the best score
  EXPECT_DOUBLE_EQ(c->box.x0, 600);
  // Near the border the window stays inside the image.
  Detection e;
  e.box = {1270, 710, 1275, 715};
  tr.Update({e});
  EXPECT_EQ(tr.NextRoi(1280, 720), cv::Rect(960, 400, 320, 320));
  // max_misses = 2: two misses keep the local window, the third returns to the global search.
  EXPECT_FALSE(tr.Update({}));
  EXPECT_FALSE(tr.Update({}));
  EXPECT_TRUE(tr.local());
  EXPECT_FALSE(tr.Update({}));
  EXPECT_FALSE(tr.local());
  EXPECT_EQ(tr.NextRoi(1280, 720), cv::Rect(0, 0, 1280, 720));
}

// A pursuer beside the target: both are detected; with the pursuer's position received over comms
// (with an error) its detection is removed and the target's is kept.
TEST(Neighbours, EliminationRemovesAPursuerBesideTheTarget) {
  auto r = MakeRenderer(Cfg());
  CameraConfig cc;
  const Intrinsics K = cc.Resolve();
  for (double el : {20.0, -30.0}) {
    Shot s = LookAtTarget(25, el, 10);
    BodyPose p;
    p.p_W = s.scene.target.p_W + 2.2 * s.cam.R_WC.col(0) + 0.5 * s.cam.R_WC.col(1);  // 2.2 m to the right
    s.scene.pursuers.push_back(p);
    const Frame f = r->Render(s.scene, K, s.cam);
    ASSERT_TRUE(f.truth[0].visible && f.truth[1].visible);
    ClassicalDetector det{DetectorConfig{}};
    const std::vector<Detection> d = det.Detect(AsMat(f.image));
    // The pursuer (about 100 px) may come as more than one box (rotor discs apart from the body).
    auto inside = [](const PixelBox& b, const PixelBox& t) {
      return b.x0 >= t.x0 - 2 && b.x1 <= t.x1 + 2 && b.y0 >= t.y0 - 2 && b.y1 <= t.y1 + 2;
    };
    int on_target = 0, on_pursuer = 0;
    for (const Detection& x : d) {
      on_target += Matches(x.box, f.truth[0].box);
      on_pursuer += inside(x.box, f.truth[1].box);
    }
    ASSERT_EQ(on_target, 1) << el;
    ASSERT_GE(on_pursuer, 1) << el;
    std::ostringstream boxes;
    for (const Detection& x : d) boxes << " (" << x.box.x0 << ", " << x.box.y0 << ", " << x.box.x1 << ", " << x.box.y1 << ")";
    ASSERT_EQ(on_target + on_pursuer, static_cast<int>(d.size())) << el << ": a detection on neither:" << boxes.str();
    NeighbourConfig nc;
    std::vector<Detection> removed;
    const Eigen::Vector3d heard = p.p_W + Eigen::Vector3d(0.15, -0.1, 0.1);  // comms position error
    const std::vector<Detection> kept = EliminateNeighbours(d, K, s.cam, {heard}, nc, &removed);
    ASSERT_EQ(kept.size(), 1u) << el;
    EXPECT_TRUE(Matches(kept[0].box, f.truth[0].box));
    EXPECT_EQ(static_cast<int>(removed.size()), on_pursuer);
    for (const Detection& x : removed) EXPECT_TRUE(inside(x.box, f.truth[1].box));
    // The projected neighbour (K g / e3^T g) lies inside the pursuer's truth box.
    const NeighbourProjection np = ProjectNeighbour(K, s.cam, p.p_W, nc);
    EXPECT_GT(np.pixel.x(), f.truth[1].box.x0);
    EXPECT_LT(np.pixel.x(), f.truth[1].box.x1);
    EXPECT_GT(np.pixel.y(), f.truth[1].box.y0);
    EXPECT_LT(np.pixel.y(), f.truth[1].box.y1);
  }
}

TEST(Pipeline, BearingOfTheChosenBoxPointsAtTheTarget) {
  std::shared_ptr<Renderer> r = MakeRenderer(Cfg());
  VisionConfig vc;
  vc.bearing.pixel_noise_px = 0;
  VisionPipeline pipe(vc, r);
  std::mt19937_64 rng(1);
  for (double range : {8.0, 40.0}) {
    Shot s = LookAtTarget(range, 15, 100, 0.05, 0.03);
    BodyPose p;
    p.p_W = s.scene.target.p_W - 0.2 * range * s.cam.R_WC.col(0);  // to the left, in view
    s.scene.pursuers.push_back(p);
    Frame f;
    const VisionMeasurement m = pipe.Measure(s.scene, s.cam, {p.p_W}, rng, &f);
    ASSERT_TRUE(m.valid) << range << " candidates " << m.candidates.size() << " eliminated " << m.eliminated.size()
                         << " target box " << f.truth[0].box.x0 << " " << f.truth[0].box.y0 << " pursuer visible "
                         << f.truth[1].visible;
    EXPECT_EQ(m.eliminated.size(), 1u);
    const Eigen::Vector3d g_true = (s.scene.target.p_W - s.cam.p_WCam).normalized();
    const Eigen::Vector3d g_box = PixelBearing(pipe.intrinsics(), s.cam, {f.truth[0].box.cx(), f.truth[0].box.cy()});
    // Within 1.5 px (zoom camera: fx = 2389 px) of the bearing of the truth box's centre, and
    // within a tenth of the target's size of the direction to its centre of mass.
    EXPECT_LT(std::acos(std::min(1.0, g_box.dot(m.g_W))), 1.5 / pipe.intrinsics().fx)
        << range << ": box " << m.detection.box.x0 << " " << m.detection.box.y0 << " " << m.detection.box.x1 << " "
        << m.detection.box.y1 << " level " << m.detection.level << ", truth " << f.truth[0].box.x0 << " "
        << f.truth[0].box.y0 << " " << f.truth[0].box.x1 << " " << f.truth[0].box.y1;
    EXPECT_LT(std::acos(std::min(1.0, g_true.dot(m.g_W))), 0.032 / range) << range;
    EXPECT_LT((m.p_WCam - s.cam.p_WCam).norm(), 1e-12);
    pipe.Reset();
  }
}

}  // namespace
}  // namespace netcatch::render
