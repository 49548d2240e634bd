// The ATmega2560 build of the firmware (build/firmware/avr/*.elf) in simavr: docs/protocol.md's
// golden frames fed into the simulated USART0, the replies decoded by protocol/, and the PWM,
// direction, valve and ADC pins read and driven in the simulated MCU. The seed of the
// firmware-in-the-loop bench (issue 10).

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "daemon/emulator/simulated_avr.hpp"
#include "protocol/frame_decoder.hpp"
#include "support/firmware_elf.hpp"
#include "support/golden_frames.hpp"

namespace hilstation::firmware_sim {
namespace {

using daemon::SimulatedAvr;
using namespace daemon::atmega2560;

constexpr std::uint32_t kClock_Hz = SimulatedAvr::kClock_Hz;

template <class T>
std::vector<T> messages_of(const std::vector<protocol::Frame>& frames) {
  std::vector<T> out;
  for (const auto& f : frames) {
    if (const auto* m = std::get_if<T>(&f.message)) out.push_back(*m);
  }
  return out;
}

// Golden frames by their order in docs/protocol.md.
enum Golden : std::size_t { kHelloHost, kHelloWheel, kHeartbeat, kArm, kBoardStatus, kVolts4,
                            kVolts3, kWheelSpeed, kValveCommand, kValveReport };

TEST(AvrWheelBoard, AnswersTheGoldenHelloArmAndWheelVoltageAndDrivesItsPins) {
  const auto golden = test::golden_wire_frames();
  ASSERT_EQ(golden.size(), 10u);
  SimulatedAvr mcu(test::firmware_elf("wheel_board"), 4);
  ASSERT_TRUE(mcu.run_ms(5));
  EXPECT_TRUE(mcu.take().empty());  // silent until spoken to

  mcu.send(golden[kHelloHost]);
  ASSERT_TRUE(mcu.run_ms(10));
  auto hellos = messages_of<protocol::Hello>(mcu.take());
  ASSERT_EQ(hellos.size(), 1u);
  EXPECT_EQ(hellos[0], (protocol::Hello{.board_kind = protocol::BoardKind::WheelBoard,
                                        .channel_count = 4, .firmware_version = {1, 0, 0}}));

  mcu.send(golden[kArm]);
  ASSERT_TRUE(mcu.run_ms(10));
  auto status = messages_of<protocol::BoardStatus>(mcu.take());
  ASSERT_EQ(status.size(), 1u);
  EXPECT_EQ(status[0].flags, protocol::board_flag::kArmed);

  mcu.send(golden[kVolts4]);  // seq 7: 0.5, -1.25, 0, 2 V of a 5 V supply
  ASSERT_TRUE(mcu.run_ms(20));  // 27 bytes in and 33 out at 57600 Bd: 10.5 ms
  const auto speeds = messages_of<protocol::WheelSpeed>(mcu.take());
  ASSERT_EQ(speeds.size(), 1u);
  EXPECT_EQ(speeds[0].ack_seq, 7);
  EXPECT_EQ(speeds[0].wheel_count, 4);
  // Duty of an 800-count period, high for OCR + 1 counts: 10 %, 25 %, off, 40 %; wheel 2
  // reversed on PA1.
  EXPECT_EQ(mcu.reg16(kOcr1a), 79);
  EXPECT_EQ(mcu.reg16(kOcr1b), 199);
  EXPECT_EQ(mcu.reg16(kOcr3b), 319);
  EXPECT_TRUE(mcu.reg8(kTccr1a) & kCom1a1);
  EXPECT_FALSE(mcu.reg8(kTccr3a) & kCom1a1);  // COM3A1: wheel 3 at 0 V is disconnected
  EXPECT_EQ(mcu.reg8(kPortA) & 0x0F, 0x02);

  // No command for the watchdog time (250 ms from the last at 30 ms): a board_status at
  // once, every PWM output disconnected.
  ASSERT_TRUE(mcu.run_ms(225));
  EXPECT_TRUE(mcu.take().empty());
  ASSERT_TRUE(mcu.run_ms(15));
  status = messages_of<protocol::BoardStatus>(mcu.take());
  ASSERT_EQ(status.size(), 1u);
  EXPECT_EQ(status[0].flags, protocol::board_flag::kArmed | protocol::board_flag::kWatchdogActive);
  EXPECT_EQ(status[0].watchdog_trips, 1);
  EXPECT_FALSE(mcu.reg8(kTccr1a) & (kCom1a1 | kCom1b1));
  EXPECT_FALSE(mcu.reg8(kTccr3a) & (kCom1a1 | kCom1b1));
}

TEST(AvrWheelBoard, ReportsTheTachometerVoltageOnTheAdcAsSpeed) {
  SimulatedAvr mcu(test::firmware_elf("wheel_board"), 3);
  mcu.set_adc_mV(0, 3750);  // 768 counts: +256 of 512 = half of +523.6 rad/s
  mcu.set_adc_mV(1, 1250);  // 256 counts: -261.8 rad/s
  ASSERT_TRUE(mcu.run_ms(100));  // the filter settles (4.5 ms time constant)
  ASSERT_TRUE(mcu.send(
      protocol::Frame{.board_id = 1,
                      .seq = 3,
                      .message = protocol::WheelVoltage{.wheel_count = 3, .voltage_V = {}}}));
  ASSERT_TRUE(mcu.run_ms(20));
  const auto speeds = messages_of<protocol::WheelSpeed>(mcu.take());
  ASSERT_EQ(speeds.size(), 1u);
  EXPECT_EQ(speeds[0].wheel_count, 3);  // the straps
  EXPECT_NEAR(speeds[0].speed_rad_s[0], 261.8F, 1.1F);  // one ADC count is 1.02 rad/s
  EXPECT_NEAR(speeds[0].speed_rad_s[1], -261.8F, 1.1F);
  EXPECT_EQ(speeds[0].status[0], protocol::wheel_flag::kWatchdogZeroed);  // disarmed
}

TEST(AvrValveBoard, OpensTheGoldenValveCommandsValvesOnPortCAndClosesThemOnTheWatchdog) {
  const auto golden = test::golden_wire_frames();
  ASSERT_EQ(golden.size(), 10u);
  SimulatedAvr mcu(test::firmware_elf("valve_board"), 4);
  ASSERT_TRUE(mcu.run_ms(5));
  ASSERT_TRUE(
      mcu.send(protocol::Frame{.board_id = 2, .seq = 0, .message = protocol::Arm{.armed = true}}));
  ASSERT_TRUE(mcu.run_ms(10));
  ASSERT_EQ(messages_of<protocol::BoardStatus>(mcu.take()).size(), 1u);
  mcu.send(golden[kValveCommand]);  // seq 3: valves 1 and 6
  ASSERT_TRUE(mcu.run_ms(5));
  const auto reports = messages_of<protocol::ValveReport>(mcu.take());
  ASSERT_EQ(reports.size(), 1u);
  EXPECT_EQ(reports[0].ack_seq, 3);
  EXPECT_EQ(reports[0].status, 0);
  EXPECT_EQ(mcu.reg8(kPortC), 0x21);
  ASSERT_TRUE(mcu.run_ms(250));
  EXPECT_EQ(mcu.reg8(kPortC), 0x00);
  const auto status = messages_of<protocol::BoardStatus>(mcu.take());
  ASSERT_EQ(status.size(), 1u);
  EXPECT_TRUE(status[0].flags & protocol::board_flag::kWatchdogActive);
}

// Runs a board at its session rate for 2 s (a command and its report each period) in simavr,
// which counts the MCU's cycles exactly. Printed and returned: the worst poll (a frame handled,
// its report encoded and queued, a control tick) and the core's share of the 16 MHz: the cycles
// of every poll beyond those of an idle one (no tick, no byte), interrupts included.
struct LoadFigures {
  std::uint64_t worst_poll = 0;
  std::uint64_t idle_poll = 0;
  double load = 0.0;
};

template <class Report>
LoadFigures measure_load(const char* board, std::uint8_t board_id, double rate_Hz,
                         const protocol::Message& command) {
  SimulatedAvr mcu(test::firmware_elf(board), 4);
  EXPECT_TRUE(mcu.run_ms(5));
  EXPECT_TRUE(mcu.send(
      protocol::Frame{.board_id = board_id, .seq = 0, .message = protocol::Arm{.armed = true}}));
  EXPECT_TRUE(mcu.run_ms(10));
  EXPECT_TRUE(mcu.record_calls(test::firmware_elf(board), "fw_board_poll"));
  const int periods = static_cast<int>(2.0 * rate_Hz);
  for (int k = 0; k < periods; ++k) {
    EXPECT_TRUE(mcu.send(protocol::Frame{
        .board_id = board_id, .seq = static_cast<std::uint16_t>(k + 1), .message = command}));
    EXPECT_TRUE(mcu.run_ms(1000.0 / rate_Hz));
  }
  EXPECT_EQ(messages_of<Report>(mcu.take()).size(), static_cast<std::size_t>(periods));
  LoadFigures f;
  const auto& polls = mcu.call_cycles();
  f.worst_poll = *std::max_element(polls.begin(), polls.end());
  f.idle_poll = *std::min_element(polls.begin(), polls.end());
  std::uint64_t total = 0;
  for (const auto cycles : polls) total += cycles;
  f.load = static_cast<double>(total - f.idle_poll * polls.size()) / static_cast<double>(total);
  std::printf("%s at %.0f Hz: worst poll %llu cycles (%.0f us), idle poll %llu cycles, "
              "load %.2f %% of 16 MHz\n",
              board, rate_Hz, static_cast<unsigned long long>(f.worst_poll),
              static_cast<double>(f.worst_poll) / 16.0,
              static_cast<unsigned long long>(f.idle_poll), 100.0 * f.load);
  return f;
}

// Issue 10: the core stays under 10 % of the MCU at the session rates (config/rwa_*.toml: 50 Hz,
// here with 4 wheels; config/safe_*.toml: 10 Hz), and no poll takes a millisecond (the next
// tick would come late).
TEST(AvrBoardTiming, TheCoreStaysUnderTenPercentOfTheMcuAtTheSessionRates) {
  const auto wheels = measure_load<protocol::WheelSpeed>(
      "wheel_board", 1, 50.0,
      protocol::WheelVoltage{.wheel_count = 4, .voltage_V = {1.0F, -2.0F, 3.0F, -4.0F}});
  EXPECT_LT(wheels.load, 0.10);
  EXPECT_LT(wheels.worst_poll, kClock_Hz / 1000);
  const auto valves = measure_load<protocol::ValveReport>("valve_board", 2, 10.0,
                                                          protocol::ValveCommand{.open_mask = 0x11});
  EXPECT_LT(valves.load, 0.10);
  EXPECT_LT(valves.worst_poll, kClock_Hz / 1000);
}

}  // namespace
}  // namespace hilstation::firmware_sim
