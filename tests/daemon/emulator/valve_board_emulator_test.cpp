// Tests for daemon/emulator/valve_board_emulator.hpp: valve timing through the board, the interlock, the
// watchdog, every valve fault, board:silent, the id filter, the disarmed board and host_lost
// (docs/emulator.md "The valve board").
#include "daemon/emulator/valve_board_emulator.hpp"
#include "support/frames.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <vector>

namespace hilstation::daemon {
namespace {

using namespace std::chrono_literals;
using protocol::Frame;
using sim::SafeSide;
using sim::ValveMask;

// Physics steps start on whole milliseconds from power-on; host frames arrive half-way through
// a step, so each is applied at the next whole millisecond.
constexpr timing::TimePoint kT0{std::chrono::seconds(100)};
constexpr timing::TimePoint at_ms(double ms) {
  return kT0 + std::chrono::nanoseconds{static_cast<std::int64_t>(ms * 1e6)};
}

const ValveMask kLeft = sim::side_valves(SafeSide::L);
const ValveMask kRight = sim::side_valves(SafeSide::R);
const ValveMask kBottom = sim::side_valves(SafeSide::B);

std::uint8_t byte_of(const ValveMask& mask) { return static_cast<std::uint8_t>(mask.to_ulong()); }

using test::messages_of;

// Drives a valve board like a daemon: hello and arm at 0.5 ms, then commands at given times.
class ValveDriver {
 public:
  explicit ValveDriver(ValveBoardConfig config = {}) : board(std::move(config), kT0) {}

  void hello_and_arm() {
    send(0.5, protocol::Hello{});
    send(0.5, protocol::Arm{.armed = true});
  }
  void send(double t_ms, protocol::Message message, std::uint8_t board_id = 2) {
    board.on_frame(Frame{.board_id = board_id, .seq = seq++, .message = std::move(message)},
                   at_ms(t_ms), out);
  }
  void command(double t_ms, const ValveMask& mask) {
    send(t_ms, protocol::ValveCommand{.open_mask = byte_of(mask)});
  }
  ValveMask open_at(double t_ms) {
    board.tick(at_ms(t_ms), out);
    return board.valves_open();
  }
  // The newest ValveReport sent so far.
  protocol::ValveReport last_report() const {
    const auto reports = messages_of<protocol::ValveReport>(out);
    return reports.empty() ? protocol::ValveReport{} : reports.back();
  }

