// Thesis §4.3 / spec §7: distribution matrices (U5) and pseudo-inverse allocation.
#include "controllers/rwa/wheel_distribution.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace hilstation::controllers {
namespace {

constexpr double kExact = 1e-12;
constexpr double kSixDp = 5e-7;  // the spec prints 6 decimals

DistributionMatrix spec_matrix(std::initializer_list<double> row_major, int cols) {
  DistributionMatrix M(3, cols);
  auto it = row_major.begin();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < cols; ++c) {
      M(r, c) = *it++;
    }
  }
  return M;
}

TEST(WheelDistribution, SkewSetMatchesEq4_57NumbersOfSpec) {
  const DistributionMatrix A1 = distribution_skew_3p1();
  const DistributionMatrix expected =
      spec_matrix({1, 0, 0, -0.5, 0, 1, 0, -0.5, 0, 0, 1, 0.707107}, 4);
  EXPECT_TRUE(A1.isApprox(expected, kSixDp)) << A1;
  EXPECT_LT((A1 - expected).cwiseAbs().maxCoeff(), kSixDp);
}

TEST(WheelDistribution, PyramidMatchesEq4_58NumbersOfSpec) {
  const DistributionMatrix A2 = distribution_pyramid();
  const DistributionMatrix expected = spec_matrix(
      {0.5, -0.5, -0.5, 0.5, -0.5, -0.5, 0.5, 0.5, 0.707107, 0.707107, 0.707107, 0.707107}, 4);
  EXPECT_LT((A2 - expected).cwiseAbs().maxCoeff(), kSixDp) << A2;
}

TEST(WheelDistribution, EveryColumnOfTheThesisSetsIsAUnitVector) {
  for (const auto config : {WheelConfiguration::orthogonal3, WheelConfiguration::skew3p1,
                            WheelConfiguration::pyramid4}) {
    const auto A = WheelDistribution::of(config);
    for (int i = 0; i < A.wheel_count(); ++i) {
      EXPECT_NEAR(A.matrix().col(i).norm(), 1.0, kExact);
    }
  }
}

TEST(WheelDistribution, PyramidGramIsDiag112AndSkewGramMatchesSpec) {
  const DistributionMatrix A2 = distribution_pyramid();
  const Eigen::Matrix3d gram2 = A2 * A2.transpose();
  EXPECT_LT((gram2 - Eigen::Vector3d(1, 1, 2).asDiagonal().toDenseMatrix()).cwiseAbs().maxCoeff(),
            kExact);
  const DistributionMatrix A1 = distribution_skew_3p1();
  Eigen::Matrix3d gram1_expected;
  gram1_expected << 1.25, 0.25, -0.353553, 0.25, 1.25, -0.353553, -0.353553, -0.353553, 1.5;
  EXPECT_LT((A1 * A1.transpose() - gram1_expected).cwiseAbs().maxCoeff(), kSixDp);
}

TEST(WheelDistribution, PseudoInversesMatchSpecTables) {
  WheelMatrix pinv1_expected(4, 3);
  pinv1_expected << 0.875, -0.125, 0.176777, -0.125, 0.875, 0.176777, 0.176777, 0.176777, 0.75,
      -0.25, -0.25, 0.353553;
  WheelMatrix pinv2_expected(4, 3);
  pinv2_expected << 0.5, -0.5, 0.353553, -0.5, -0.5, 0.353553, -0.5, 0.5, 0.353553, 0.5, 0.5,
      0.353553;
  EXPECT_LT((pseudo_inverse_3xn(distribution_skew_3p1()) - pinv1_expected).cwiseAbs().maxCoeff(),
            kSixDp);
  EXPECT_LT((pseudo_inverse_3xn(distribution_pyramid()) - pinv2_expected).cwiseAbs().maxCoeff(),
            kSixDp);
}

TEST(WheelDistribution, GeneralMatrixFactoryRejectsNonUnitColumnsAndBadSizes) {
  DistributionMatrix bad = distribution_skew_3p1();
  bad(0, 3) = 0.6;
  ASSERT_FALSE(WheelDistribution::make(bad).has_value());
  EXPECT_EQ(WheelDistribution::make(bad).error(), ConfigError::axis_not_unit);
  DistributionMatrix nan = distribution_orthogonal();
  nan(1, 1) = std::nan("");
  EXPECT_EQ(WheelDistribution::make(nan).error(), ConfigError::not_finite);
  EXPECT_EQ(WheelDistribution::make(DistributionMatrix(3, 0)).error(),
            ConfigError::wheel_count_out_of_range);
  // A general 5-wheel set is fine.
  DistributionMatrix five(3, 5);
  five << distribution_pyramid(), Eigen::Vector3d::UnitZ();
  ASSERT_TRUE(WheelDistribution::make(five).has_value());
  EXPECT_EQ(WheelDistribution::make(five)->wheel_count(), 5);
}

