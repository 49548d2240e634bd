// Null-space momentum management: A * tau_null == 0 and the null-space momentum decays.
#include "controllers/rwa/null_space_momentum.hpp"

#include <gtest/gtest.h>

namespace hilstation::controllers {
namespace {

constexpr double kJw_kg_m2 = 9.93e-6;

NullSpaceMomentumManager make_manager(const WheelDistribution& A, double gain_1_s) {
  const int n = A.wheel_count();
  return NullSpaceMomentumManager::make(A, gain_1_s, WheelVector::Constant(n, kJw_kg_m2),
                                        WheelVector::Zero(n))
      .value();
}

WheelVector speeds4() {
  WheelVector omega(4);
  omega << 120.0, -40.0, 300.0, 15.0;
  return omega;
}

TEST(NullSpaceMomentumManager, NullSpaceTermDoesNotChangeBodyTorque) {
  for (const auto config : {WheelConfiguration::skew3p1, WheelConfiguration::pyramid4}) {
    const auto A = WheelDistribution::of(config);
    const auto manager = make_manager(A, 0.5);
    const WheelVector tau = manager.torque_Nm(speeds4(), all_healthy(4));
    EXPECT_GT(tau.norm(), 0.0);
    EXPECT_LT((A.matrix() * tau).norm(), 1e-15 * std::max(1.0, tau.norm()) + 1e-18);
  }
}

TEST(NullSpaceMomentumManager, OrthogonalTriadHasNoNullSpace) {
  const auto A = WheelDistribution::of(WheelConfiguration::orthogonal3);
  WheelVector omega(3);
  omega << 100.0, -50.0, 20.0;
  EXPECT_LT(make_manager(A, 0.5).torque_Nm(omega, all_healthy(3)).norm(), 1e-18);
}

TEST(NullSpaceMomentumManager, FailedWheelGetsZeroAndTheRestStillCancelInTheBody) {
  // A pyramid with one failed wheel: three healthy, rank 3, so there is no null space left.
  const auto A2 = WheelDistribution::of(WheelConfiguration::pyramid4);
  WheelVector e = all_healthy(4);
  e(0) = 0.0;
  const WheelVector tau = make_manager(A2, 0.5).torque_Nm(speeds4(), e);
  EXPECT_EQ(tau(0), 0.0);
  EXPECT_LT(tau.norm(), 1e-15);
  // Two healthy wheels (Case III) leave a null direction; the delivered torque is still zero.
  e(2) = 0.0;
  const WheelVector tau2 = make_manager(A2, 0.5).torque_Nm(speeds4(), e);
  EXPECT_EQ(tau2(0), 0.0);
  EXPECT_EQ(tau2(2), 0.0);
  EXPECT_LT((A2.matrix() * e.asDiagonal() * tau2).norm(), 1e-15);
}

TEST(NullSpaceMomentumManager, NullSpaceMomentumDecaysAtTheGainRate) {
  // Wheels alone on a static bench: Jw dOmega/dt = -tau_rw (S-1). The null-space part of the
  // wheel momentum decays as exp(-k t); the range-space part is untouched.
  const auto A1 = WheelDistribution::of(WheelConfiguration::skew3p1);
  constexpr double kGain_1_s = 0.5;
  const auto manager = make_manager(A1, kGain_1_s);
  WheelVector omega = speeds4();
  const WheelMatrix P = manager.projector(all_healthy(4));
  const WheelVector range0 = omega - P * omega;
  const double null0 = (P * omega).norm();
  constexpr double kDt_s = 1e-3;
  for (int k = 0; k < 2000; ++k) {  // 2 s
    omega -= kDt_s * manager.torque_Nm(omega, all_healthy(4)) / kJw_kg_m2;
  }
  EXPECT_NEAR((P * omega).norm(), null0 * std::exp(-kGain_1_s * 2.0), 1e-3 * null0);
  EXPECT_LT((omega - P * omega - range0).norm(), 1e-9);
}

TEST(NullSpaceMomentumManager, FactoryValidates) {
  const auto A = WheelDistribution::of(WheelConfiguration::pyramid4);
  EXPECT_EQ(NullSpaceMomentumManager::make(A, -1.0, WheelVector::Constant(4, kJw_kg_m2),
                                           WheelVector::Zero(4))
                .error(),
            ConfigError::gain_negative);
  EXPECT_EQ(NullSpaceMomentumManager::make(A, 1.0, WheelVector::Constant(3, kJw_kg_m2),
                                           WheelVector::Zero(4))
                .error(),
            ConfigError::wheel_count_out_of_range);
  EXPECT_EQ(NullSpaceMomentumManager::make(A, 1.0, WheelVector::Zero(4), WheelVector::Zero(4))
                .error(),
            ConfigError::gain_not_positive);
}

}  // namespace
}  // namespace hilstation::controllers
