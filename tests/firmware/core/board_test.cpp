// The board lifecycle of firmware/core/board.c (docs/emulator.md "Board rules", and the one
// change: a board_status at once when the watchdog trips), run on a wheel board.

#include <gtest/gtest.h>

#include <functional>
#include <random>

#include "firmware/firmware_test_support.hpp"

namespace hilstation::firmware_test {
namespace {

fw_wheel_config three_wheels() {
  return fw_wheel_config{.wheel_count = 3, .supply_V = 5.0F, .voltage_limit_V = 5.0F,
                         .speed_limit_rad_s = 523.6F, .tach_filter_alpha = 1.0F};
}

class BoardLifecycle : public ::testing::Test {
 protected:
  void SetUp() override { bench.init_wheels(three_wheels()); }
  // Arms at the current time and drops the answer.
  void arm_now() {
    bench.send(arm(true));
    ASSERT_EQ(messages_of<protocol::BoardStatus>(bench.take()).size(), 1u);
  }
  Bench bench;
};

TEST_F(BoardLifecycle, PowersUpDisarmedWithZeroDutyOnEveryWheel) {
  EXPECT_FALSE(bench.board().armed);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(bench.port().wheel_duty[i], 0);
}

TEST_F(BoardLifecycle, TransmitsNothingBeforeAValidFrameForIt) {
  bench.run_to(5000);
  EXPECT_TRUE(bench.take().empty());
  bench.send(volts({1.0F, 1.0F, 1.0F}, 1, 7));  // another board's
  bench.run_to(7000);
  EXPECT_TRUE(bench.take().empty());
}

TEST_F(BoardLifecycle, HelloToTheHostIdIsAnsweredWithTheWheelBoardsHello) {
  bench.send({.board_id = 0, .seq = 0, .message = protocol::Hello{}});
  const auto frames = bench.take();
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].board_id, 1);
  EXPECT_EQ(std::get<protocol::Hello>(frames[0].message),
            (protocol::Hello{.board_kind = protocol::BoardKind::WheelBoard, .channel_count = 3,
                             .firmware_version = {1, 0, 0}}));
}

TEST_F(BoardLifecycle, HeartbeatIsAnsweredWithTheUptime) {
  bench.advance_to(123456);
  bench.send({.board_id = 1, .seq = 0, .message = protocol::Heartbeat{.uptime_ms = 9}});
  const auto beats = messages_of<protocol::Heartbeat>(bench.take());
  ASSERT_EQ(beats.size(), 1u);
  EXPECT_EQ(beats[0].uptime_ms, 123456u);
}

TEST_F(BoardLifecycle, ArmAndDisarmAreAnsweredAtOnceWithTheArmedFlag) {
  bench.send(arm(true));
  auto status = messages_of<protocol::BoardStatus>(bench.take());
  ASSERT_EQ(status.size(), 1u);
  EXPECT_EQ(status[0].flags, protocol::board_flag::kArmed);
  bench.send(arm(false));
  status = messages_of<protocol::BoardStatus>(bench.take());
  ASSERT_EQ(status.size(), 1u);
  EXPECT_EQ(status[0].flags, 0);
}

TEST_F(BoardLifecycle, FramesForAnotherBoardIdAreIgnored) {
  bench.send(arm(true, 9));
  bench.send(volts({1.0F, 1.0F, 1.0F}, 3, 9));
  EXPECT_TRUE(bench.take().empty());
  EXPECT_FALSE(bench.board().armed);
  EXPECT_EQ(bench.board().stats.frames_ignored, 2u);
  EXPECT_EQ(bench.board().stats.frames_rx, 0u);
  bench.run_to(10);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(bench.port().wheel_duty[i], 0);
}

TEST_F(BoardLifecycle, BroadcastFramesAreTaken) {
  bench.send(arm(true, 255));
  EXPECT_TRUE(bench.board().armed);
  EXPECT_EQ(messages_of<protocol::BoardStatus>(bench.take()).size(), 1u);
}

TEST_F(BoardLifecycle, SendsABoardStatusEverySecondOnceTalking) {
  bench.advance_to(100);
  bench.send({.board_id = 1, .seq = 0, .message = protocol::Heartbeat{}});
  (void)bench.take();
  bench.run_to(3100);
  EXPECT_EQ(messages_of<protocol::BoardStatus>(bench.take()).size(), 3u);
}

