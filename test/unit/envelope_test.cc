// The flying-envelope model: convex hulls, the paper's static test, the time-of-flight variant and
// the firing dwell, on the corner track of a full-net shot.
#include <gtest/gtest.h>

#include "netcatch/net/envelope.h"
#include "test_util.h"

namespace netcatch {
namespace {

TEST(ConvexPolytope, UnitCubeHull) {
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 8; ++i) pts.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  pts.emplace_back(0.5, 0.5, 0.5);  // an interior point changes nothing
  const ConvexPolytope h = ConvexPolytope::Hull(pts);
  EXPECT_EQ(h.num_faces(), 6u);
  EXPECT_TRUE(h.Contains({0.5, 0.5, 0.5}));
  EXPECT_TRUE(h.Contains({1.0, 1.0, 1.0}, 1e-12));
  EXPECT_FALSE(h.Contains({1.001, 0.5, 0.5}));
  EXPECT_FALSE(h.Contains({0.5, -0.001, 0.5}));
  std::vector<Eigen::Vector3d> flat = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  EXPECT_THROW(ConvexPolytope::Hull(flat), std::invalid_argument);
}

class EnvelopeTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const NetShotConfig cfg = test::Config({"duration=0.5", "solver.method=explicit", "output.rate_hz=1000",
                                            "launch.direction=[1, 0, -1]", "launch.muzzle_position=[5, 2, 30]"});
    shot_ = new NetShotResult(SimulateNet(cfg));
    track_ = new CornerTrack(CornerTrackFromShot(*shot_, cfg.launch));
    model_ = new EnvelopeModel(*track_);
  }
  static void TearDownTestSuite() {
    delete model_;
    delete track_;
    delete shot_;
  }
  static NetShotResult* shot_;
  static CornerTrack* track_;
  static EnvelopeModel* model_;
};
NetShotResult* EnvelopeTest::shot_ = nullptr;
CornerTrack* EnvelopeTest::track_ = nullptr;
EnvelopeModel* EnvelopeTest::model_ = nullptr;

TEST_F(EnvelopeTest, TrackStartsInTheMuzzlePlaneAlongTheAxis) {
  // t = 0: the corners lie in the muzzle plane x_S = 0, symmetric about the axis.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& c : track_->c[0]) {
    EXPECT_NEAR(c.x(), 0.0, 1e-12);
    mean += c / 4;
  }
  EXPECT_LT(mean.norm(), 1e-12);
  // Later the corners advance along +x_S at about the launch speed's axial component.
  const auto& c = track_->c[100];  // t = 0.1 s
  for (const auto& p : c) EXPECT_NEAR(p.x(), 22.0 * std::cos(25 * M_PI / 180) * 0.1, 0.3);
}

TEST_F(EnvelopeTest, OpeningWindowIsPhysical) {
  EXPECT_GT(model_->t_open(), 0.02);
  EXPECT_LT(model_->t_open(), model_->t_close());
  EXPECT_LT(model_->t_close(), 0.5);
}

TEST_F(EnvelopeTest, StaticTestOnAndOffTheAxis) {
  // Where the net is open (about 0.15 s of flight) on the axis: capturable.
  const auto& c = track_->c[static_cast<std::size_t>(0.15 * 1000)];
  const Eigen::Vector3d centre = 0.25 * (c[0] + c[1] + c[2] + c[3]);
  EXPECT_TRUE(model_->CapturableStatic(centre));
  // Just in front of the muzzle (the net still folded): in B, not capturable.
  EXPECT_TRUE(model_->B().Contains({0.3, 0, 0}));
  EXPECT_FALSE(model_->CapturableStatic({0.3, 0, 0}));
  // Far to the side of the open net, or beyond its reach: outside A.
  EXPECT_FALSE(model_->CapturableStatic(centre + Eigen::Vector3d(0, 3.0, 0)));
  EXPECT_FALSE(model_->CapturableStatic({40, 0, 0}));
  EXPECT_FALSE(model_->CapturableStatic({-1, 0, 0}));
}

TEST_F(EnvelopeTest, TimeOfFlightCatchesAHoveringTargetAtTheRightTime) {
  const auto& c = track_->c[150];
  const Eigen::Vector3d centre = 0.25 * (c[0] + c[1] + c[2] + c[3]);
  const double t = model_->CaptureTimeOfFlight(centre, Eigen::Vector3d::Zero());
  EXPECT_NEAR(t, 0.15, 0.01) << "the net reaches a hovering target on its path when its centre does";
  // A target behind the muzzle is never crossed; one beyond the window is not either.
  EXPECT_LT(model_->CaptureTimeOfFlight({-1, 0, 0}, Eigen::Vector3d::Zero()), 0);
  EXPECT_LT(model_->CaptureTimeOfFlight({40, 0, 0}, Eigen::Vector3d::Zero()), 0);
}

TEST_F(EnvelopeTest, TimeOfFlightSeesATargetThatLeavesTheNet) {
  // Statically inside the envelope, but moving sideways at 8 m/s: by the time the net arrives it
  // is metres to the side. The static test fires, the time-of-flight test does not.
  const auto& c = track_->c[150];
  const Eigen::Vector3d centre = 0.25 * (c[0] + c[1] + c[2] + c[3]);
  EXPECT_TRUE(model_->CapturableStatic(centre));
  EXPECT_LT(model_->CaptureTimeOfFlight(centre, Eigen::Vector3d(0, 8.0, 0)), 0);
  // Moving towards the shooter at 3 m/s it is met earlier (x = 3 m at 20 + 3 m/s closing speed),
  // once the net is open; at 8 m/s it would be met before the net opens (t < t_open): no capture.
  const double t = model_->CaptureTimeOfFlight(centre, Eigen::Vector3d(-3.0, 0, 0));
  EXPECT_GT(t, model_->t_open());
  EXPECT_LT(t, 0.15);
  EXPECT_LT(model_->CaptureTimeOfFlight(centre, Eigen::Vector3d(-8.0, 0, 0)), 0);
}

TEST(FireDecisionTest, FiresAfterTheDwellAndResetsOnInterruption) {
  FireDecision f(0.5);
  double t = 0;
  int fired_at = -1;
  for (int k = 0; k <= 100; ++k, t += 0.01) {
    const bool capturable = !(k >= 20 && k < 25);  // interrupted between 0.20 and 0.25 s
    if (f.Update(t, capturable) && fired_at < 0) fired_at = k;
  }
  EXPECT_EQ(fired_at, 75);  // 0.25 s + 0.5 s of uninterrupted capturability
}

}  // namespace
}  // namespace netcatch
