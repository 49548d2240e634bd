#include "daemon/session/safe/safe_pose_feed.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "vision/synthetic_camera.hpp"

namespace hilstation::daemon {
namespace {

using namespace std::chrono_literals;

struct Feed {
  vision::TableCalibration calibration = vision::nominal_safe_calibration();
  vision::LedMarker marker = vision::default_led_marker();
  SafePoseFeed feed{vision::LedTracker(calibration, marker),
                    controllers::SafePoseEstimator::make(2.0, 0.05).value(), 20.0};
  cv::Mat frame;

  void show(const vision::PlanarPose& pose, timing::TimePoint at, std::optional<std::size_t> missing = {}) {
    vision::SyntheticScene scene;
    scene.missing_led = missing;
    vision::render_leds(calibration, marker, pose, scene, frame);
    feed.on_frame(frame, at);
  }
};

timing::TimePoint at_s(double s) { return timing::TimePoint{std::chrono::nanoseconds(std::llround(s * 1e9))}; }

TEST(SafePoseFeed, TracksAMovingPlatformAndExtrapolatesToTheCycleTime) {
  Feed f;
  // 2 cm/s along X, 0.1 rad/s: after 4 s at 20 Hz the critically damped tracker has no lag.
  for (int k = 0; k <= 80; ++k) {
    const double t = 0.05 * k;
    f.show({0.02 * t, -0.1, 0.1 * t}, at_s(t));
  }
  const auto e = f.feed.latest();
  ASSERT_TRUE(e && e->value.valid);
  EXPECT_EQ(e->value.frames, 81U);
  EXPECT_NEAR(e->value.rate.X_dot_m_s, 0.02, 1e-3);
  EXPECT_NEAR(e->value.rate.theta_rate_rad_s, 0.1, 5e-3);
  const controllers::SafePose ahead = extrapolate(e->value, at_s(4.1));
  EXPECT_NEAR(ahead.X_m, 0.02 * 4.1, 5e-4);
  EXPECT_NEAR(ahead.theta_rad, 0.41, 5e-3);
}

TEST(SafePoseFeed, AFrameWithoutAPoseNeverCorrectsTheEstimateAndKeepsThePoseTime) {
  Feed f;
  for (int k = 0; k <= 20; ++k) f.show({0.1, 0.2, 0.0}, at_s(0.05 * k));
  f.show({0.5, 0.5, 1.0}, at_s(1.05), 1);  // one LED off: too few LEDs, no pose
  const auto e = f.feed.latest();
  ASSERT_TRUE(e);
  EXPECT_EQ(e->value.status, vision::TrackStatus::too_few_leds);
  EXPECT_TRUE(std::isnan(e->value.measured[0]));
  EXPECT_EQ(e->value.pose_time_ns, at_s(1.0).time_since_epoch().count());  // the last good frame
  EXPECT_EQ(e->value.frame_time_ns, at_s(1.05).time_since_epoch().count());
  EXPECT_NEAR(e->value.pose.X_m, 0.1, 1e-3);  // predicted on, not pulled toward (0.5, 0.5)
  EXPECT_EQ(e->value.frames_without_pose, 1U);
}

TEST(SafePoseFeed, TheTrackerKeepsToItsWindowAtRestAndAJumpCountsAFallbackToTheWholeFrame) {
  Feed f;
  for (int k = 0; k < 10; ++k) f.show({0.1, 0.2, 0.0}, at_s(0.05 * k));
  ASSERT_EQ(f.feed.latest()->value.tracker_fallbacks, 0U);
  f.show({0.4, 0.2, 0.0}, at_s(0.5));  // 0.3 m in one frame: outside the window
  const auto e = f.feed.latest();
  ASSERT_TRUE(e);
  EXPECT_EQ(e->value.status, vision::TrackStatus::ok);
  EXPECT_EQ(e->value.tracker_fallbacks, 1U);
  EXPECT_NEAR(e->value.measured[0], 0.4, 1e-3);
}

TEST(SafePoseFeed, LostFramesAreCountedAndPredictedThroughIgnoredOnesAreNotTracked) {
  Feed f;
  f.show({0.0, 0.0, 0.0}, at_s(0.0));
  f.show({0.0, 0.0, 0.0}, at_s(0.25));  // four camera periods missing in between
  f.feed.set_ignoring(true);
  f.show({0.3, 0.0, 0.0}, at_s(0.30));
  const auto e = f.feed.latest();
  ASSERT_TRUE(e);
  EXPECT_EQ(e->value.frames_missing, 4U);
  EXPECT_EQ(e->value.frames_ignored, 1U);
  EXPECT_EQ(e->value.frames, 2U);
  EXPECT_EQ(e->value.pose_time_ns, at_s(0.25).time_since_epoch().count());
}

TEST(SafePoseFeed, APoseAfterAGapRestartsTheEstimatorInsteadOfReadingTheJumpAsVelocity) {
  Feed f;
  for (int k = 0; k <= 20; ++k) f.show({0.0, 0.0, 0.0}, at_s(0.05 * k));
  f.show({0.1, 0.0, 0.0}, at_s(2.0));  // 1 s without a pose, the platform 0.1 m away
  const auto e = f.feed.latest();
  ASSERT_TRUE(e);
  EXPECT_EQ(e->value.restarts, 1U);
  EXPECT_NEAR(e->value.pose.X_m, 0.1, 1e-3);  // starts from the new pose
  EXPECT_NEAR(e->value.rate.X_dot_m_s, 0.0, 1e-9);  // not 0.1 m/s of jump
}

}  // namespace
}  // namespace hilstation::daemon
