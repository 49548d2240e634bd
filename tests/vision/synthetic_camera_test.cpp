// The synthetic frames are what the tracker is judged on, so their geometry is checked here.

#include "vision/synthetic_camera.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "vision_test_support.hpp"

namespace hilstation::vision {
namespace {

// Centroid of the pixels above the background in a window around a point.
cv::Point2d bright_centroid(const cv::Mat& frame, cv::Point2d around, int half, double floor_DN) {
  double sum = 0, su = 0, sv = 0;
  for (int v = static_cast<int>(around.y) - half; v <= static_cast<int>(around.y) + half; ++v) {
    for (int u = static_cast<int>(around.x) - half; u <= static_cast<int>(around.x) + half; ++u) {
      const double w = std::max(0.0, frame.at<std::uint8_t>(v, u) - floor_DN);
      sum += w;
      su += w * u;
      sv += w * v;
    }
  }
  return {su / sum, sv / sum};
}

TEST(SyntheticCamera, DrawsEachLedWhereTheCalibrationProjectsItEvenWhenBlurred) {
  const TableCalibration calibration = test::tilted_calibration();
  const LedMarker marker = default_led_marker();
  const PlanarPose pose{0.4, -0.3, 0.9};
  SyntheticScene scene;
  scene.gradient_DN = 0;
  scene.vignetting = 0;
  scene.blur_length_px = 5;
  scene.blur_angle_rad = 0.6;
  cv::Mat frame;
  render_leds(calibration, marker, pose, scene, frame);
  ASSERT_EQ(frame.type(), CV_8UC1);
  ASSERT_EQ(frame.size(), cv::Size(1280, 960));
  for (const auto& led : marker.leds_body_m()) {
    const cv::Point2d expected = calibration.to_pixel(pose.apply(led));
    const cv::Point2d seen = bright_centroid(frame, expected, 10, scene.background_DN);
    EXPECT_NEAR(seen.x, expected.x, 0.1);
    EXPECT_NEAR(seen.y, expected.y, 0.1);
    EXPECT_GT(frame.at<std::uint8_t>(cvRound(expected.y), cvRound(expected.x)), 200);
  }
}

TEST(SyntheticCamera, IsDeterministicForASeedAndNoisyWithTheRequestedSigma) {
  const TableCalibration calibration = nominal_safe_calibration();
  SyntheticScene scene;
  scene.noise_sigma_DN = 3.0;
  scene.gradient_DN = 0;
  scene.vignetting = 0;
  cv::Mat a, b, c;
  render_leds(calibration, default_led_marker(), {}, scene, a);
  render_leds(calibration, default_led_marker(), {}, scene, b);
  scene.seed = 2;
  render_leds(calibration, default_led_marker(), {}, scene, c);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a, c, cv::NORM_INF), 0.0);
  cv::Scalar mean, stddev;
  cv::meanStdDev(a(cv::Rect(0, 0, 200, 200)), mean, stddev);  // far from the LEDs
  EXPECT_NEAR(mean[0], 40.0, 0.2);
  EXPECT_NEAR(stddev[0], 3.0, 0.15);  // rounding to DN adds 1/12 DN^2
}

TEST(SyntheticCamera, MissingLedAndReflectionAndBackgroundAreWhereAsked) {
  const TableCalibration calibration = nominal_safe_calibration();
  const LedMarker marker = default_led_marker();
  SyntheticScene scene;
  scene.missing_led = 0;
  scene.reflection_table_m = cv::Point2d(1.0, 0.5);
  cv::Mat frame;
  render_leds(calibration, marker, {}, scene, frame);
  const auto at = [&](cv::Point2d m) {
    const cv::Point2d p = calibration.to_pixel(m);
    return frame.at<std::uint8_t>(cvRound(p.y), cvRound(p.x));
  };
  EXPECT_LT(at(marker.leds_body_m()[0]), 80);
  EXPECT_EQ(at(marker.leds_body_m()[1]), 255);
  EXPECT_EQ(at({1.0, 0.5}), 255);
  EXPECT_GT(frame.at<std::uint8_t>(480, 1270), frame.at<std::uint8_t>(480, 10));  // gradient
  EXPECT_GT(frame.at<std::uint8_t>(480, 640), frame.at<std::uint8_t>(5, 640));    // vignetting
  scene.led_diameter_px = 30;
  EXPECT_THROW(render_leds(calibration, marker, {}, scene, frame), std::invalid_argument);
}

TEST(SyntheticCamera, ARendererReusedAcrossScenesDrawsWhatAFreshOneDraws) {
  const TableCalibration calibration = test::tilted_calibration();
  const LedMarker marker = default_led_marker();
  LedRenderer renderer;
  SyntheticScene scene;
  scene.noise_sigma_DN = 2.0;
  cv::Mat reused, fresh;
  for (int i = 0; i < 4; ++i) {  // a new size, new levels, new blur: the cache must follow
    scene.size = i == 2 ? cv::Size(640, 480) : cv::Size(1280, 960);
    scene.background_DN = 30.0 + 5.0 * i;
    scene.vignetting = 0.1 * i;
    scene.blur_length_px = 2.0 * i;
    scene.seed = static_cast<std::uint64_t>(i + 7);
    const PlanarPose pose{0.1 * i, -0.05 * i, 0.4 * i};
    renderer.render(calibration, marker, pose, scene, reused);
    render_leds(calibration, marker, pose, scene, fresh);
    ASSERT_EQ(reused.size(), scene.size);
    EXPECT_EQ(cv::norm(reused, fresh, cv::NORM_INF), 0.0) << "scene " << i;
  }
}

TEST(SyntheticCamera, BlurConservesEachSpotsFluxAndLeavesTheBackgroundAlone) {
  const TableCalibration calibration = nominal_safe_calibration();
  const LedMarker marker = default_led_marker();
  SyntheticScene scene;
  scene.led_peak_DN = 150.0;  // below the clip, so that the flux is all in the frame
  scene.led_diameter_px = 10.0;
  cv::Mat sharp, blurred;
  render_leds(calibration, marker, {}, scene, sharp);
  scene.blur_length_px = 7.0;
  scene.blur_angle_rad = 0.3;
  render_leds(calibration, marker, {}, scene, blurred);
  for (const auto& led : marker.leds_body_m()) {
    const cv::Point2d c = calibration.to_pixel(led);
    const cv::Rect window(cvRound(c.x) - 20, cvRound(c.y) - 20, 41, 41);
    const double flux_sharp = cv::sum(sharp(window))[0], flux_blurred = cv::sum(blurred(window))[0];
    EXPECT_NEAR(flux_blurred, flux_sharp, 0.002 * flux_sharp);  // only 8-bit rounding differs
    const double peak_sharp = cv::norm(sharp(window), cv::NORM_INF);
    EXPECT_LT(peak_sharp, 255.0);  // nothing clipped: the flux is all in the frame
    EXPECT_LT(cv::norm(blurred(window), cv::NORM_INF), peak_sharp - 10.0);  // spread out
  }
  EXPECT_EQ(cv::norm(sharp(cv::Rect(0, 0, 200, 200)), blurred(cv::Rect(0, 0, 200, 200)),
                     cv::NORM_INF),
            0.0);
}

}  // namespace
}  // namespace hilstation::vision