TEST(WheelDistribution, TransposeAllocationDeliversAATimesRequestAsTheThesisDoes) {
  const auto A2 = WheelDistribution::of(WheelConfiguration::pyramid4);
  const Eigen::Vector3d u_B(1e-3, -2e-3, 3e-3);
  const WheelVector u_r = allocate_transpose(A2, u_B);
  const Eigen::Vector3d delivered = A2.matrix() * u_r;
  EXPECT_LT((delivered - Eigen::Vector3d(1e-3, -2e-3, 6e-3)).cwiseAbs().maxCoeff(), kExact);
}

TEST(WheelDistribution, PseudoInverseAllocationIsExactForHealthySets) {
  const Eigen::Vector3d u_B(1e-3, -2e-3, 3e-3);
  for (const auto config : {WheelConfiguration::orthogonal3, WheelConfiguration::skew3p1,
                            WheelConfiguration::pyramid4}) {
    const auto A = WheelDistribution::of(config);
    const AllocationResult r = allocate_pseudo_inverse(A, u_B, all_healthy(A.wheel_count()));
    EXPECT_TRUE(r.exact);
    EXPECT_EQ(r.rank, 3);
    EXPECT_LT((A.matrix() * r.wheel_torque_Nm - u_B).cwiseAbs().maxCoeff(), kExact);
  }
}

TEST(WheelDistribution, FailedWheelGetsExactlyZeroAndOthersStillDeliverTheTorque) {
  const auto A1 = WheelDistribution::of(WheelConfiguration::skew3p1);
  const Eigen::Vector3d u_B(1e-3, -2e-3, 3e-3);
  WheelMask healthy;
  healthy.set();
  healthy.reset(2);  // wheel 3 failed (Case II), rank(A1[:, {1, 2, 4}]) = 3
  const AllocationResult r = allocate_pseudo_inverse(A1, u_B, effectiveness_from_mask(healthy, 4));
  EXPECT_EQ(r.wheel_torque_Nm(2), 0.0);
  EXPECT_EQ(r.rank, 3);
  EXPECT_TRUE(r.exact);
  EXPECT_LT((r.torque_achieved_B_Nm - u_B).cwiseAbs().maxCoeff(), kExact);
}

TEST(WheelDistribution, PartialEffectivenessIsCompensated) {
  const auto A = WheelDistribution::of(WheelConfiguration::orthogonal3);
  WheelVector e = all_healthy(3);
  e(1) = 0.5;  // wheel 2 gives 50 % (Eq. 4.63)
  const AllocationResult r = allocate_pseudo_inverse(A, Eigen::Vector3d(0, 1e-3, 0), e);
  EXPECT_NEAR(r.wheel_torque_Nm(1), 2e-3, kExact);
  EXPECT_LT((r.torque_achieved_B_Nm - Eigen::Vector3d(0, 1e-3, 0)).norm(), kExact);
}

TEST(WheelDistribution, TwoWheelPyramidDropsOnlyTheUnreachableComponent) {
  const auto A2 = WheelDistribution::of(WheelConfiguration::pyramid4);
  WheelMask healthy;
  healthy.set(1);
  healthy.set(3);  // wheels 1 and 3 failed (Case III)
  const Eigen::Vector3d axis = Eigen::Vector3d(1, -1, 0).normalized();
  const Eigen::Vector3d reachable(2e-3, 2e-3, 1e-3);
  const AllocationResult r =
      allocate_pseudo_inverse(A2, reachable + 5e-3 * axis, effectiveness_from_mask(healthy, 4));
  EXPECT_EQ(r.rank, 2);
  EXPECT_FALSE(r.exact);
  EXPECT_EQ(r.wheel_torque_Nm(0), 0.0);
  EXPECT_EQ(r.wheel_torque_Nm(2), 0.0);
  EXPECT_LT((r.torque_achieved_B_Nm - reachable).norm(), kExact);
}

}  // namespace
}  // namespace hilstation::controllers
