// The tracker on synthetic 1280x960 frames with known poses: accuracy under noise, blur and an
// uneven background, a refusal with the reason whenever the pose cannot be trusted, and in a
// sequence the window around the predicted LEDs, which gives the whole frame's pose or falls back.

#include "vision/led_tracker.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <tuple>
#include <vector>
#include <algorithm>

#include "vision/synthetic_camera.hpp"
#include "vision_test_support.hpp"

namespace hilstation::vision {
namespace {

double wrap(double angle_rad) { return std::remainder(angle_rad, 2.0 * M_PI); }

timing::TimePoint at_s(double t_s) { return timing::TimePoint{timing::from_s(t_s)}; }

// 20 Hz frames of a platform gliding at 0.1 m/s and spinning at 0.5 rad/s (SAFE speeds).
constexpr double kFramePeriod_s = 0.05;
PlanarPose gliding(double t_s) { return {-0.4 + 0.08 * t_s, 0.1 - 0.06 * t_s, 0.3 + 0.5 * t_s}; }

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

// The screened whole-frame search (TrackerOptions::screen_cells) against labelling every pixel:
// the same status, the same blobs to the bit, the same pose, on frames that give a pose and on
// every kind of refusal, at the nominal and a tilted calibration, and on a frame whose size is
// not a whole number of background cells.
TEST(LedTracker, TheScreenedWholeFrameSearchFindsExactlyTheBlobsOfLabellingEveryPixel) {
  TrackerOptions every_pixel;
  every_pixel.screen_cells = false;
  TrackerOptions glare = every_pixel;
  glare.max_blobs = 4;
  const auto same = [](LedTracker& screened, LedTracker& reference, const cv::Mat& frame,
                       const std::string& what) {
    const TrackResult a = screened.track(frame);
    const TrackResult b = reference.track(frame);
    ASSERT_EQ(a.status, b.status) << what;
    ASSERT_EQ(a.blobs, b.blobs) << what;
    const auto key = [](const Blob& blob) {
      return std::tuple(blob.centroid_px.x, blob.centroid_px.y, blob.area_px);
    };
    std::vector<std::tuple<double, double, double>> x, y;
    for (const Blob& blob : screened.blobs()) x.push_back(key(blob));
    for (const Blob& blob : reference.blobs()) y.push_back(key(blob));
    std::sort(x.begin(), x.end());
    std::sort(y.begin(), y.end());
    EXPECT_EQ(x, y) << what;
    if (a.ok()) {
      EXPECT_EQ(a.pose.x_m, b.pose.x_m) << what;
      EXPECT_EQ(a.pose.y_m, b.pose.y_m) << what;
      EXPECT_EQ(a.pose.theta_rad, b.pose.theta_rad) << what;
    }
  };
  int screened_ok = 0;
  for (const TableCalibration& calibration :
       {nominal_safe_calibration(), test::tilted_calibration()}) {
    const LedMarker marker = default_led_marker();
    LedTracker screened(calibration, marker);
    LedTracker reference(calibration, marker, every_pixel);
    cv::Mat frame;
    const auto poses = test::random_poses(40, 23);
    for (std::size_t i = 0; i < poses.size(); ++i) {
      SyntheticScene scene = hard_scene(i + 1);
      scene.noise_sigma_DN = i % 4 == 0 ? 8.0 : 3.0 * static_cast<double>(i % 3);
      if (i % 5 == 1) scene.reflection_table_m = cv::Point2d(0.9 - 0.1 * static_cast<double>(i % 7), -0.5);
      if (i % 7 == 2) scene.missing_led = i % 3;
      if (i % 9 == 3) scene.size = {1000, 750};  // 62.5 x 46.875 cells
      render_leds(calibration, marker, poses[i], scene, frame);
      same(screened, reference, frame, "pose " + std::to_string(i));
      screened_ok += screened.track(frame).ok();
    }
    cv::Mat a, b, both;  // two platforms: ambiguous
    render_leds(calibration, marker, {-0.6, 0.0, 0.0}, hard_scene(3), a);
    render_leds(calibration, marker, {0.6, 0.3, 2.0}, hard_scene(3), b);
    cv::max(a, b, both);
    same(screened, reference, both, "two platforms");
  }
  EXPECT_GE(screened_ok, 40);
  // Glare: more blobs than max_blobs, and a frame lit all over (labelled whole at once).
  TrackerOptions screened_glare = glare;
  screened_glare.screen_cells = true;
  LedTracker screened(nominal_safe_calibration(), default_led_marker(), screened_glare);
  LedTracker reference(nominal_safe_calibration(), default_led_marker(), glare);
  cv::Mat lamps(960, 1280, CV_8UC1, cv::Scalar::all(40));
  for (int i = 0; i < 6; ++i) cv::circle(lamps, {100 + 150 * i, 300}, 4, cv::Scalar::all(250), -1);
  same(screened, reference, lamps, "six lamps");
  cv::Mat speckle(960, 1280, CV_8UC1);
  cv::randu(speckle, 0, 256);
  same(screened, reference, speckle, "speckle");
}

TEST(LedTracker, ASequenceSearchesItsFirstTwoFramesWholeThenTheWindowAndAStillFrameLeavesItAlone) {
  const TableCalibration calibration = test::tilted_calibration();
  LedTracker tracker(calibration, default_led_marker());
  cv::Mat frame;
  std::vector<TrackSearch> searches;
  for (int k = 0; k < 4; ++k) {
    if (k == 3) {  // a still image in between: searched whole, the sequence's history untouched
      render_leds(calibration, default_led_marker(), {1.0, -0.6, 2.0}, hard_scene(9), frame);
      const TrackResult still = tracker.track(frame);
      ASSERT_TRUE(still.ok());
      EXPECT_EQ(still.search, TrackSearch::full_frame);
    }
    render_leds(calibration, default_led_marker(), gliding(kFramePeriod_s * k), hard_scene(k + 1), frame);
    const TrackResult r = tracker.track(frame, at_s(kFramePeriod_s * k));
    ASSERT_TRUE(r.ok()) << "frame " << k << ": " << track_status_text(r.status);
    searches.push_back(r.search);
  }
  EXPECT_EQ(searches, (std::vector{TrackSearch::full_frame, TrackSearch::full_frame,
                                   TrackSearch::window, TrackSearch::window}));
}

TEST(LedTracker, TheWindowGivesTheWholeFramesPoseOnTheSameFrame) {
  const TableCalibration calibration = test::tilted_calibration();
  const LedMarker marker = default_led_marker();
  LedTracker sequence(calibration, marker), whole(calibration, marker);
  cv::Mat frame;
  for (int k = 0; k < 12; ++k) {
    const double t_s = kFramePeriod_s * k;
    SyntheticScene scene = hard_scene(k + 1);
    if (k == 8) scene.reflection_table_m = gliding(t_s).apply({0.0, 0.0});  // amid the LEDs
    render_leds(calibration, marker, gliding(t_s), scene, frame);
    const TrackResult w = sequence.track(frame, at_s(t_s));
    const TrackResult f = whole.track(frame);
    ASSERT_TRUE(w.ok() && f.ok()) << "frame " << k;
    EXPECT_EQ(w.search, k < 2 ? TrackSearch::full_frame : TrackSearch::window) << "frame " << k;
    EXPECT_EQ(w.blobs, k == 8 ? 4U : 3U) << "frame " << k;
    EXPECT_EQ(w.blobs, f.blobs) << "frame " << k;
    EXPECT_NEAR(w.pose.x_m, f.pose.x_m, 1e-9) << "frame " << k;
    EXPECT_NEAR(w.pose.y_m, f.pose.y_m, 1e-9) << "frame " << k;
    EXPECT_NEAR(w.pose.theta_rad, f.pose.theta_rad, 1e-9) << "frame " << k;
    EXPECT_NEAR(w.residual_m, f.residual_m, 1e-9) << "frame " << k;
  }
}

TEST(LedTracker, TheWindowFollowsAGlidingSpinningPlatformAcrossDroppedFrames) {
  const TableCalibration calibration = nominal_safe_calibration();
  LedTracker tracker(calibration, default_led_marker());
  cv::Mat frame;
  double worst_m = 0.0;
  for (int k = 0; k < 40; ++k) {
    if (k >= 20 && k < 24) continue;  // four frames the capture lost
    const double t_s = kFramePeriod_s * k;
    render_leds(calibration, default_led_marker(), gliding(t_s), hard_scene(k + 1), frame);
    const TrackResult r = tracker.track(frame, at_s(t_s));
    ASSERT_TRUE(r.ok()) << "frame " << k << ": " << track_status_text(r.status);
    if (k >= 2) {
      EXPECT_EQ(r.search, TrackSearch::window) << "frame " << k;
    }
    worst_m = std::max(worst_m, std::hypot(r.pose.x_m - gliding(t_s).x_m, r.pose.y_m - gliding(t_s).y_m));
  }
  EXPECT_LT(worst_m, 5e-4);
}

TEST(LedTracker, AJumpLargerThanTheWindowFallsBackToTheWholeFrameAndKeepsTracking) {
  const TableCalibration calibration = nominal_safe_calibration();
  LedTracker tracker(calibration, default_led_marker());
  cv::Mat frame;
  std::vector<TrackSearch> searches;
  for (int k = 0; k < 8; ++k) {
    const PlanarPose pose = k < 4 ? PlanarPose{0.2, 0.1, 0.5} : PlanarPose{0.5, -0.1, 0.9};
    render_leds(calibration, default_led_marker(), pose, hard_scene(k + 1), frame);
    const TrackResult r = tracker.track(frame, at_s(kFramePeriod_s * k));
    ASSERT_TRUE(r.ok()) << "frame " << k << ": " << track_status_text(r.status);
    EXPECT_NEAR(r.pose.x_m, pose.x_m, 5e-4) << "frame " << k;
    EXPECT_NEAR(r.pose.y_m, pose.y_m, 5e-4) << "frame " << k;
    searches.push_back(r.search);
  }
  // The jump itself, then the prediction that carries the jump on as a velocity, fall back.
  EXPECT_EQ(searches, (std::vector{TrackSearch::full_frame, TrackSearch::full_frame,
                                   TrackSearch::window, TrackSearch::window, TrackSearch::fallback,
                                   TrackSearch::fallback, TrackSearch::window, TrackSearch::window}));
}

TEST(LedTracker, ABlobTheWindowsEdgeCutsIsNoCandidateAndTheWholeFrameFindsIt) {
  const TableCalibration calibration = nominal_safe_calibration();  // 2.4 mm/px, X along +u
  TrackerOptions options;
  options.window_margin_m = 0.0;  // the window: the LEDs at rest plus the largest blob, 18 px
  options.window_accel_m_s2 = 0.0;
  LedTracker tracker(calibration, default_led_marker(), options);
  LedTracker whole(calibration, default_led_marker());
  cv::Mat frame;
  for (int k = 0; k < 3; ++k) {
    render_leds(calibration, default_led_marker(), {0.2, 0.1, 0.0}, hard_scene(k + 1), frame);
    ASSERT_TRUE(tracker.track(frame, at_s(kFramePeriod_s * k)).ok());
  }
  // 17.5 px along +u: the apex LED's spot straddles the window's edge.
  render_leds(calibration, default_led_marker(), {0.242, 0.1, 0.0}, hard_scene(4), frame);
  const TrackResult r = tracker.track(frame, at_s(0.15));
  const TrackResult f = whole.track(frame);
  ASSERT_TRUE(r.ok() && f.ok());
  EXPECT_EQ(r.search, TrackSearch::fallback);
  EXPECT_NEAR(r.pose.x_m, f.pose.x_m, 1e-9);
  EXPECT_NEAR(r.pose.theta_rad, f.pose.theta_rad, 1e-9);
}

TEST(LedTracker, ALostMarkerIsSearchedForInTheWholeFrameAndFoundOnTheNextNormalFrame) {
  const TableCalibration calibration = nominal_safe_calibration();
  LedTracker tracker(calibration, default_led_marker());
  cv::Mat frame;
  for (int k = 0; k < 3; ++k) {
    render_leds(calibration, default_led_marker(), gliding(kFramePeriod_s * k), hard_scene(k + 1), frame);
    ASSERT_TRUE(tracker.track(frame, at_s(kFramePeriod_s * k)).ok());
  }
  const TrackResult lost = tracker.track(cv::Mat(960, 1280, CV_8UC1, cv::Scalar::all(40)), at_s(0.15));
  EXPECT_EQ(lost.status, TrackStatus::too_few_leds);
  EXPECT_EQ(lost.search, TrackSearch::fallback);
  render_leds(calibration, default_led_marker(), gliding(0.2), hard_scene(5), frame);
  const TrackResult found = tracker.track(frame, at_s(0.2));
  ASSERT_TRUE(found.ok()) << track_status_text(found.status);
  EXPECT_EQ(found.search, TrackSearch::full_frame);  // the loss forgot the history
  EXPECT_NEAR(found.pose.x_m, gliding(0.2).x_m, 5e-4);
  EXPECT_NEAR(found.pose.y_m, gliding(0.2).y_m, 5e-4);
}

}  // namespace
}  // namespace hilstation::vision
