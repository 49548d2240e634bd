// The wheel bias an RWA session holds, the spin-up law that brings the wheels to it, and the
// reaction torque of Eq. S-1 the HIL loop feeds into the simulated body.
#include "controllers/rwa/wheel_bias.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "controllers/rwa/reaction_torque.hpp"

namespace hilstation::controllers {
namespace {

std::vector<sim::WheelMotorParams> lab_motors(int n) {
  std::vector<sim::WheelMotorParams> motors;
  for (int i = 1; i <= n; ++i) motors.push_back(sim::wheel_motor_params(i, sim::ModelProfile::Lab));
  return motors;
}

TEST(WheelBias, LabProfileHoldsEveryWheelAboveItsDeadBandSpeed) {
  const auto A = WheelDistribution::of(WheelConfiguration::orthogonal3);
  const auto motors = lab_motors(3);
  const WheelVector bias = wheel_bias_rad_s(A, motors, std::nullopt, GainProfile::lab);
  ASSERT_EQ(bias.size(), 3);
  for (int i = 0; i < 3; ++i) {
    const auto& m = motors[static_cast<std::size_t>(i)];
    EXPECT_DOUBLE_EQ(bias[i], kBiasOverBandSpeed * m.dead_zone_V / m.back_emf_constant_V_s_rad);
  }
}

TEST(WheelBias, ThesisProfileRunsZeroBiasWheelsAndAFileValueOverridesBoth) {
  const auto A = WheelDistribution::of(WheelConfiguration::orthogonal3);
  const auto motors = lab_motors(3);
  EXPECT_EQ(wheel_bias_rad_s(A, motors, std::nullopt, GainProfile::thesis).cwiseAbs().maxCoeff(), 0.0);
  const WheelVector given = wheel_bias_rad_s(A, motors, 200.0, GainProfile::thesis);
  for (int i = 0; i < 3; ++i) EXPECT_DOUBLE_EQ(given[i], 200.0);
}

TEST(WheelBias, ARedundantWheelSetIsBiasedAlongTheNullSpaceOfAJw) {
  const auto A = WheelDistribution::of(WheelConfiguration::skew3p1);
  const auto motors = lab_motors(4);
  const WheelVector bias = wheel_bias_rad_s(A, motors, std::nullopt, GainProfile::lab);
  ASSERT_EQ(bias.size(), 4);
  // No momentum stored in the body frame: A Jw Omega_bias = 0.
  Eigen::Vector3d h_B = Eigen::Vector3d::Zero();
  for (int i = 0; i < 4; ++i) {
    h_B += A.matrix().col(i) * motors[static_cast<std::size_t>(i)].rotor_inertia_kg_m2 * bias[i];
  }
  EXPECT_LT(h_B.norm(), 1e-12);
  for (int i = 0; i < 4; ++i) {
    const auto& m = motors[static_cast<std::size_t>(i)];
    EXPECT_GE(std::abs(bias[i]), kBiasOverBandSpeed * m.dead_zone_V / m.back_emf_constant_V_s_rad - 1e-9);
  }
}

TEST(SpinUp, AtTheTargetTheVoltageHoldsTheWheelAgainstBackEmfAndFriction) {
  const sim::WheelMotorParams m = sim::wheel_motor_params(1, sim::ModelProfile::Lab);
  const double target = 150.0;
  // Eqs. 4.24-4.25 in steady state: Kb Omega + Ra / Kt (Nc + f Omega).
  const double hold = m.back_emf_constant_V_s_rad * target +
                      m.armature_resistance_ohm / m.torque_constant_Nm_A *
                          (m.coulomb_friction_Nm + m.viscous_friction_Nm_s_rad * target);
  EXPECT_DOUBLE_EQ(spin_up_voltage_V(m, target, target), hold);
  EXPECT_GT(spin_up_voltage_V(m, target, target - 50.0), hold);  // below: more voltage
  EXPECT_DOUBLE_EQ(spin_up_voltage_V(m, 1e6, 0.0), m.voltage_limit_V);
  EXPECT_DOUBLE_EQ(spin_up_voltage_V(m, -1e6, 0.0), -m.voltage_limit_V);
}

TEST(ReactionTorque, EqS1IsMinusJwTimesTheWheelAndBodyAccelerationsAlongItsAxis) {
  const Eigen::Vector3d axis_B(0.0, 0.6, 0.8);
  const Eigen::Vector3d omega_dot_B(0.1, 2.0, -1.0);
  const double Jw = 1.0e-5, wheel_accel = 100.0;
  EXPECT_DOUBLE_EQ(reaction_torque_Nm(Jw, wheel_accel, axis_B, omega_dot_B),
                   -Jw * (wheel_accel + 0.6 * 2.0 + 0.8 * -1.0));
}

}  // namespace
}  // namespace hilstation::controllers