TEST_F(BoardLifecycle, RepliesCarryOneSequenceCounterOverAllTypes) {
  bench.send({.board_id = 1, .seq = 0, .message = protocol::Hello{}});
  bench.send(arm(true));
  bench.send(volts({0.0F, 0.0F, 0.0F}));
  const auto frames = bench.take();
  ASSERT_EQ(frames.size(), 3u);
  for (std::uint16_t i = 0; i < 3; ++i) EXPECT_EQ(frames[i].seq, i);
}

TEST_F(BoardLifecycle, WatchdogTripsAtTheTickOfItsTimeoutAndSaysSoAtOnce) {
  bench.advance_to(1000);
  arm_now();
  bench.send(volts({1.0F, 1.0F, 1.0F}));  // feeds it at 1000: deadline 1250
  (void)bench.take();
  bench.run_to(1249);
  EXPECT_FALSE(bench.board().watchdog_active);
  EXPECT_GT(bench.port().wheel_duty[0], 0);
  EXPECT_TRUE(bench.take().empty());
  bench.run_to(1250);
  EXPECT_TRUE(bench.board().watchdog_active);
  EXPECT_EQ(bench.port().wheel_duty[0], 0);
  const auto status = messages_of<protocol::BoardStatus>(bench.take());
  ASSERT_EQ(status.size(), 1u);
  EXPECT_EQ(status[0].flags, protocol::board_flag::kArmed | protocol::board_flag::kWatchdogActive);
  EXPECT_EQ(status[0].watchdog_trips, 1);
}

TEST_F(BoardLifecycle, WatchdogTripFallsAtItsTickWhenThePollComesLate) {
  arm_now();
  bench.send(volts({1.0F, 1.0F, 1.0F}));
  (void)bench.take();
  bench.advance_to(900);  // one late poll: the ticks are caught up one by one
  EXPECT_TRUE(bench.board().watchdog_active);
  EXPECT_EQ(bench.board().stats.watchdog_trips, 1u);
  const auto status = messages_of<protocol::BoardStatus>(bench.take());
  ASSERT_EQ(status.size(), 1u);
  EXPECT_TRUE(status[0].flags & protocol::board_flag::kWatchdogActive);
}

TEST_F(BoardLifecycle, ArmFeedsTheWatchdogSoAHostThatSendsNothingTripsIt) {
  arm_now();
  bench.run_to(249);
  EXPECT_FALSE(bench.board().watchdog_active);
  bench.run_to(250);
  EXPECT_TRUE(bench.board().watchdog_active);
}

TEST_F(BoardLifecycle, HeartbeatDoesNotFeedTheWatchdog) {
  arm_now();
  for (std::uint32_t t = 100; t <= 300; t += 100) {
    bench.advance_to(t);
    bench.send({.board_id = 1, .seq = 0, .message = protocol::Heartbeat{}});
  }
  EXPECT_TRUE(bench.board().watchdog_active);
}

TEST_F(BoardLifecycle, OneTripIsCountedOnceAndTheNextCommandClearsIt) {
  arm_now();
  bench.run_to(2000);
  EXPECT_EQ(bench.board().stats.watchdog_trips, 1u);
  bench.send(volts({2.0F, 2.0F, 2.0F}, 5));
  EXPECT_FALSE(bench.board().watchdog_active);
  bench.run_to(2001);
  EXPECT_GT(bench.port().wheel_duty[0], 0);
  bench.run_to(2250);
  EXPECT_EQ(bench.board().stats.watchdog_trips, 2u);
}

TEST_F(BoardLifecycle, ACorruptedCommandNeverFeedsTheWatchdogNorMovesAWheel) {
  arm_now();
  auto wire = wire_of(volts({3.0F, 3.0F, 3.0F}, 4));
  wire[2] ^= 0x10;  // the version byte: stuffing intact, CRC wrong
  bench.send_bytes(wire);
  EXPECT_TRUE(bench.take().empty());  // not answered
  bench.run_to(249);
  EXPECT_EQ(bench.port().wheel_duty[0], 0);
  bench.run_to(250);
  EXPECT_TRUE(bench.board().watchdog_active);
  const auto status = messages_of<protocol::BoardStatus>(bench.take());
  ASSERT_EQ(status.size(), 1u);
  EXPECT_EQ(status[0].crc_errors, 1);
}

