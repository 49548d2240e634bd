// Tests for controllers/safe/safe_tracking_error.hpp: Eq. 3.64 (AC-26), its time derivative by
// finite differences, and the pose estimator.
#include "controllers/safe/safe_tracking_error.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace hilstation::controllers {
namespace {

TEST(SafeTrackingError, Eq3_64RotatesTheTableErrorIntoTheBodyFrameAC26) {
  const SafePose pose{1.0, 0.0, std::numbers::pi / 2.0};
  const SafeBodyError e = body_frame_error(pose, SafePoseRate{}, Eigen::Vector2d::Zero());
  EXPECT_NEAR(e.x_m, 0.0, 1e-15);
  EXPECT_NEAR(e.y_m, -1.0, 1e-15);
  const SafeBodyError shifted =
      body_frame_error(SafePose{1.5, 0.7, 0.0}, SafePoseRate{}, Eigen::Vector2d(0.5, 0.2));
  EXPECT_DOUBLE_EQ(shifted.x_m, 1.0);
  EXPECT_DOUBLE_EQ(shifted.y_m, 0.5);
}

TEST(SafeTrackingError, BodyErrorRatesAreTheTimeDerivativesOfEq3_64) {
  const Eigen::Vector2d target(0.1, -0.2);
  const auto pose_at = [](double t) {
    return SafePose{0.3 + 0.05 * t - 0.01 * t * t, -0.1 + 0.02 * std::sin(t), 0.2 + 0.7 * t};
  };
  const auto rate_at = [](double t) {
    return SafePoseRate{0.05 - 0.02 * t, 0.02 * std::cos(t), 0.7};
  };
  const double h = 1e-5;
  for (double t : {0.0, 1.3, 4.0}) {
    const SafeBodyError e = body_frame_error(pose_at(t), rate_at(t), target);
    const SafeBodyError ep = body_frame_error(pose_at(t + h), rate_at(t + h), target);
    const SafeBodyError em = body_frame_error(pose_at(t - h), rate_at(t - h), target);
    EXPECT_NEAR(e.x_dot_m_s, (ep.x_m - em.x_m) / (2.0 * h), 1e-9);
    EXPECT_NEAR(e.y_dot_m_s, (ep.y_m - em.y_m) / (2.0 * h), 1e-9);
  }
}

TEST(SafePoseEstimator, RecoversConstantRatesOfAPoseThatWrapsThroughPi) {
  const double dt_s = 0.05;
  SafePoseEstimator est = SafePoseEstimator::make(0.5, dt_s).value();
  for (int k = 0; k < 3000; ++k) {
    const double t = k * dt_s;
    est.update(SafePose{0.01 * t, -0.02 * t, std::remainder(3.1 + 0.05 * t, 2 * std::numbers::pi)});
  }
  EXPECT_NEAR(est.rate().X_dot_m_s, 0.01, 1e-10);
  EXPECT_NEAR(est.rate().Y_dot_m_s, -0.02, 1e-10);
  EXPECT_NEAR(est.rate().theta_rate_rad_s, 0.05, 1e-10);
  EXPECT_NEAR(est.pose().theta_rad, 3.1 + 0.05 * 2999 * dt_s, 1e-9);  // unwrapped
}

TEST(SafePoseEstimator, SampleWithANanIsRejectedWhole) {
  SafePoseEstimator est = SafePoseEstimator::make(0.5, 0.05).value();
  EXPECT_TRUE(est.update(SafePose{0.1, 0.2, 0.3}));
  EXPECT_FALSE(est.update(SafePose{0.5, std::nan(""), 0.3}));
  EXPECT_DOUBLE_EQ(est.pose().X_m, 0.1);  // X did not take the 0.5 of the bad sample
  EXPECT_TRUE(est.initialised());
}

}  // namespace
}  // namespace hilstation::controllers
