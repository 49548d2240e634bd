// The valve application of firmware/core/valve_board.c: the opposing-valve interlock, the
// minimum on-time, the valve position model and the safe states.

#include <gtest/gtest.h>

#include <random>

#include "controllers/safe/safe_thruster_firing.hpp"
#include "firmware/core/valve_board.h"
#include "firmware/firmware_test_support.hpp"
#include "sim/safe/valve_bank.hpp"

namespace hilstation::firmware_test {
namespace {

constexpr std::uint8_t kLt = 1U << 0;
constexpr std::uint8_t kLb = 1U << 1;
constexpr std::uint8_t kRt = 1U << 2;
constexpr std::uint8_t kBl = 1U << 4;
constexpr std::uint8_t kTr = 1U << 7;

class ValveBoard : public ::testing::Test {
 protected:
  void SetUp() override {
    bench.init_valves(fw_valve_config{.open_delay_ms = 10, .close_delay_ms = 10, .min_on_ms = 20});
    bench.send(arm(true, 2));
    (void)bench.take();
  }
  protocol::ValveReport last_report() {
    const auto reports = messages_of<protocol::ValveReport>(bench.take());
    EXPECT_FALSE(reports.empty());
    return reports.empty() ? protocol::ValveReport{} : reports.back();
  }
  std::uint8_t coils() { return bench.port().valve_coils; }
  Bench bench;
};

TEST(ValveInterlock, ClosesEachAxisWhoseOpposingSidesAreBothCommanded) {
  EXPECT_EQ(fw_valve_interlock(kLt | kRt | kBl), kBl);
  EXPECT_EQ(fw_valve_interlock(kLt | kLb | kBl | kTr), kLt | kLb);
  EXPECT_EQ(fw_valve_interlock(0xFF), 0);
  EXPECT_EQ(fw_valve_interlock(kLt | kBl), kLt | kBl);
}

TEST(ValveInterlock, AgreesWithTheControllersInterlockOnEveryMask) {
  for (unsigned mask = 0; mask < 256; ++mask) {
    EXPECT_EQ(fw_valve_interlock(static_cast<std::uint8_t>(mask)),
              controllers::interlock(sim::ValveMask{mask}).to_ulong())
        << mask;
  }
}

// sim::ValveBank is the model the C++ emulator steps today; the firmware's coils and position
// model must match it millisecond for millisecond, so that moving the emulator onto the
// firmware changes nothing the host can see.
TEST_F(ValveBoard, CoilsAndModelledPositionsMatchSimValveBankOnRandomCommands) {
  sim::ValveBank bank(sim::ValveTiming{.open_delay_s = 0.010, .close_delay_s = 0.010,
                                       .min_on_time_s = 0.020});
  std::mt19937_64 rng(20);
  std::uint8_t mask = 0;
  bool had_flip = false;
  for (std::uint32_t t = 1; t <= 20000; ++t) {
    bench.run_to(t);
    const sim::ValveMask open = bank.step(sim::ValveMask{fw_valve_interlock(mask)}, 0.001);
    ASSERT_EQ(coils(), bank.coils_energised().to_ulong()) << "t " << t;
    ASSERT_EQ(bench.valves().open, open.to_ulong()) << "t " << t;
    if (rng() % 7 == 0) {  // a new command every 7 ms on average, often flipping an axis
      const std::uint8_t next = static_cast<std::uint8_t>(rng());
      had_flip = had_flip || ((mask & 0x03U) && (next & 0x0CU));
      mask = next;
      bench.send(valves(mask));
    }
  }
  EXPECT_TRUE(had_flip);
}

TEST_F(ValveBoard, AMaskOpeningBothSidesOfAnAxisHasThatAxisClosedAndSaysSo) {
  bench.send(valves(kLt | kRt | kBl, 4));
  const auto report = last_report();
  EXPECT_EQ(report.ack_seq, 4);
  EXPECT_EQ(report.status, protocol::valve_flag::kInterlock);
  bench.run_to(1);
  EXPECT_EQ(coils(), kBl);
}

TEST_F(ValveBoard, AppliedMaskFollowsTheCoilAfterTheOpeningDelay) {
  bench.send(valves(kLt));
  EXPECT_EQ(last_report().applied_mask, 0);
  bench.run_to(1);
  EXPECT_EQ(coils(), kLt);
  bench.run_to(10);
  bench.send(valves(kLt));
  EXPECT_EQ(last_report().applied_mask, 0);  // energised at tick 1, open from tick 11
  bench.run_to(11);
  bench.send(valves(kLt));
  EXPECT_EQ(last_report().applied_mask, kLt);
}

TEST_F(ValveBoard, ACoilOnceEnergisedStaysOnForTheMinimumOnTime) {
  bench.send(valves(kLt));
  bench.run_to(1);  // energised at tick 1
  bench.send(valves(0));
  bench.run_to(20);
  EXPECT_EQ(coils(), kLt);
  bench.run_to(21);
  EXPECT_EQ(coils(), 0);
}

TEST_F(ValveBoard, AnAxisFlipWaitsForTheOldSidesMinimumOnTimeAndClosingDelay) {
  bench.send(valves(kLt));
  bench.run_to(5);
  bench.send(valves(kRt));  // the opposing side, 4 ms after L was energised
  std::uint32_t energised_at = 0;
  for (std::uint32_t t = 6; t <= 60 && energised_at == 0; ++t) {
    bench.run_to(t);
    ASSERT_FALSE((coils() & kLt) && (coils() & kRt)) << t;
    if (coils() & kRt) energised_at = t;
  }
  // L on at 1, released at 21 (min on-time), closed at 31 (closing delay): R energised at 31.
  EXPECT_EQ(energised_at, 31u);
}

TEST_F(ValveBoard, TheWatchdogClosesEveryValveAndTheReportsSaySo) {
  bench.send(valves(kLt | kBl));
  bench.run_to(249);
  EXPECT_EQ(coils(), kLt | kBl);
  bench.run_to(250);
  EXPECT_EQ(coils(), 0);
  (void)bench.take();
  bench.send({.board_id = 2, .seq = 0, .message = protocol::Heartbeat{}});
  EXPECT_TRUE(bench.board().watchdog_active);
  bench.send(valves(kLt, 6));
  EXPECT_FALSE(bench.board().watchdog_active);
}

TEST_F(ValveBoard, ACommandWhileDisarmedOpensNothingAndIsAnsweredClosed) {
  bench.send(arm(false, 2));
  bench.send(valves(kLt, 8));
  const auto report = last_report();
  EXPECT_EQ(report.ack_seq, 8);
  EXPECT_EQ(report.status, protocol::valve_flag::kWatchdogClosed);
  bench.run_to(30);
  EXPECT_EQ(coils(), 0);
}

TEST_F(ValveBoard, ADriverFaultSetsTheFaultBitAndShowsTheValveInTheOtherState) {
  bench.send(valves(kLt));
  bench.run_to(20);
  bench.port().valve_fault_mask = kBl | kLt;  // Bl stuck open while released, Lt failed closed
  bench.send(valves(kLt));
  const auto report = last_report();
  EXPECT_EQ(report.status, protocol::valve_flag::kFault);
  EXPECT_EQ(report.applied_mask, kBl);
  bench.run_to(1000);
  const auto status = messages_of<protocol::BoardStatus>(bench.take());
  ASSERT_FALSE(status.empty());
  EXPECT_TRUE(status.back().flags & protocol::board_flag::kFault);
}

TEST_F(ValveBoard, WheelMessagesAndOtherBoardsCommandsAreIgnored) {
  bench.send(volts({1.0F}, 0, 2));
  bench.send(valves(kLt, 0, 1));
  EXPECT_TRUE(bench.take().empty());
  bench.run_to(5);
  EXPECT_EQ(coils(), 0);
}

TEST_F(ValveBoard, AnswersHelloWithEightValves) {
  bench.send({.board_id = 0, .seq = 0, .message = protocol::Hello{}});
  const auto hellos = messages_of<protocol::Hello>(bench.take());
  ASSERT_EQ(hellos.size(), 1u);
  EXPECT_EQ(hellos[0].board_kind, protocol::BoardKind::ValveBoard);
  EXPECT_EQ(hellos[0].channel_count, 8);
}

}  // namespace
}  // namespace hilstation::firmware_test
