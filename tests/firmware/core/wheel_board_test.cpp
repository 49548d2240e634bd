// The wheel application of firmware/core/wheel_board.c: voltage to PWM duty and direction with
// the limit, refused commands, the tachometer filter and the per-wheel status bits.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "firmware/core/crc16.h"
#include "firmware/core/pack.h"
#include "firmware/firmware_test_support.hpp"

namespace hilstation::firmware_test {
namespace {

class WheelBoard : public ::testing::Test {
 protected:
  void SetUp() override { init(1.0F); }
  void init(float alpha) {
    bench.init_wheels(fw_wheel_config{.wheel_count = 3, .supply_V = 5.0F, .voltage_limit_V = 4.0F,
                                      .speed_limit_rad_s = 500.0F, .tach_filter_alpha = alpha});
  }
  void arm_now() {
    bench.send(arm(true));
    (void)bench.take();
  }
  // The last wheel_speed the board sent.
  protocol::WheelSpeed last_report() {
    const auto reports = messages_of<protocol::WheelSpeed>(bench.take());
    EXPECT_FALSE(reports.empty());
    return reports.empty() ? protocol::WheelSpeed{} : reports.back();
  }
  // A wheel_voltage packet with `value` in wheel 1, which protocol::encode would refuse to build.
  static std::vector<std::uint8_t> wire_with_wheel1(float value) {
    std::uint8_t packet[FW_MAX_PACKET_BYTES] = {1, FW_MSG_WHEEL_VOLTAGE, 1, 9, 0, 3};
    fw_put_f32(packet + 6, value);
    fw_put_f32(packet + 10, 1.0F);
    fw_put_f32(packet + 14, 1.0F);
    fw_put_u16(packet + 18, fw_crc16_update(FW_CRC16_INIT, packet, 18));
    std::vector<std::uint8_t> wire(FW_MAX_WIRE_BYTES, 0);
    wire.resize(fw_cobs_encode(packet, 20, wire.data() + 1) + 2);
    wire.back() = 0;
    return wire;
  }
  Bench bench;
};

TEST_F(WheelBoard, AnArmedCommandSetsDutyAndDirectionAndIsAnsweredWithItsSeq) {
  arm_now();
  bench.send(volts({1.25F, -2.5F, 0.0F}, 77));
  EXPECT_EQ(last_report().ack_seq, 77);
  bench.run_to(1);
  EXPECT_EQ(bench.port().wheel_duty[0], 16384);  // 1.25 / 5 of 65535, rounded
  EXPECT_FALSE(bench.port().wheel_reverse[0]);
  EXPECT_EQ(bench.port().wheel_duty[1], 32768);
  EXPECT_TRUE(bench.port().wheel_reverse[1]);
  EXPECT_EQ(bench.port().wheel_duty[2], 0);
  EXPECT_NEAR(fw_host_port_wheel_V(&bench.port(), 1, 5.0F), -2.5F, 5.0F / 65535.0F);
}

TEST_F(WheelBoard, AVoltageBeyondTheLimitIsClippedAndFlagged) {
  arm_now();
  bench.send(volts({4.5F, -9.0F, 4.0F}));
  const auto report = last_report();
  EXPECT_EQ(report.status[0], protocol::wheel_flag::kVoltageLimited);
  EXPECT_EQ(report.status[1], protocol::wheel_flag::kVoltageLimited);
  EXPECT_EQ(report.status[2], 0);  // at the limit is not beyond it
  bench.run_to(1);
  EXPECT_FLOAT_EQ(fw_host_port_wheel_V(&bench.port(), 0, 5.0F), 4.0F);
  EXPECT_FLOAT_EQ(fw_host_port_wheel_V(&bench.port(), 1, 5.0F), -4.0F);
}

TEST_F(WheelBoard, ACommandWhileDisarmedHoldsZeroAndIsAnsweredWithZeroedOnEveryWheel) {
  bench.send(volts({2.0F, 2.0F, 2.0F}, 5));
  const auto report = last_report();
  EXPECT_EQ(report.ack_seq, 5);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(report.status[i], protocol::wheel_flag::kWatchdogZeroed);
  bench.run_to(5);
  EXPECT_EQ(bench.port().wheel_duty[0], 0);
  EXPECT_EQ(bench.board().stats.commands_disarmed, 1u);
}

TEST_F(WheelBoard, AWheelCountOtherThanTheBoardsIsRefusedAndNotAnswered) {
  arm_now();
  bench.send(volts({1.0F, 1.0F, 1.0F, 1.0F}));
  EXPECT_TRUE(bench.take().empty());
  EXPECT_EQ(bench.board().stats.commands_refused, 1u);
  bench.run_to(1);
  EXPECT_EQ(bench.port().wheel_duty[0], 0);
}

TEST_F(WheelBoard, NaNAndInfinityAreRefusedNeverAppliedAndNeverFeedTheWatchdog) {
  arm_now();
  const float bad[] = {std::numeric_limits<float>::quiet_NaN(),
                       std::numeric_limits<float>::infinity(),
                       -std::numeric_limits<float>::infinity()};
  for (const float value : bad) bench.send_bytes(wire_with_wheel1(value));
  EXPECT_TRUE(bench.take().empty());
  EXPECT_EQ(bench.board().decoder.stats.non_finite, 3u);
  bench.run_to(249);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(bench.port().wheel_duty[i], 0);
  bench.run_to(250);
  EXPECT_TRUE(bench.board().watchdog_active);
  // The same packet with a finite value is taken: the test's packet is well formed.
  bench.send_bytes(wire_with_wheel1(1.0F));
  EXPECT_EQ(last_report().ack_seq, 9);
}

TEST_F(WheelBoard, ReportsTheLastTachometerSampleUnfilteredWithAlphaOne) {
  bench.port().tach_rad_s[0] = 12.5F;
  bench.port().tach_rad_s[1] = -3.0F;
  bench.run_to(1);
  bench.send(volts({0.0F, 0.0F, 0.0F}));
  const auto report = last_report();
  EXPECT_EQ(report.speed_rad_s[0], 12.5F);
  EXPECT_EQ(report.speed_rad_s[1], -3.0F);
}

TEST_F(WheelBoard, TheTachometerFilterIsAFirstOrderLowPassOnMillisecondSamples) {
  init(0.5F);
  bench.run_to(1);  // samples 0
  bench.port().tach_rad_s[0] = 8.0F;
  bench.run_to(3);  // two samples of 8: 4, then 6
  bench.send(volts({0.0F, 0.0F, 0.0F}));
  EXPECT_FLOAT_EQ(last_report().speed_rad_s[0], 6.0F);
}

TEST_F(WheelBoard, AWheelAtItsSpeedLimitIsFlagged) {
  bench.port().tach_rad_s[2] = -500.0F;
  bench.run_to(1);
  arm_now();
  bench.send(volts({0.0F, 0.0F, 0.0F}));
  const auto report = last_report();
  EXPECT_EQ(report.status[2], protocol::wheel_flag::kSpeedLimited);
  EXPECT_EQ(report.status[0], 0);
}

TEST_F(WheelBoard, ADriverFaultFlagsTheWheelAndTheBoard) {
  bench.port().wheel_failed[1] = true;
  arm_now();
  bench.send(volts({9.0F, 9.0F, 9.0F}));
  const auto report = last_report();
  EXPECT_EQ(report.status[1], protocol::wheel_flag::kFailed);  // not also voltage limited
  EXPECT_EQ(report.status[0], protocol::wheel_flag::kVoltageLimited);
  bench.run_to(1000);
  const auto status = messages_of<protocol::BoardStatus>(bench.take());
  ASSERT_EQ(status.size(), 1u);
  EXPECT_TRUE(status[0].flags & protocol::board_flag::kFault);
}

TEST_F(WheelBoard, PeriodicReportsWhenNoneWentOutForTheReportPeriod) {
  fw_board_config config = board_config(1);
  config.report_period_ms = 20;
  bench.init_wheels(fw_wheel_config{.wheel_count = 3, .supply_V = 5.0F, .voltage_limit_V = 4.0F,
                                    .speed_limit_rad_s = 500.0F, .tach_filter_alpha = 1.0F},
                    config);
  bench.send(arm(true));
  bench.run_to(10);
  bench.send(volts({0.0F, 0.0F, 0.0F}, 3));  // a report at 10: the next periodic one at 30
  (void)bench.take();
  bench.run_to(29);
  EXPECT_TRUE(messages_of<protocol::WheelSpeed>(bench.take()).empty());
  bench.run_to(30);
  EXPECT_EQ(last_report().ack_seq, 3);
}

}  // namespace
}  // namespace hilstation::firmware_test