TEST_F(BoardLifecycle, ReArmingForgetsTheStoredCommand) {
  arm_now();
  bench.send(volts({2.0F, 2.0F, 2.0F}));
  bench.run_to(10);
  EXPECT_GT(bench.port().wheel_duty[0], 0);
  bench.send(arm(false));
  bench.send(arm(true));
  bench.run_to(20);
  EXPECT_EQ(bench.port().wheel_duty[0], 0);
}

TEST_F(BoardLifecycle, HostLostDisarmsZeroesTheWheelsAndSilencesTheBoard) {
  arm_now();
  bench.send(volts({2.0F, 2.0F, 2.0F}));
  bench.run_to(10);
  fw_board_host_lost(&bench.board());
  bench.run_to(11);
  EXPECT_FALSE(bench.board().armed);
  EXPECT_EQ(bench.port().wheel_duty[0], 0);
  (void)bench.take();
  bench.run_to(5000);
  EXPECT_TRUE(bench.take().empty());
}

TEST_F(BoardLifecycle, KicksTheHardwareWatchdogOnEveryPoll) {
  const auto before = bench.port().watchdog_kicks;
  bench.run_to(100);
  EXPECT_EQ(bench.port().watchdog_kicks - before, 100u);
}

TEST_F(BoardLifecycle, TimeWrapsAt32BitsWithoutTrippingOrStalling) {
  bench.port().now_ms = 0xFFFFFF00U;
  bench.init_wheels(three_wheels());
  arm_now();
  for (std::uint32_t k = 1; k <= 8; ++k) {  // 0xFFFFFF00 + 800 wraps to 0x220
    bench.advance_to(0xFFFFFF00U + 100 * k);
    bench.send(volts({1.0F, 1.0F, 1.0F}));
    ASSERT_FALSE(bench.board().watchdog_active) << k;
  }
  bench.run_to(0x220 + 249);
  EXPECT_FALSE(bench.board().watchdog_active);
  bench.run_to(0x220 + 250);
  EXPECT_TRUE(bench.board().watchdog_active);
}

// Issue 10: 10 s of line noise at 57600 Bd (5760 bytes/s): random bytes, and arm and command
// frames with one bit flipped (CRC-16 catches every single-bit error), never arm a board or move
// an output.
void feed_noise(Bench& bench, std::uint8_t board_id, const std::function<void()>& check) {
  std::mt19937_64 rng(30);
  const std::vector<protocol::Frame> frames = {arm(true, board_id), volts({3.0F, 3.0F, 3.0F}),
                                               valves(0x11, 0, board_id)};
  for (std::uint32_t t = 1; t <= 10000; ++t) {
    std::vector<std::uint8_t> bytes;
    if (rng() % 4 == 0) {
      bytes = wire_of(frames[rng() % frames.size()]);
      bytes[1 + rng() % (bytes.size() - 2)] ^= static_cast<std::uint8_t>(1U << (rng() % 8));
    }
    while (bytes.size() < 6) bytes.push_back(static_cast<std::uint8_t>(rng()));
    ASSERT_EQ(fw_host_port_feed(&bench.port(), bytes.data(), bytes.size()), bytes.size());
    bench.advance_to(t);
    check();
  }
}

TEST(BoardNoise, TenSecondsOfNoiseNeverArmTheWheelBoardOrMoveAWheel) {
  Bench bench;
  bench.init_wheels(fw_wheel_config{.wheel_count = 3, .supply_V = 5.0F, .voltage_limit_V = 5.0F,
                                    .speed_limit_rad_s = 523.6F, .tach_filter_alpha = 1.0F});
  feed_noise(bench, 1, [&] {
    ASSERT_FALSE(bench.board().armed);
    for (int i = 0; i < 3; ++i) ASSERT_EQ(bench.port().wheel_duty[i], 0);
  });
  EXPECT_GT(bench.board().decoder.stats.crc_errors, 1000u);
  EXPECT_EQ(bench.board().stats.commands_applied, 0u);
}

TEST(BoardNoise, TenSecondsOfNoiseNeverArmTheValveBoardOrOpenAValve) {
  Bench bench;
  bench.init_valves(fw_valve_config{.open_delay_ms = 10, .close_delay_ms = 10, .min_on_ms = 20});
  feed_noise(bench, 2, [&] {
    ASSERT_FALSE(bench.board().armed);
    ASSERT_EQ(bench.port().valve_coils, 0);
  });
  EXPECT_GT(bench.board().decoder.stats.crc_errors, 1000u);
}

}  // namespace
}  // namespace hilstation::firmware_test
