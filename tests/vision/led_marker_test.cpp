// LED pattern validation and the 2-D rigid fit the tracker solves the pose with.

#include "vision/led_marker.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include "vision/rigid_fit.hpp"

namespace hilstation::vision {
namespace {

TEST(LedMarker, DefaultIsTheApexForwardTriangle) {
  const LedMarker marker = default_led_marker();
  ASSERT_EQ(marker.size(), 3U);
  EXPECT_EQ(marker.leds_body_m()[0], cv::Point2d(0.10, 0.0));
  EXPECT_EQ(marker_problem(marker.leds_body_m()), std::nullopt);
}

TEST(LedMarker, RefusesPatternsThatCannotGiveAnUnambiguousPose) {
  EXPECT_NE(marker_problem({{0.1, 0}, {-0.1, 0}}), std::nullopt);                  // two LEDs
  EXPECT_NE(marker_problem({{0.1, 0}, {0.0, 0}, {-0.1, 0.001}}), std::nullopt);     // a line
  EXPECT_NE(marker_problem({{0.1, 0}, {0.11, 0}, {-0.1, 0.05}}), std::nullopt);     // 1 cm apart
  const double a = 0.1;  // equilateral: a 120 degree turn relabels it
  EXPECT_NE(marker_problem({{a, 0}, {-a / 2, a * std::sqrt(3) / 2}, {-a / 2, -a * std::sqrt(3) / 2}}),
            std::nullopt);
  EXPECT_NE(marker_problem({{0.1, 0.1}, {-0.1, 0.1}, {-0.1, -0.1}, {0.1, -0.1}}), std::nullopt);  // square
  EXPECT_NE(marker_problem({{0.1, 0.05}, {-0.1, 0.05}, {-0.1, -0.05}, {0.1, -0.05}}), std::nullopt);  // 180 deg
  EXPECT_THROW(LedMarker({{0.1, 0}, {-0.1, 0}}), std::invalid_argument);
  EXPECT_EQ(marker_problem({{0.1, 0.05}, {-0.1, 0.05}, {-0.1, -0.05}, {0.14, -0.05}}), std::nullopt);
}

TEST(RigidFit, RecoversAKnownPoseExactlyAndReportsTheMisfitOfNoise) {
  const LedMarker marker = default_led_marker();
  const PlanarPose truth{0.7, -0.4, 2.5};
  std::vector<cv::Point2d> seen;
  for (const auto& p : marker.leds_body_m()) seen.push_back(truth.apply(p));
  const RigidFit exact = fit_rigid(marker.leds_body_m(), seen);
  EXPECT_NEAR(exact.pose.x_m, truth.x_m, 1e-12);
  EXPECT_NEAR(exact.pose.y_m, truth.y_m, 1e-12);
  EXPECT_NEAR(exact.pose.theta_rad, truth.theta_rad, 1e-12);
  EXPECT_NEAR(exact.rms_residual_m, 0.0, 1e-12);
  seen[1].x += 0.003;  // one LED 3 mm off: the fit spreads it, RMS misfit below 3 mm
  const RigidFit noisy = fit_rigid(marker.leds_body_m(), seen);
  EXPECT_GT(noisy.rms_residual_m, 0.0005);
  EXPECT_LT(noisy.rms_residual_m, 0.003);
}

TEST(RigidFit, IsTheLeastSquaresOptimumAgainstPerturbedPoses) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.002);
  const std::vector<cv::Point2d> body = {{0.1, 0}, {-0.06, 0.05}, {-0.06, -0.05}, {0.02, 0.09}};
  std::vector<cv::Point2d> seen;
  const PlanarPose truth{-1.1, 0.3, -0.8};
  for (const auto& p : body) seen.push_back(truth.apply(p) + cv::Point2d(noise(rng), noise(rng)));
  const RigidFit fit = fit_rigid(body, seen);
  const auto cost = [&](const PlanarPose& pose) {
    double sum = 0;
    for (std::size_t i = 0; i < body.size(); ++i) sum += std::pow(cv::norm(pose.apply(body[i]) - seen[i]), 2);
    return sum;
  };
  const double best = cost(fit.pose);
  for (const PlanarPose d : {PlanarPose{1e-4, 0, 0}, PlanarPose{0, 1e-4, 0}, PlanarPose{0, 0, 1e-4}}) {
    for (const double sign : {-1.0, 1.0}) {
      const PlanarPose moved{fit.pose.x_m + sign * d.x_m, fit.pose.y_m + sign * d.y_m,
                             fit.pose.theta_rad + sign * d.theta_rad};
      EXPECT_GT(cost(moved), best);
    }
  }
  EXPECT_NEAR(fit.rms_residual_m, std::sqrt(best / 4.0), 1e-15);
}

}  // namespace
}  // namespace hilstation::vision
