// Slew guidance (lab): the eigenaxis reference from the start attitude to the target.
#include "controllers/rwa/slew_guidance.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace hilstation::controllers {
namespace {

const sim::Quaternion kStart = sim::quat_normalized(sim::Quaternion(0.4, 0.4, 0.4, 0.7211103));
const SlewLimits kLimits{.rate_rad_s = 0.15, .accel_rad_s2 = 0.4};

double angle_between(const sim::Quaternion& a, const sim::Quaternion& b) {
  const sim::Quaternion e = sim::quat_error(a, b);
  return 2.0 * std::atan2(e.head<3>().norm(), std::abs(e.w()));
}

TEST(EigenaxisSlew, StartsAtTheStartAndEndsAtTheTargetAtRest) {
  const EigenaxisSlew slew(kStart, sim::quat_identity(), kLimits);
  const SlewReference first = slew.at(0.0);
  EXPECT_LT(angle_between(first.q_DL, kStart), 1e-12);
  EXPECT_EQ(first.omega_DL_D_rad_s.norm(), 0.0);
  EXPECT_NEAR(slew.angle_rad(), 2.0 * std::acos(0.7211103), 1e-6);
  for (const double t : {slew.duration_s(), slew.duration_s() + 5.0}) {
    const SlewReference r = slew.at(t);
    EXPECT_LT(angle_between(r.q_DL, sim::quat_identity()), 1e-12) << t;
    EXPECT_EQ(r.omega_DL_D_rad_s.norm(), 0.0) << t;
    EXPECT_EQ(r.omega_dot_DL_D_rad_s2.norm(), 0.0) << t;
  }
}

TEST(EigenaxisSlew, StaysInsideItsRateAndAccelerationAndCoastsAtThePeakRate) {
  const EigenaxisSlew slew(kStart, sim::quat_identity(), kLimits);
  ASSERT_DOUBLE_EQ(slew.peak_rate_rad_s(), kLimits.rate_rad_s);  // 1.6 rad is a long slew
  double max_rate = 0.0, max_accel = 0.0;
  for (double t = 0.0; t <= slew.duration_s(); t += 1e-3) {
    const SlewReference r = slew.at(t);
    max_rate = std::max(max_rate, r.omega_DL_D_rad_s.norm());
    max_accel = std::max(max_accel, r.omega_dot_DL_D_rad_s2.norm());
  }
  EXPECT_NEAR(max_rate, kLimits.rate_rad_s, 1e-9);
  EXPECT_LE(max_accel, kLimits.accel_rad_s2 + 1e-12);
  EXPECT_GT(max_accel, 0.999 * kLimits.accel_rad_s2);
  // sin^2 ramps of T_a = 2 w / a each, and the rest of the angle at w.
  const double ramp_s = 2.0 * kLimits.rate_rad_s / kLimits.accel_rad_s2;
  EXPECT_NEAR(slew.duration_s(), ramp_s + slew.angle_rad() / kLimits.rate_rad_s, 1e-9);
}

TEST(EigenaxisSlew, AShortSlewPeaksBelowTheRateLimit) {
  const sim::Quaternion q = sim::quat_from_axis_angle(Eigen::Vector3d::UnitZ(), 0.02);
  const EigenaxisSlew slew(q, sim::quat_identity(), kLimits);
  EXPECT_NEAR(slew.peak_rate_rad_s(), std::sqrt(0.5 * 0.02 * kLimits.accel_rad_s2), 1e-12);
  EXPECT_NEAR(slew.at(slew.duration_s() / 2.0).angle_to_go_rad, 0.01, 1e-12);  // symmetric
}

// Eq. 4.7 along the reference: the quaternion's derivative is the one its own rate gives, and
// the rate's derivative is the acceleration handed to the feedforward.
TEST(EigenaxisSlew, RateAndAccelerationAreTheDerivativesOfTheReference) {
  const EigenaxisSlew slew(kStart, sim::quat_from_axis_angle(Eigen::Vector3d::UnitY(), 0.3),
                           kLimits);
  const double h = 1e-5;
  for (const double t : {0.2, 0.6, 3.0, slew.duration_s() - 0.5, slew.duration_s() - 0.1}) {
    const SlewReference r = slew.at(t), before = slew.at(t - h), after = slew.at(t + h);
    const sim::Quaternion dq = (after.q_DL - before.q_DL) / (2.0 * h);
    EXPECT_LT((dq - sim::quat_derivative(r.q_DL, r.omega_DL_D_rad_s)).norm(), 1e-8) << t;
    const Eigen::Vector3d dw = (after.omega_DL_D_rad_s - before.omega_DL_D_rad_s) / (2.0 * h);
    EXPECT_LT((dw - r.omega_dot_DL_D_rad_s2).norm(), 1e-6) << t;
  }
}

TEST(EigenaxisSlew, TakesTheShortWayRoundAndANullSlewIsTheTarget) {
  // -q is the same attitude: the slew must not turn the long way round.
  const EigenaxisSlew flipped(-kStart, sim::quat_identity(), kLimits);
  EXPECT_NEAR(flipped.angle_rad(), 2.0 * std::acos(0.7211103), 1e-6);
  const EigenaxisSlew none(kStart, kStart, kLimits);
  EXPECT_EQ(none.duration_s(), 0.0);
  const SlewReference r = none.at(1.0);
  EXPECT_LT(angle_between(r.q_DL, kStart), 1e-12);
  EXPECT_EQ(r.omega_DL_D_rad_s.norm(), 0.0);
}

}  // namespace
}  // namespace hilstation::controllers
