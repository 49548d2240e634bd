// drivers::WheelCommand is the one place a wheel voltage command is made safe to send: these
// tests pin what it does to every entry.
#include "drivers/wheel_command.hpp"

#include <gtest/gtest.h>

#include <array>
#include <limits>

namespace hilstation::drivers {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(WheelCommand, NonFiniteEntriesBecomeZeroVoltsAndAreCounted) {
  const std::array<double, 4> volts{kNan, 1.0, -kInf, kInf};
  const WheelCommand c = WheelCommand::make(volts, 4, 5.0);
  EXPECT_EQ(c.non_finite(), 3);
  EXPECT_EQ(c.voltage_V()[0], 0.0);
  EXPECT_EQ(c.voltage_V()[1], 1.0);
  EXPECT_EQ(c.voltage_V()[2], 0.0);
  EXPECT_EQ(c.voltage_V()[3], 0.0);
  EXPECT_FALSE(c.clipped());
}

TEST(WheelCommand, EntriesBeyondTheLimitAreClampedAndFlagged) {
  const std::array<double, 3> volts{6.0, -7.5, 4.99};
  const WheelCommand c = WheelCommand::make(volts, 3, 5.0);
  EXPECT_EQ(c.voltage_V()[0], 5.0);
  EXPECT_EQ(c.voltage_V()[1], -5.0);
  EXPECT_EQ(c.voltage_V()[2], 4.99);
  EXPECT_TRUE(c.clipped());
  EXPECT_EQ(c.non_finite(), 0);
}

TEST(WheelCommand, MissingEntriesAreZeroVoltsAndTheWireMessageIsFloat32) {
  const std::array<double, 2> volts{1.25, 0.1};
  const WheelCommand c = WheelCommand::make(volts, 3, kInf);
  const protocol::WheelVoltage m = c.message();
  EXPECT_EQ(m.wheel_count, 3);
  EXPECT_EQ(m.voltage_V[0], 1.25F);
  EXPECT_EQ(m.voltage_V[1], 0.1F);
  EXPECT_EQ(m.voltage_V[2], 0.0F);
}

TEST(WheelCommand, ZeroIsTheSafeCommand) {
  const WheelCommand c = WheelCommand::zero(4);
  EXPECT_EQ(c.wheel_count(), 4);
  for (const double v : c.voltage_V()) EXPECT_EQ(v, 0.0);
  EXPECT_EQ(c.non_finite(), 0);
}

}  // namespace
}  // namespace hilstation::drivers
