// Spec §7 FLAG-7: rank and the uncontrollable axis of the healthy wheels.
#include "controllers/rwa/controllability.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace hilstation::controllers {
namespace {

WheelMask mask_of(std::initializer_list<int> healthy_wheels_1_based) {
  WheelMask m;
  for (const int w : healthy_wheels_1_based) {
    m.set(static_cast<std::size_t>(w - 1));
  }
  return m;
}

TEST(Controllability, HealthyThesisSetsHaveRankThree) {
  for (const auto config : {WheelConfiguration::orthogonal3, WheelConfiguration::skew3p1,
                            WheelConfiguration::pyramid4}) {
    const auto A = WheelDistribution::of(config);
    WheelMask all;
    all.set();
    const ControllabilityReport r = analyze_controllability(A, all);
    EXPECT_EQ(r.rank, 3);
    EXPECT_TRUE(r.fully_controllable());
    EXPECT_EQ(r.uncontrollable_axis_count, 0);
    EXPECT_GT(r.min_singular_value, 0.5);
  }
}

TEST(Controllability, SkewSetWithoutWheelThreeKeepsRankThree) {
  const auto A1 = WheelDistribution::of(WheelConfiguration::skew3p1);
  EXPECT_EQ(analyze_controllability(A1, mask_of({1, 2, 4})).rank, 3);
}

TEST(Controllability, TwoWheelPyramidCannotTorqueAbout1Minus10Axis) {
  // Thesis Case III: wheels 1 and 3 failed, 2 and 4 left (FLAG-7).
  const auto A2 = WheelDistribution::of(WheelConfiguration::pyramid4);
  const ControllabilityReport r = analyze_controllability(A2, mask_of({2, 4}));
  EXPECT_EQ(r.healthy_wheel_count, 2);
  EXPECT_EQ(r.rank, 2);
  EXPECT_FALSE(r.fully_controllable());
  ASSERT_EQ(r.uncontrollable_axis_count, 1);
  const Eigen::Vector3d expected = Eigen::Vector3d(1.0, -1.0, 0.0) / std::sqrt(2.0);
  // Sign convention: first non-zero component positive, so the axis is exactly +[1,-1,0]/sqrt2.
  EXPECT_LT((r.uncontrollable_axes_B[0] - expected).norm(), 1e-12) << r.uncontrollable_axes_B[0];
  // And it really is unreachable: orthogonal to both healthy wheel axes.
  EXPECT_NEAR(A2.matrix().col(1).dot(r.uncontrollable_axes_B[0]), 0.0, 1e-12);
  EXPECT_NEAR(A2.matrix().col(3).dot(r.uncontrollable_axes_B[0]), 0.0, 1e-12);
}

TEST(Controllability, AxisSignIsCanonical) {
  EXPECT_EQ(canonical_axis_sign(Eigen::Vector3d(-1, 1, 0)), Eigen::Vector3d(1, -1, 0));
  EXPECT_EQ(canonical_axis_sign(Eigen::Vector3d(0, -1, 2)), Eigen::Vector3d(0, 1, -2));
  EXPECT_EQ(canonical_axis_sign(Eigen::Vector3d(0, 0, 3)), Eigen::Vector3d(0, 0, 3));
}

TEST(Controllability, OrthogonalSetWithoutWheelTwoLosesTheYAxis) {
  const auto A = WheelDistribution::of(WheelConfiguration::orthogonal3);
  const ControllabilityReport r = analyze_controllability(A, mask_of({1, 3}));
  EXPECT_EQ(r.rank, 2);
  EXPECT_LT((r.uncontrollable_axes_B[0] - Eigen::Vector3d::UnitY()).norm(), 1e-12);
}

TEST(Controllability, SingleWheelLeavesAnOrthonormalPlaneNormalToItsAxis) {
  const auto A2 = WheelDistribution::of(WheelConfiguration::pyramid4);
  const ControllabilityReport r = analyze_controllability(A2, mask_of({4}));
  EXPECT_EQ(r.rank, 1);
  ASSERT_EQ(r.uncontrollable_axis_count, 2);
  const Eigen::Vector3d a = A2.matrix().col(3);
  const Eigen::Vector3d& e1 = r.uncontrollable_axes_B[0];
  const Eigen::Vector3d& e2 = r.uncontrollable_axes_B[1];
  EXPECT_NEAR(e1.norm(), 1.0, 1e-12);
  EXPECT_NEAR(e2.norm(), 1.0, 1e-12);
  EXPECT_NEAR(e1.dot(e2), 0.0, 1e-12);
  EXPECT_NEAR(e1.dot(a), 0.0, 1e-12);
  EXPECT_NEAR(e2.dot(a), 0.0, 1e-12);
  // Deterministic: the same call gives the same basis.
  const ControllabilityReport again = analyze_controllability(A2, mask_of({4}));
  EXPECT_EQ(again.uncontrollable_axes_B[0], e1);
  EXPECT_EQ(again.uncontrollable_axes_B[1], e2);
}

TEST(Controllability, NoHealthyWheelsMeansNoAxisIsControllable) {
  const auto A = WheelDistribution::of(WheelConfiguration::skew3p1);
  const ControllabilityReport r = analyze_controllability(A, WheelMask{});
  EXPECT_EQ(r.rank, 0);
  EXPECT_EQ(r.uncontrollable_axis_count, 3);
}

}  // namespace
}  // namespace hilstation::controllers
