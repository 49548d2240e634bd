// Dead-zone compensation (Table 4.1 bands; not in the thesis).
#include "controllers/rwa/dead_zone_compensator.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "controllers/rwa/wheel_drive.hpp"
#include "sim/attitude/wheel_motor.hpp"

namespace hilstation::controllers {
namespace {

constexpr double kRamp_V = 0.05;

TEST(DeadZoneCompensator, ZeroStaysZeroAndTheMapIsOdd) {
  for (const auto shape : {DeadZoneShape::gap, DeadZoneShape::shift}) {
    const auto dz = DeadZoneCompensator::table_4_1(4, kRamp_V, shape);
    for (int w = 0; w < 4; ++w) {
      EXPECT_EQ(dz.apply(w, 0.0, 0.3), 0.0);
      for (const double v : {1e-4, 0.03, 0.05, 0.5, 0.9, 1.15, 3.0}) {
        for (const double emf : {-0.5, 0.0, 0.2}) {
          EXPECT_DOUBLE_EQ(dz.apply(w, -v, -emf), -dz.apply(w, v, emf));
        }
      }
    }
  }
}

TEST(DeadZoneCompensator, GapShapeLiftsToTheEdgeOnlyWhenThatIsTheNearestCurrent) {
  const auto dz = DeadZoneCompensator::table_4_1(4, kRamp_V, DeadZoneShape::gap);
  // Wheel at rest (no back-EMF): 0.8 V is nearer the 1.10 V edge than open (0 current); the
  // lifted command sits 10 mV outside the band (float32 on the wire, a fuzzy board edge).
  EXPECT_DOUBLE_EQ(dz.apply(0, 0.8, 0.0), 1.11);
  EXPECT_DOUBLE_EQ(dz.apply(2, -0.8, 0.0), -1.21);
  EXPECT_DOUBLE_EQ(dz.apply(0, 0.3, 0.0), 0.0);  // nearer open than the edge
  EXPECT_DOUBLE_EQ(dz.apply(0, 2.0, 0.0), 2.0);  // outside the band: unchanged
  // Spinning wheel, e_b = 0.94 V (115 rad/s): 0.5 V asks to brake; lifting to +1.10 V would
  // drive it instead, so the windings are left open.
  EXPECT_DOUBLE_EQ(dz.apply(0, 0.5, 0.94), 0.0);
  // Wanting a little zero-ish current at that speed: open.
  EXPECT_DOUBLE_EQ(dz.apply(0, 0.96, 0.94), 0.0);
  // Wanting more drive than e_b gives: the edge is the nearest current.
  EXPECT_DOUBLE_EQ(dz.apply(0, 1.05, 0.5), 1.11);
}

TEST(DeadZoneCompensator, LiftedCommandStaysOutsideTheBandAfterFloat32Rounding) {
  // 1.15 V sent as float32 is 1.1499999762 V: a command exactly at wheel 2's 1.15 V edge
  // would leave its windings open on the board.
  const auto dz = DeadZoneCompensator::table_4_1(4, kRamp_V, DeadZoneShape::gap);
  for (int wheel = 0; wheel < 4; ++wheel) {
    const auto params = sim::wheel_motor_params(wheel + 1, sim::ModelProfile::Lab);
    for (const double v : {0.9 * params.dead_zone_V, params.dead_zone_V}) {
      const float sent = static_cast<float>(dz.apply(wheel, v, 0.0));
      EXPECT_TRUE(sim::wheel_motor(params, sent, 0.0, sim::WheelFailure::Healthy).windings_energised)
          << "wheel " << wheel + 1 << " command " << v;
    }
  }
}

TEST(DeadZoneCompensator, ShiftShapeAddsTheBandAndIsContinuousAtTheRamp) {
  const auto dz = DeadZoneCompensator::table_4_1(4, kRamp_V, DeadZoneShape::shift);
  EXPECT_DOUBLE_EQ(dz.apply(0, 0.2, 0.0), 1.30);
  EXPECT_DOUBLE_EQ(dz.apply(1, -2.0, 0.0), -3.15);
  EXPECT_DOUBLE_EQ(dz.apply(0, 0.025, 0.0), 0.025 * (kRamp_V + 1.10) / kRamp_V);
  EXPECT_NEAR(dz.apply(0, kRamp_V * (1.0 - 1e-12), 0.0), dz.apply(0, kRamp_V, 0.0), 1e-9);
}

TEST(DeadZoneCompensator, SmallTorqueCommandMovesTheSimWheelOnlyWithCompensation) {
  // 8 mNm demanded at rest: Eq. 4.28 asks for ~0.6 V, inside the 1.10 V band of wheel 1, so the
  // sim board (gap dead zone) applies nothing; compensated, the wheel breaks away.
  const sim::WheelMotorParams p = sim::wheel_motor_params(1, sim::ModelProfile::Lab);
  ASSERT_GT(p.dead_zone_V, 1.0);
  const TorqueToVoltage map = TorqueToVoltage::make(std::span(&p, 1)).value();
  const double e_a = map.voltage_V(0, -8e-3, 0.0);
  ASSERT_LT(std::abs(e_a), p.dead_zone_V);
  const auto plain = sim::wheel_motor(p, e_a, 0.0, sim::WheelFailure::Healthy);
  EXPECT_EQ(plain.motor_torque_Nm, 0.0);
  const auto dz = DeadZoneCompensator::from_motors(std::span(&p, 1), kRamp_V, DeadZoneShape::gap);
  ASSERT_TRUE(dz.has_value());
  const auto compensated =
      sim::wheel_motor(p, dz->apply(0, e_a, 0.0), 0.0, sim::WheelFailure::Healthy);
  EXPECT_TRUE(compensated.windings_energised);
  EXPECT_LT(compensated.reaction_torque_Nm, 0.0);  // same sign as demanded
}

TEST(DeadZoneCompensator, FactoryRejectsNegativeBandsAndRampWiderThanGap) {
  WheelVector bands(2);
  bands << 1.1, -0.1;
  EXPECT_EQ(DeadZoneCompensator::make(bands, 0.05, DeadZoneShape::shift).error(),
            ConfigError::gain_negative);
  bands << 1.1, 1.2;
  EXPECT_FALSE(DeadZoneCompensator::make(bands, 1.15, DeadZoneShape::gap).has_value());
  EXPECT_TRUE(DeadZoneCompensator::make(bands, 1.15, DeadZoneShape::shift).has_value());
}

}  // namespace
}  // namespace hilstation::controllers
