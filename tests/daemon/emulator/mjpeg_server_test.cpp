// The emulated camera over HTTP: vision::FrameCapture opens the MJPEG stream through OpenCV's
// FFmpeg backend, and the tracker finds the rendered pose in the decoded frames.

#include "daemon/emulator/mjpeg_server.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "vision/frame_capture.hpp"
#include "vision/led_tracker.hpp"
#include "vision/synthetic_camera.hpp"

namespace hilstation::daemon {
namespace {

using namespace std::chrono_literals;

TEST(MjpegServer, FrameCaptureReadsTheStreamAndTheTrackerFindsThePose) {
  const auto calibration = vision::nominal_safe_calibration();
  const vision::PlanarPose pose{0.3, -0.2, 0.5};
  vision::SyntheticScene scene;
  scene.noise_sigma_DN = 3.0;
  MjpegServer server(0, 50.0, [&](std::uint64_t index, cv::Mat& frame) {
    scene.seed = index;
    vision::render_leds(calibration, vision::default_led_marker(), pose, scene, frame);
    return true;
  });
  vision::FrameCapture capture(server.url());
  vision::CapturedFrame frame;
  for (int i = 0; i < 300 && !capture.latest(frame); ++i) std::this_thread::sleep_for(10ms);
  ASSERT_FALSE(frame.image.empty()) << capture.stats().reason;
  EXPECT_EQ(frame.image.size(), cv::Size(1280, 960));
  cv::Mat grey;
  cv::cvtColor(frame.image, grey, cv::COLOR_BGR2GRAY);
  vision::LedTracker tracker(calibration, vision::default_led_marker());
  const vision::TrackResult r = tracker.track(grey);
  ASSERT_TRUE(r.ok()) << vision::track_status_text(r.status);
  EXPECT_NEAR(r.pose.x_m, pose.x_m, 0.003);
  EXPECT_NEAR(r.pose.y_m, pose.y_m, 0.003);
  EXPECT_NEAR(r.pose.theta_rad, pose.theta_rad, 0.01);
  EXPECT_EQ(capture.stats().state, vision::CaptureState::running);
  EXPECT_GE(server.frames_sent(), frame.index);
}

TEST(MjpegServer, ASlowCameraShowsAsStalledBetweenFramesAndAStoppedOneAsAnError) {
  auto server = std::make_unique<MjpegServer>(0, 2.0, [](std::uint64_t, cv::Mat& frame) {
    frame = cv::Mat(96, 128, CV_8UC1, cv::Scalar::all(40));
    return true;
  });
  vision::FrameCapture capture(server->url(), 150ms);
  vision::CapturedFrame frame;
  for (int i = 0; i < 300 && !capture.latest(frame); ++i) std::this_thread::sleep_for(10ms);
  ASSERT_FALSE(frame.image.empty());
  vision::CaptureStats slow = capture.stats();
  for (int i = 0; i < 100 && slow.state != vision::CaptureState::stalled; ++i) {
    std::this_thread::sleep_for(10ms);  // each 500 ms gap is stalled for its last 350 ms
    slow = capture.stats();
  }
  EXPECT_EQ(slow.state, vision::CaptureState::stalled);
  EXPECT_NE(slow.reason.find("no frame for"), std::string::npos) << slow.reason;
  server.reset();
  for (int i = 0; i < 300 && capture.stats().state != vision::CaptureState::error; ++i) {
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_EQ(capture.stats().state, vision::CaptureState::error);
  EXPECT_NE(capture.stats().reason.find("stopped delivering"), std::string::npos);
}

TEST(MjpegServer, RefusesABusyPort) {
  MjpegServer first(0, 10.0, [](std::uint64_t, cv::Mat& frame) {
    frame = cv::Mat(8, 8, CV_8UC1);
    return true;
  });
  EXPECT_THROW(MjpegServer(first.port(), 10.0, [](std::uint64_t, cv::Mat&) { return false; }),
               std::runtime_error);
}

}  // namespace
}  // namespace hilstation::daemon