  ValveBoardEmulator board;
  std::uint16_t seq = 0;
  std::vector<Frame> out;
};

ValveBoardConfig with_faults(std::initializer_list<const char*> specs) {
  ValveBoardConfig c;
  for (const char* s : specs) c.faults.push_back(parse_fault_spec(s));
  return c;
}

TEST(ValveBoardEmulator, AnswersHelloAsAValveBoardWithEightValves) {
  ValveDriver d;
  d.send(0.5, protocol::Hello{}, protocol::kHostBoardId);
  const auto hellos = messages_of<protocol::Hello>(d.out);
  ASSERT_EQ(hellos.size(), 1u);
  EXPECT_EQ(hellos[0].board_kind, protocol::BoardKind::ValveBoard);
  EXPECT_EQ(hellos[0].channel_count, 8);
  EXPECT_EQ(d.out[0].board_id, 2);
}

TEST(ValveBoardEmulator, IgnoresOtherBoardsAndWheelMessages) {
  ValveDriver d;
  d.hello_and_arm();
  d.out.clear();
  d.send(10.5, protocol::ValveCommand{.open_mask = 0x03}, 1);
  d.send(10.5, protocol::WheelVoltage{.wheel_count = 1, .voltage_V = {3.0F}});
  EXPECT_TRUE(d.out.empty());
  EXPECT_EQ(d.board.stats().frames_ignored, 1u);
  EXPECT_EQ(d.open_at(100.5), ValveMask{});
  EXPECT_FALSE(d.board.session_start().has_value());  // only a ValveCommand starts it
}

TEST(ValveBoardEmulator, OpensAfterTheOpeningDelayAndClosesAfterTheClosingDelay) {
  ValveDriver d;  // 10 ms opening, 10 ms closing, 20 ms minimum on-time, 1 kHz
  d.hello_and_arm();
  d.command(100.5, kLeft);  // coil on at 101 ms
  const protocol::ValveReport ack = d.last_report();
  EXPECT_EQ(ack.ack_seq, d.seq - 1);
  EXPECT_EQ(ack.applied_mask, 0);  // not open yet
  EXPECT_EQ(ack.status, 0);
  EXPECT_EQ(d.board.commanded(), kLeft);
  EXPECT_EQ(d.open_at(110.5), ValveMask{});
  EXPECT_EQ(d.open_at(111.5), kLeft);
  d.command(150.5, ValveMask{});  // coil off at 151 ms
  EXPECT_EQ(d.last_report().applied_mask, byte_of(kLeft));
  EXPECT_EQ(d.open_at(160.5), kLeft);
  EXPECT_EQ(d.open_at(161.5), ValveMask{});
  EXPECT_EQ(d.board.stats().commands_applied, 2u);
}

TEST(ValveBoardEmulator, ShortPulseIsStretchedToTheMinimumOnTime) {
  ValveDriver d;
  d.hello_and_arm();
  d.command(100.5, kBottom);
  d.command(102.5, ValveMask{});  // 2 ms: the coil stays on 101..121 ms
  for (int k = 101; k < 140; ++k) {
    EXPECT_EQ(d.open_at(k + 0.5), k >= 111 && k < 131 ? kBottom : ValveMask{}) << k;
  }
}

TEST(ValveBoardEmulator, FlipNeverOverlapsOpposingValvesAndDelaysTheNewSide) {
  ValveDriver d;
  d.hello_and_arm();
  d.command(100.5, kLeft);   // coil on at 101 ms
  d.command(105.5, kRight);  // at 106 ms: L has 15 ms of on-time left, then 10 ms to close
  int first_right = -1;
  for (int k = 101; k < 170; ++k) {
    const ValveMask open = d.open_at(k + 0.5);
    ASSERT_FALSE((open & kLeft).any() && (open & kRight).any()) << k;
    if (first_right < 0 && (open & kRight).any()) first_right = k;
  }
  EXPECT_EQ(first_right, 106 + 15 + 10 + 10);  // + R's own opening delay
}

TEST(ValveBoardEmulator, InterlockClosesAnAxisCommandedBothWaysAndSaysSo) {
  ValveDriver d;
  d.hello_and_arm();
  d.command(100.5, kLeft | kRight | kBottom);
  EXPECT_TRUE(d.last_report().status & protocol::valve_flag::kInterlock);
  EXPECT_EQ(d.board.commanded(), kBottom);
  EXPECT_EQ(d.board.stats().commands_interlocked, 1u);
  EXPECT_EQ(d.open_at(120.5), kBottom);
  d.command(130.5, kBottom);
  EXPECT_EQ(d.last_report().status, 0);
  EXPECT_EQ(d.board.stats().commands_interlocked, 1u);
}

TEST(ValveBoardEmulator, DisarmedBoardKeepsEveryValveClosedAndAnswersWatchdogClosed) {
  ValveDriver d;
  d.send(0.5, protocol::Hello{});
  d.command(10.5, ValveMask{0xFF});
  const protocol::ValveReport report = d.last_report();
  EXPECT_EQ(report.ack_seq, d.seq - 1);
  EXPECT_EQ(report.applied_mask, 0);
  EXPECT_EQ(report.status, protocol::valve_flag::kWatchdogClosed);
  EXPECT_EQ(d.open_at(100.5), ValveMask{});
  EXPECT_EQ(d.board.stats().commands_disarmed, 1u);
  EXPECT_EQ(d.board.stats().commands_applied, 0u);
}

TEST(ValveBoardEmulator, DisarmClosesTheValvesAfterTheirClosingDelay) {
  ValveDriver d;
  d.hello_and_arm();
  d.command(100.5, kLeft);
  d.send(150.5, protocol::Arm{.armed = false});
  EXPECT_FALSE(d.board.armed());
  EXPECT_EQ(d.board.commanded(), ValveMask{});
  EXPECT_EQ(d.open_at(160.5), kLeft);
  EXPECT_EQ(d.open_at(161.5), ValveMask{});
}

TEST(ValveBoardEmulator, WatchdogClosesEveryValveAtTheTimeoutEvenWhenTickedLate) {
  ValveBoardConfig config;
  config.report_rate_Hz = 100.0;
  ValveDriver d(config);
  d.hello_and_arm();
  d.command(100.5, kLeft);  // the last command: deadline 350.5 ms, tripped at the 351 ms step
  EXPECT_EQ(d.open_at(360.5), kLeft);  // one late tick: still closing
  EXPECT_TRUE(d.board.watchdog_active());
  EXPECT_EQ(d.board.commanded(), ValveMask{});
  EXPECT_EQ(d.open_at(361.5), ValveMask{});
  EXPECT_EQ(d.board.stats().watchdog_trips, 1u);
  d.open_at(1200.5);
  EXPECT_TRUE(d.last_report().status & protocol::valve_flag::kWatchdogClosed);
  const auto status = messages_of<protocol::BoardStatus>(d.out);
  ASSERT_FALSE(status.empty());
  EXPECT_TRUE(status.back().flags & protocol::board_flag::kWatchdogActive);
  EXPECT_EQ(status.back().watchdog_trips, 1);
  d.command(1300.5, kLeft);
  EXPECT_FALSE(d.board.watchdog_active());
  EXPECT_EQ(d.last_report().status, 0);
}

TEST(ValveBoardEmulator, StuckValveHoldsItsStateWhateverTheCommandAndIsFlagged) {
  ValveDriver d(with_faults({"valve1:stuck@0.05"}));  // from 50 ms after the first command
  d.hello_and_arm();
  d.command(100.5, kLeft);  // session start; Lt and Lb open at 111 ms
  d.command(160.5, ValveMask{});
  EXPECT_TRUE(d.last_report().status & protocol::valve_flag::kFault);
  ValveMask lt;
  lt.set(sim::index(sim::SafeThruster::Lt));
  EXPECT_EQ(d.open_at(200.5), lt);  // Lb closed at 171 ms, Lt stuck open
  d.command(210.5, kLeft);
  EXPECT_EQ(d.last_report().status & protocol::valve_flag::kFault, 0);  // agrees again
  d.command(1100.5, ValveMask{});
  d.open_at(2200.5);
  const auto status = messages_of<protocol::BoardStatus>(d.out);
  ASSERT_FALSE(status.empty());
  EXPECT_TRUE(status.back().flags & protocol::board_flag::kFault);
}

TEST(ValveBoardEmulator, FailedValveStaysClosedAndIsFlaggedWhileCommandedOpen) {
  ValveDriver d(with_faults({"valve2:fail@0"}));
  d.hello_and_arm();
  d.command(100.5, kLeft);
  ValveMask lt;
  lt.set(sim::index(sim::SafeThruster::Lt));
  EXPECT_EQ(d.open_at(120.5), lt);  // Lb (valve 2) never opens
  d.command(130.5, kLeft);
  EXPECT_TRUE(d.last_report().status & protocol::valve_flag::kFault);
  d.command(140.5, kBottom);
  EXPECT_EQ(d.last_report().status & protocol::valve_flag::kFault, 0);
}

TEST(ValveBoardEmulator, StuckClosedValveIgnoresAnOpenCommand) {
  ValveDriver d(with_faults({"valve5:stuck@0"}));  // Bl, closed when the session starts
  d.hello_and_arm();
  d.command(100.5, kBottom);
  ValveMask br;
  br.set(sim::index(sim::SafeThruster::Br));
  EXPECT_EQ(d.open_at(130.5), br);
  d.command(130.5, kBottom);
  EXPECT_TRUE(d.last_report().status & protocol::valve_flag::kFault);
}

TEST(ValveBoardEmulator, SilentBoardTransmitsNothingButItsWatchdogStillCloses) {
  ValveDriver d(with_faults({"board:silent@0.05"}));
  d.hello_and_arm();
  d.command(100.5, kLeft);  // answered: the fault starts 50 ms later
  const std::size_t before = d.out.size();
  d.command(160.5, kLeft);
  EXPECT_EQ(d.open_at(3000.5), ValveMask{});  // the watchdog closed them at 411 + 10 ms
  EXPECT_EQ(d.out.size(), before);
  EXPECT_TRUE(d.board.watchdog_active());
  EXPECT_EQ(d.board.stats().frames_suppressed, 2u);  // the answer and the status due at 1000.5 ms
}

TEST(ValveBoardEmulator, HostLostClosesEveryValveDisarmsAndGoesQuiet) {
  ValveDriver d;
  d.hello_and_arm();
  d.command(100.5, kLeft);
  d.board.host_lost(at_ms(150.5));
  EXPECT_FALSE(d.board.armed());
  EXPECT_EQ(d.board.commanded(), ValveMask{});
  EXPECT_FALSE(d.board.session_start().has_value());
  d.out.clear();
  EXPECT_EQ(d.open_at(160.5), kLeft);
  EXPECT_EQ(d.open_at(161.5), ValveMask{});
  d.open_at(5000.5);
  EXPECT_TRUE(d.out.empty());
  EXPECT_FALSE(d.board.next_deadline().has_value());
}

TEST(ValveBoardEmulator, SendsStatusAndReportsAtTheirRatesOnceTheHostHasSpoken) {
  ValveBoardConfig config;
  config.report_rate_Hz = 50.0;
  ValveDriver d(config);
  d.open_at(1000.5);
  EXPECT_TRUE(d.out.empty());
  d.send(1000.5, protocol::Hello{});
  d.out.clear();
  for (int k = 1; k <= 2000; ++k) d.open_at(1000.5 + k);
  EXPECT_EQ(messages_of<protocol::BoardStatus>(d.out).size(), 2u);
  EXPECT_EQ(messages_of<protocol::ValveReport>(d.out).size(), 100u);
}

TEST(ValveBoardEmulator, ConfigFromRadioOptionsTakesTheWatchdogTimingAndFaults) {
  RadioOptions options;
  options.watchdog_ms = 120.5;
  const sim::ValveTiming timing{.open_delay_s = 0.004, .close_delay_s = 0.006, .min_on_time_s = 0.0};
  const ValveBoardConfig c =
      valve_board_config(options, timing, {parse_fault_spec("valve3:stuck@5")});
  EXPECT_EQ(c.watchdog_timeout, 120500us);
  EXPECT_EQ(c.timing.close_delay_s, 0.006);
  ASSERT_EQ(c.faults.size(), 1u);
  EXPECT_EQ(c.faults[0].channel, 3);
  EXPECT_EQ(c.board_id, 2);
}

}  // namespace
}  // namespace hilstation::daemon
