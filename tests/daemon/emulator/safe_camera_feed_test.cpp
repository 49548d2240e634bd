// The emulator's camera: frames at the pose `latency` ago, read through the real capture path
// (FrameCapture over the MJPEG stream), and camera:drop stalling it without closing the stream.

#include "daemon/emulator/safe_camera_feed.hpp"

#include <gtest/gtest.h>

#include <mutex>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "vision/frame_capture.hpp"
#include "vision/led_tracker.hpp"

namespace hilstation::daemon {
namespace {

using namespace std::chrono_literals;

// The platform glides along +X at 0.1 m/s from x = -0.2 m at t = 0, and remembers what was asked.
class GlidingPlatform final : public PoseSource {
 public:
  vision::PlanarPose pose_at(timing::TimePoint now, timing::TimePoint seen) override {
    const std::lock_guard lock(mutex_);
    last_now = now;
    last_seen = seen;
    return at(seen);
  }
  std::optional<timing::TimePoint> fault_origin() const override { return timing::TimePoint{}; }
  static vision::PlanarPose at(timing::TimePoint t) { return {-0.2 + 0.1 * timing::to_s(t.time_since_epoch()), 0.1, 0.3}; }

  std::mutex mutex_;
  timing::TimePoint last_now{}, last_seen{};
};

cv::Mat newest_grey(vision::FrameCapture& capture) {
  vision::CapturedFrame frame;
  for (int i = 0; i < 300 && !capture.latest(frame); ++i) std::this_thread::sleep_for(10ms);
  cv::Mat grey;
  if (!frame.image.empty()) cv::cvtColor(frame.image, grey, cv::COLOR_BGR2GRAY);
  return grey;
}

TEST(SafeCameraFeed, RendersThePoseTheLatencyAgoAndTheTrackerFindsIt) {
  timing::ManualClock clock(timing::TimePoint{3s});
  GlidingPlatform platform;
  SafeCameraConfig config;
  config.rate_Hz = 50.0;
  config.latency = 40ms;
  config.scene.noise_sigma_DN = 3.0;
  SafeCameraFeed feed(config, clock, platform);
  vision::FrameCapture capture(feed.url());
  const cv::Mat grey = newest_grey(capture);
  ASSERT_FALSE(grey.empty()) << capture.stats().reason;
  {
    const std::lock_guard lock(platform.mutex_);
    EXPECT_EQ(platform.last_now, timing::TimePoint{3s});
    EXPECT_EQ(platform.last_seen, timing::TimePoint{3s} - 40ms);
  }
  vision::LedTracker tracker(config.calibration, config.marker);
  const vision::TrackResult r = tracker.track(grey);
  ASSERT_TRUE(r.ok()) << vision::track_status_text(r.status);
  const vision::PlanarPose truth = GlidingPlatform::at(timing::TimePoint{3s} - 40ms);  // x = 0.096 m
  EXPECT_NEAR(r.pose.x_m, truth.x_m, 0.002);
  EXPECT_NEAR(r.pose.y_m, truth.y_m, 0.002);
  EXPECT_NEAR(r.pose.theta_rad, truth.theta_rad, 0.01);
  const SafeCameraStats s = feed.stats();
  EXPECT_GE(s.frames_rendered, s.frames_sent);
  EXPECT_GE(s.frames_sent, 1u);
  EXPECT_EQ(s.frames_dropped, 0u);
}

TEST(SafeCameraFeed, CameraDropSendsNothingInItsWindowAndResumesOnTheSameStream) {
  timing::ManualClock clock(timing::TimePoint{500ms});
  GlidingPlatform platform;
  SafeCameraConfig config;
  config.rate_Hz = 50.0;
  config.faults = parse_fault_specs({"camera:drop@1-2", "valve3:stuck@1"});
  SafeCameraFeed feed(config, clock, platform);
  vision::FrameCapture capture(feed.url(), 150ms);
  ASSERT_FALSE(newest_grey(capture).empty()) << capture.stats().reason;

  clock.advance_to(timing::TimePoint{1500ms});  // inside the window
  std::this_thread::sleep_for(100ms);   // frames already encoded drain
  const SafeCameraStats before = feed.stats();
  for (int i = 0; i < 100 && capture.stats().state != vision::CaptureState::stalled; ++i) {
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_EQ(capture.stats().state, vision::CaptureState::stalled);
  const SafeCameraStats during = feed.stats();
  EXPECT_EQ(during.frames_sent, before.frames_sent);
  EXPECT_EQ(during.frames_rendered, before.frames_rendered);
  EXPECT_GE(during.frames_dropped, 5u);  // >= 150 ms at 50 Hz

  clock.advance_to(timing::TimePoint{2s});  // the window is [1, 2) s
  for (int i = 0; i < 300 && capture.stats().state != vision::CaptureState::running; ++i) {
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_EQ(capture.stats().state, vision::CaptureState::running);
  EXPECT_GT(feed.stats().frames_sent, during.frames_sent);
  EXPECT_FALSE(newest_grey(capture).empty());
}

TEST(SafeCameraFeed, RefusesASceneTheRendererWouldRefuse) {
  timing::ManualClock clock;
  GlidingPlatform platform;
  SafeCameraConfig config;
  config.scene.led_diameter_px = 40.0;
  EXPECT_THROW(SafeCameraFeed(config, clock, platform), std::invalid_argument);
}

}  // namespace
}  // namespace hilstation::daemon
