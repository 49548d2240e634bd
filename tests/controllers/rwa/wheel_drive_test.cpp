// Thesis §4.1.6: Eq. 4.28 torque -> voltage, its round trip through Eq. 4.27 (U6), and the
// shared output stage (limits, flags).
#include "controllers/rwa/wheel_drive.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "sim/attitude/wheel_motor.hpp"

namespace hilstation::controllers {
namespace {

// Independent transcription of Table 4.1 and Eqs. 4.25 / 4.27, written from the spec text.
struct Table41Wheel {
  double kb, kt, ra;
};
constexpr Table41Wheel kTable41[4] = {
    {0.0082, 0.0082, 0.6}, {0.0080, 0.0080, 0.6}, {0.0071, 0.0071, 0.6}, {0.0075, 0.0075, 0.6}};
constexpr double kNc = 7.06e-4;       // N m
constexpr double kFPerRpm = 1.21e-6;  // N m / rpm

double printed_friction(double omega_rad_s) {
  const double s = omega_rad_s * 60.0 / (2.0 * std::numbers::pi);     // rpm
  const double sgn = s > 0 ? 1.0 : (s < 0 ? -1.0 : 0.0);               // FLAG-5
  return kNc * sgn + kFPerRpm * s;                                     // Eq. 4.25
}
double printed_reaction_torque(int wheel, double e_a, double omega) {
  const Table41Wheel& w = kTable41[wheel];
  return printed_friction(omega) - w.kt / w.ra * (e_a - w.kb * omega);  // Eq. 4.27
}

TEST(TorqueToVoltage, Eq4_28RoundTripsThroughPrintedEq4_27ForEveryWheel) {
  // U6: tau_rw(e_a(u_r, Omega), Omega) = u_r to 1e-12, Omega != 0 (sgn(0) is FLAG-5, below).
  const TorqueToVoltage map = TorqueToVoltage::table_4_1(4);
  for (int wheel = 0; wheel < 4; ++wheel) {
    for (const double omega : {-523.6, -100.0, -1.0, -1e-3, 1e-3, 0.5, 42.0, 300.0, 523.6}) {
      for (const double u_r : {-8.68e-3, -1e-3, -1e-6, 0.0, 2e-4, 5e-3, 8.68e-3, 0.3}) {
        const double e_a = map.voltage_V(wheel, u_r, omega);
        EXPECT_NEAR(printed_reaction_torque(wheel, e_a, omega), u_r, 1e-12)
            << "wheel " << wheel + 1 << " omega " << omega << " u_r " << u_r;
      }
    }
  }
}

TEST(TorqueToVoltage, Eq4_28RoundTripsThroughSimWheelModelIncludingRest) {
  // The same round trip with sim's DC-motor model (stiction at rest), dead zone and limits off.
  const TorqueToVoltage map = TorqueToVoltage::table_4_1(4);
  for (int wheel = 0; wheel < 4; ++wheel) {
    sim::WheelMotorParams p = sim::wheel_motor_params(wheel + 1, sim::ModelProfile::Lab);
    p.dead_zone_V = 0.0;
    p.voltage_limit_V = std::numeric_limits<double>::infinity();
    p.speed_limit_rad_s = std::numeric_limits<double>::infinity();
    for (const double omega : {-300.0, -1.0, 0.0, 2.0, 300.0}) {
      for (const double u_r : {-5e-3, -1e-4, 1e-4, 5e-3}) {
        const double e_a = map.voltage_V(wheel, u_r, omega);
        const sim::WheelMotorOutput out =
            sim::wheel_motor(p, e_a, omega, sim::WheelFailure::Healthy);
        EXPECT_NEAR(out.reaction_torque_Nm, u_r, 1e-12)
            << "wheel " << wheel + 1 << " omega " << omega << " u_r " << u_r;
      }
    }
  }
}

TEST(TorqueToVoltage, AtRestFrictionIsTakenInTheBreakAwayDirection) {
  const sim::WheelMotorParams p = sim::wheel_motor_params(1, sim::ModelProfile::Lab);
  EXPECT_DOUBLE_EQ(inverse_model_friction_Nm(p, 1e-3, 0.0), -p.coulomb_friction_Nm);
  EXPECT_DOUBLE_EQ(inverse_model_friction_Nm(p, -1e-3, 0.0), p.coulomb_friction_Nm);
  EXPECT_DOUBLE_EQ(inverse_model_friction_Nm(p, 0.0, 0.0), 0.0);
  // Away from rest it is Eq. 4.25: 1000 rpm -> 1.916e-3 N m (U7).
  const double omega_1000rpm = 1000.0 * 2.0 * std::numbers::pi / 60.0;
  EXPECT_NEAR(inverse_model_friction_Nm(p, 0.0, omega_1000rpm), 1.916e-3, 1e-6);
  EXPECT_NEAR(inverse_model_friction_Nm(p, 0.0, -omega_1000rpm), -1.916e-3, 1e-6);
}

TEST(TorqueToVoltage, BiasOfATenthOfAVoltChangesReactionTorqueAsU8) {
  // U8: +0.1 V on e_a changes tau_rw,i by -Kt_i 0.1 / Ra (printed Eq. 4.27).
  const double expected[4] = {-1.36667e-3, -1.33333e-3, -1.18333e-3, -1.25e-3};
  const TorqueToVoltage map = TorqueToVoltage::table_4_1(4);
  for (int wheel = 0; wheel < 4; ++wheel) {
    const double e_a = map.voltage_V(wheel, 1e-3, 50.0);
    const double delta = printed_reaction_torque(wheel, e_a + 0.1, 50.0) -
                         printed_reaction_torque(wheel, e_a, 50.0);
    EXPECT_NEAR(delta, expected[wheel], 5e-9);
  }
}

TEST(TorqueToVoltage, FactoryRejectsNonPhysicalMotors) {
  sim::WheelMotorParams p = sim::wheel_motor_params(1, sim::ModelProfile::Lab);
  p.armature_resistance_ohm = 0.0;
  EXPECT_EQ(TorqueToVoltage::make(std::span(&p, 1)).error(),
            ConfigError::motor_constant_not_positive);
  p = sim::wheel_motor_params(1, sim::ModelProfile::Lab);
  p.torque_constant_Nm_A = std::nan("");
  EXPECT_EQ(TorqueToVoltage::make(std::span(&p, 1)).error(), ConfigError::not_finite);
  EXPECT_EQ(TorqueToVoltage::make(std::span<const sim::WheelMotorParams>{}).error(),
            ConfigError::wheel_count_out_of_range);
}

TEST(WheelDriveStage, ClampsTorqueThenVoltageAndFlagsEachWheel) {
  const auto stage = WheelDriveStage::make(
      TorqueToVoltage::table_4_1(3), {.torque_limit_Nm = 8.68e-3, .voltage_limit_V = 5.0},
      std::nullopt);
  ASSERT_TRUE(stage.has_value());
  WheelVector u(3);
  u << 0.02, 1e-3, -1.0;
  WheelVector omega(3);
  omega << 0.0, 0.0, 10.0;
  const WheelDriveOutput out = stage->apply(u, omega);
  EXPECT_DOUBLE_EQ(out.wheel_torque_Nm(0), 8.68e-3);
  EXPECT_DOUBLE_EQ(out.wheel_torque_Nm(1), 1e-3);
  EXPECT_DOUBLE_EQ(out.wheel_torque_Nm(2), -8.68e-3);
  EXPECT_TRUE(out.torque_saturated.test(0));
  EXPECT_FALSE(out.torque_saturated.test(1));
  EXPECT_TRUE(out.torque_saturated.test(2));
  for (int i = 0; i < 3; ++i) {
    EXPECT_LE(std::abs(out.wheel_voltage_V(i)), 5.0);
  }
  EXPECT_FALSE(out.voltage_saturated.test(1));
}

TEST(WheelDriveStage, RejectsNonPositiveLimitsAndMismatchedDeadZone) {
  EXPECT_EQ(WheelDriveStage::make(TorqueToVoltage::table_4_1(3), {.voltage_limit_V = 0.0},
                                  std::nullopt)
                .error(),
            ConfigError::limit_not_positive);
  EXPECT_EQ(WheelDriveStage::make(TorqueToVoltage::table_4_1(3), {},
                                  DeadZoneCompensator::table_4_1(4, 0.05, DeadZoneShape::gap))
                .error(),
            ConfigError::wheel_count_out_of_range);
}

}  // namespace
}  // namespace hilstation::controllers
