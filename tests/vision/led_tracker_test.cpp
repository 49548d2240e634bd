// The tracker on synthetic 1280x960 frames with known poses: accuracy under noise, blur and an
// uneven background, and a refusal with the reason whenever the pose cannot be trusted.

#include "vision/led_tracker.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

#include "vision/synthetic_camera.hpp"
#include "vision_test_support.hpp"

namespace hilstation::vision {
namespace {

double wrap(double angle_rad) { return std::remainder(angle_rad, 2.0 * M_PI); }

SyntheticScene hard_scene(std::uint64_t seed) {
  SyntheticScene scene;  // default gradient 30 DN and 30 % vignetting
  scene.noise_sigma_DN = 3.0;
  scene.blur_length_px = 3.0;
  scene.blur_angle_rad = 0.37 * static_cast<double>(seed);
  scene.seed = seed;
  return scene;
}

TEST(LedTracker, PoseErrorOverTheTableUnderNoiseBlurAndUnevenLightIsWithin2mmAndHalfADegree) {
  const TableCalibration calibration = test::tilted_calibration();
  LedTracker tracker(calibration, default_led_marker());
  cv::Mat frame;
  double sum_position2 = 0, sum_heading2 = 0;
  const auto poses = test::random_poses(60, 11);
  for (std::size_t i = 0; i < poses.size(); ++i) {
    render_leds(calibration, default_led_marker(), poses[i], hard_scene(i + 1), frame);
    const TrackResult r = tracker.track(frame);
    ASSERT_TRUE(r.ok()) << "pose " << i << ": " << track_status_text(r.status);
    EXPECT_EQ(r.leds, 3U);
    sum_position2 += std::pow(r.pose.x_m - poses[i].x_m, 2) + std::pow(r.pose.y_m - poses[i].y_m, 2);
    sum_heading2 += std::pow(wrap(r.pose.theta_rad - poses[i].theta_rad), 2);
  }
  const double n = static_cast<double>(poses.size());
  const double position_rms_mm = 1e3 * std::sqrt(sum_position2 / n);
  const double heading_rms_deg = std::sqrt(sum_heading2 / n) * 180.0 / M_PI;
  RecordProperty("position_rms_mm", std::to_string(position_rms_mm));
  RecordProperty("heading_rms_deg", std::to_string(heading_rms_deg));
  EXPECT_LE(position_rms_mm, 2.0);
  EXPECT_LE(heading_rms_deg, 0.5);
}

TEST(LedTracker, ErrorShrinksWithTheNoise) {
  const TableCalibration calibration = nominal_safe_calibration();
  LedTracker tracker(calibration, default_led_marker());
  const auto rms_mm = [&](double sigma_DN) {
    cv::Mat frame;
    double sum2 = 0;
    const auto poses = test::random_poses(20, 5);
    for (std::size_t i = 0; i < poses.size(); ++i) {
      SyntheticScene scene = hard_scene(i + 1);
      scene.noise_sigma_DN = sigma_DN;
      render_leds(calibration, default_led_marker(), poses[i], scene, frame);
      const TrackResult r = tracker.track(frame);
      EXPECT_TRUE(r.ok());
      sum2 += std::pow(r.pose.x_m - poses[i].x_m, 2) + std::pow(r.pose.y_m - poses[i].y_m, 2);
    }
    return 1e3 * std::sqrt(sum2 / static_cast<double>(poses.size()));
  };
  const double quiet = rms_mm(0.5), noisy = rms_mm(8.0);
  EXPECT_LT(quiet, noisy);
  EXPECT_LT(quiet, 0.5);
}

TEST(LedTracker, RejectsASpuriousReflectionByGeometry) {
  const TableCalibration calibration = test::tilted_calibration();
  LedTracker tracker(calibration, default_led_marker());
  const PlanarPose pose{-0.5, 0.2, 1.2};
  SyntheticScene scene = hard_scene(4);
  cv::Mat frame;
  for (const cv::Point2d reflection : {cv::Point2d(-0.35, 0.25), cv::Point2d(1.0, -0.7), cv::Point2d(-0.6, 0.05)}) {
    scene.reflection_table_m = reflection;
    render_leds(calibration, default_led_marker(), pose, scene, frame);
    const TrackResult r = tracker.track(frame);
    ASSERT_TRUE(r.ok()) << track_status_text(r.status);
    EXPECT_EQ(r.blobs, 4U);
    EXPECT_NEAR(r.pose.x_m, pose.x_m, 0.003);
    EXPECT_NEAR(r.pose.y_m, pose.y_m, 0.003);
    EXPECT_NEAR(wrap(r.pose.theta_rad - pose.theta_rad), 0.0, 0.01);
  }
}

TEST(LedTracker, MissingLedGivesNoPoseAndSaysWhy) {
  const TableCalibration calibration = test::tilted_calibration();
  LedTracker tracker(calibration, default_led_marker());
  SyntheticScene scene = hard_scene(2);
  scene.missing_led = 1;
  cv::Mat frame;
  render_leds(calibration, default_led_marker(), {0.2, 0.1, 0.3}, scene, frame);
  TrackResult r = tracker.track(frame);
  EXPECT_EQ(r.status, TrackStatus::too_few_leds);
  EXPECT_EQ(r.blobs, 2U);
  EXPECT_EQ(r.leds, 0U);
  scene.reflection_table_m = cv::Point2d(0.9, -0.6);  // three blobs, but not the pattern
  render_leds(calibration, default_led_marker(), {0.2, 0.1, 0.3}, scene, frame);
  r = tracker.track(frame);
  EXPECT_EQ(r.status, TrackStatus::no_geometric_match);
  EXPECT_EQ(r.blobs, 3U);
}

TEST(LedTracker, TwoPlatformsInViewAreAmbiguousAndABadFrameIsRefused) {
  const TableCalibration calibration = nominal_safe_calibration();
  const LedMarker marker = default_led_marker();
  LedTracker tracker(calibration, marker);
  SyntheticScene scene = hard_scene(3);
  cv::Mat a, b, both;
  render_leds(calibration, marker, {-0.6, 0.0, 0.0}, scene, a);
  render_leds(calibration, marker, {0.6, 0.3, 2.0}, scene, b);
  cv::max(a, b, both);
  EXPECT_EQ(tracker.track(both).status, TrackStatus::ambiguous);
  EXPECT_EQ(tracker.track(cv::Mat()).status, TrackStatus::bad_frame);
  EXPECT_EQ(tracker.track(cv::Mat(960, 1280, CV_8UC3, cv::Scalar::all(0))).status, TrackStatus::bad_frame);
}

TEST(LedTracker, TooManyBlobsIsRefused) {
  const TableCalibration calibration = nominal_safe_calibration();
  TrackerOptions options;
  options.max_blobs = 4;
  LedTracker tracker(calibration, default_led_marker(), options);
  cv::Mat frame(960, 1280, CV_8UC1, cv::Scalar::all(40));
  for (int i = 0; i < 6; ++i) cv::circle(frame, {100 + 150 * i, 300}, 4, cv::Scalar::all(250), -1);
  const TrackResult r = tracker.track(frame);
  EXPECT_EQ(r.status, TrackStatus::too_many_blobs);
  EXPECT_GE(r.elapsed_ms, 0.0);
}

}  // namespace
}  // namespace hilstation::vision
