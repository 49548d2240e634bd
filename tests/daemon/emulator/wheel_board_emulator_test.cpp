#include "daemon/emulator/wheel_board_emulator.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <chrono>
#include <cmath>
#include <limits>
#include <vector>

#include "protocol/cobs.hpp"
#include "protocol/crc.hpp"
#include "protocol/frame_encoder.hpp"
#include "support/frames.hpp"

namespace hilstation::daemon {
namespace {

using namespace std::chrono_literals;
using protocol::Frame;

constexpr timing::TimePoint kT0{std::chrono::seconds(100)};

// A board with an exact tachometer (no noise, no quantum) unless a test asks otherwise.
WheelBoardConfig exact_config(int wheels = 3) {
  WheelBoardConfig c;
  c.wheels.clear();
  for (int i = 1; i <= wheels; ++i) {
    c.wheels.push_back(sim::wheel_motor_params(i, sim::ModelProfile::Lab));
  }
  c.tach_noise_rad_s = 0.0;
  c.tach_quantum_rad_s = 0.0;
  return c;
}

// Steady state of the DC model on a static bench (Eqs. 4.21-4.25 with dOmega/dt = 0):
// Kt (V - Kb w) / Ra = Nc + f w  ->  w = (Kt V / Ra - Nc) / (Kt Kb / Ra + f).
double steady_state_rad_s(const sim::WheelMotorParams& p, double voltage_V) {
  const double Kt = p.torque_constant_Nm_A;
  const double Kb = p.back_emf_constant_V_s_rad;
  const double Ra = p.armature_resistance_ohm;
  return (Kt * voltage_V / Ra - p.coulomb_friction_Nm) /
         (Kt * Kb / Ra + p.viscous_friction_Nm_s_rad);
}

Frame host_frame(std::uint16_t seq, protocol::Message message, std::uint8_t board_id = 1) {
  return Frame{.board_id = board_id, .seq = seq, .message = std::move(message)};
}

protocol::WheelVoltage volts(std::initializer_list<float> v) {
  protocol::WheelVoltage command;
  command.wheel_count = static_cast<std::uint8_t>(v.size());
  std::size_t i = 0;
  for (const float x : v) command.voltage_V[i++] = x;
  return command;
}

using test::messages_of;

// Drives a board like a daemon would: Hello, Arm, then commands at a fixed rate.
class BoardDriver {
 public:
  explicit BoardDriver(WheelBoardConfig config) : board(std::move(config), rng, kT0) {}

  void hello_and_arm() {
    board.on_frame(host_frame(seq++, protocol::Hello{}), now, out);
    board.on_frame(host_frame(seq++, protocol::Arm{.armed = true}), now, out);
  }
  // Sends `command` every `period` for `duration`, ticking in between.
  void command_for(const protocol::WheelVoltage& command, std::chrono::nanoseconds duration,
                   std::chrono::nanoseconds period = 20ms) {
    const timing::TimePoint end = now + duration;
    while (now < end) {
      board.on_frame(host_frame(seq++, command), now, out);
      now += period;
      board.tick(now, out);
    }
  }
  void idle_for(std::chrono::nanoseconds duration, std::chrono::nanoseconds step = 1ms) {
    const timing::TimePoint end = now + duration;
    while (now < end) {
      now += step;
      board.tick(now, out);
    }
  }

  std::mt19937_64 rng{1};
  WheelBoardEmulator board;
  timing::TimePoint now = kT0;
  std::uint16_t seq = 0;
  std::vector<Frame> out;
};

TEST(WheelBoardEmulator, AnswersHelloAsAWheelBoardWithItsWheelCount) {
  BoardDriver d(exact_config(4));
  d.board.on_frame(host_frame(0, protocol::Hello{}), d.now, d.out);
  const auto hellos = messages_of<protocol::Hello>(d.out);
  ASSERT_EQ(hellos.size(), 1u);
  EXPECT_EQ(hellos[0].board_kind, protocol::BoardKind::WheelBoard);
  EXPECT_EQ(hellos[0].channel_count, 4);
  EXPECT_EQ(hellos[0].firmware_version, (std::array<std::uint8_t, 3>{1, 0, 0}));
  EXPECT_EQ(d.out[0].board_id, 1);
}

TEST(WheelBoardEmulator, AnswersAHelloAddressedToTheHostIdOrBroadcast) {
  BoardDriver d(exact_config());
  d.board.on_frame(host_frame(0, protocol::Hello{}, protocol::kHostBoardId), d.now, d.out);
  d.board.on_frame(host_frame(1, protocol::Hello{}, protocol::kBroadcastBoardId), d.now, d.out);
  EXPECT_EQ(messages_of<protocol::Hello>(d.out).size(), 2u);
  d.board.on_frame(host_frame(2, protocol::Arm{.armed = true}, protocol::kHostBoardId), d.now,
                   d.out);
  EXPECT_FALSE(d.board.armed());  // only a hello is taken from id 0
}

TEST(WheelBoardEmulator, IgnoresFramesForAnotherBoard) {
  BoardDriver d(exact_config());
  d.board.on_frame(host_frame(0, protocol::Hello{}, 7), d.now, d.out);
  EXPECT_TRUE(d.out.empty());
  EXPECT_EQ(d.board.stats().frames_ignored, 1u);
  EXPECT_EQ(d.board.stats().frames_rx, 0u);
}

TEST(WheelBoardEmulator, AcknowledgesEachCommandWithItsSequenceNumber) {
  BoardDriver d(exact_config());
  d.hello_and_arm();
  d.out.clear();
  d.board.on_frame(host_frame(4242, volts({2, 2, 2})), d.now, d.out);
  d.board.on_frame(host_frame(65535, volts({2, 2, 2})), d.now + 10ms, d.out);
  const auto reports = messages_of<protocol::WheelSpeed>(d.out);
  ASSERT_EQ(reports.size(), 2u);
  EXPECT_EQ(reports[0].ack_seq, 4242);
  EXPECT_EQ(reports[1].ack_seq, 65535);
  EXPECT_EQ(reports[0].wheel_count, 3);
  EXPECT_EQ(reports[0].status[0], 0);
}

TEST(WheelBoardEmulator, StartsDisarmedAndHoldsZeroVoltsUntilArmed) {
  BoardDriver d(exact_config());
  d.board.on_frame(host_frame(9, volts({3, 3, 3})), d.now, d.out);
  const auto reports = messages_of<protocol::WheelSpeed>(d.out);
  ASSERT_EQ(reports.size(), 1u);
  EXPECT_EQ(reports[0].ack_seq, 9);
  for (int i = 0; i < 3; ++i) {
    EXPECT_TRUE(reports[0].status[i] & protocol::wheel_flag::kWatchdogZeroed);
  }
  d.idle_for(500ms);
  EXPECT_EQ(d.board.wheel(0).speed_rad_s, 0.0);
  EXPECT_EQ(d.board.stats().commands_disarmed, 1u);
  EXPECT_EQ(d.board.stats().commands_applied, 0u);
}

TEST(WheelBoardEmulator, ArmAnswersWithBoardStatusShowingArmed) {
  BoardDriver d(exact_config());
  d.hello_and_arm();
  const auto status = messages_of<protocol::BoardStatus>(d.out);
  ASSERT_EQ(status.size(), 1u);
  EXPECT_TRUE(status[0].flags & protocol::board_flag::kArmed);
  EXPECT_EQ(status[0].frames_rx, 2u);
}

TEST(WheelBoardEmulator, DeadZoneKeepsAWheelStillAtOneVolt) {
  BoardDriver d(exact_config());
  d.hello_and_arm();
  d.command_for(volts({1.0f, 1.0f, 1.0f}), 2s);  // Table 4.1 dead zones are 1.10-1.20 V
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(d.board.wheel(i).speed_rad_s, 0.0) << i;
  const auto reports = messages_of<protocol::WheelSpeed>(d.out);
  EXPECT_EQ(reports.back().speed_rad_s[0], 0.0f);
}

TEST(WheelBoardEmulator, ThreeVoltStepSpinsUpToTheDcModelSteadyState) {
  BoardDriver d(exact_config());
  d.hello_and_arm();
  d.command_for(volts({3.0f, 3.0f, 3.0f}), 2s);  // time constant Jw Ra / (Kt Kb) ~ 0.09 s
  for (std::size_t i = 0; i < 3; ++i) {
    const double expected =
        steady_state_rad_s(sim::wheel_motor_params(int(i) + 1, sim::ModelProfile::Lab), 3.0);
    EXPECT_NEAR(d.board.wheel(i).speed_rad_s, expected, 1e-3 * expected) << i;
    const auto reports = messages_of<protocol::WheelSpeed>(d.out);
    EXPECT_NEAR(reports.back().speed_rad_s[i], expected, 1e-3 * expected) << i;
  }
}

TEST(WheelBoardEmulator, WatchdogTripsAtTheTimeoutAndClearsOnTheNextCommand) {
  auto config = exact_config();
  config.watchdog_timeout = 250ms;
  config.report_rate_Hz = 100.0;
  BoardDriver d(config);
  d.hello_and_arm();
  d.command_for(volts({3, 3, 3}), 1s);
  const double spinning = d.board.wheel(0).speed_rad_s;
  ASSERT_GT(spinning, 100.0);
  // The last command went out at now - 20 ms.
  const timing::TimePoint last_command = d.now - 20ms;
  d.board.tick(last_command + 249ms, d.out);
  EXPECT_FALSE(d.board.watchdog_active());
  EXPECT_EQ(d.board.stats().watchdog_trips, 0u);
  d.board.tick(last_command + 251ms, d.out);
  EXPECT_TRUE(d.board.watchdog_active());
  EXPECT_EQ(d.board.stats().watchdog_trips, 1u);
  EXPECT_EQ(d.board.wheel(0).voltage_cmd_V, 0.0);
  d.now = last_command + 251ms;
  d.out.clear();
  d.idle_for(300ms);
  EXPECT_LT(d.board.wheel(0).speed_rad_s, spinning);  // coasting down on friction
  const auto reports = messages_of<protocol::WheelSpeed>(d.out);
  ASSERT_FALSE(reports.empty());  // periodic reports go on (report_rate_Hz)
  EXPECT_TRUE(reports.back().status[0] & protocol::wheel_flag::kWatchdogZeroed);
  d.idle_for(1s);
  const auto status = messages_of<protocol::BoardStatus>(d.out);
  ASSERT_FALSE(status.empty());
  EXPECT_TRUE(status.back().flags & protocol::board_flag::kWatchdogActive);
  EXPECT_EQ(status.back().watchdog_trips, 1);
  EXPECT_EQ(d.board.stats().watchdog_trips, 1u);  // one trip, however long it lasts

  d.out.clear();
  d.board.on_frame(host_frame(d.seq++, volts({3, 3, 3})), d.now, d.out);
  EXPECT_FALSE(d.board.watchdog_active());
  const auto after = messages_of<protocol::WheelSpeed>(d.out);
  ASSERT_EQ(after.size(), 1u);
  EXPECT_FALSE(after[0].status[0] & protocol::wheel_flag::kWatchdogZeroed);
}

TEST(WheelBoardEmulator, WatchdogActsEvenWhenTickedLate) {
  auto config = exact_config();
  BoardDriver d(config);
  d.hello_and_arm();
  d.command_for(volts({4, 4, 4}), 1s);
  const double spinning = d.board.wheel(0).speed_rad_s;
  d.board.tick(d.now + 3s, d.out);  // one late call: the trip happened 2.75 s ago
  EXPECT_TRUE(d.board.watchdog_active());
  EXPECT_LT(d.board.wheel(0).speed_rad_s, 0.5 * spinning);
}

// The steps between watchdog and fault edges are taken as one exact step: a board ticked only
// when a command arrives (every 20 ms), and once a second after the last, gives the speeds of
// one ticked every physics step, through a bias and a scale edge, a failure and the watchdog
// trip, to rounding.
TEST(WheelBoardEmulator, StepsBetweenEventsTakenAsOneGiveTheSpeedsOfOneStepAtATime) {
  auto config = exact_config();
  config.faults = {parse_fault_spec("wheel1:bias=0.4@0.3-1.7"), parse_fault_spec("wheel2:scale=0.5@1.1"),
                   parse_fault_spec("wheel3:fail@2.35")};
  BoardDriver every_step(config), late(config);
  const auto compare = [&](const char* when) {
    for (std::size_t i = 0; i < 3; ++i) {
      const double expected = every_step.board.wheel(i).speed_rad_s;
      EXPECT_NEAR(late.board.wheel(i).speed_rad_s, expected, 1e-9 * std::max(1.0, std::abs(expected)))
          << "wheel " << i + 1 << " " << when;
    }
  };
  every_step.hello_and_arm();
  late.hello_and_arm();
  for (int k = 0; k < 150; ++k) {  // 3 s of commands at 50 Hz
    const auto command = volts({3.0f, -2.0f, 4.0f - 0.01f * static_cast<float>(k)});
    every_step.board.on_frame(host_frame(every_step.seq++, command), every_step.now, every_step.out);
    late.board.on_frame(host_frame(late.seq++, command), late.now, late.out);
    every_step.idle_for(20ms);
    late.now += 20ms;
  }
  late.board.tick(late.now, late.out);
  compare("after the commands");
  every_step.idle_for(1s);  // the watchdog trips 250 ms after the last command
  late.board.tick(late.now += 1s, late.out);
  compare("after the watchdog");
  EXPECT_EQ(late.board.stats().watchdog_trips, 1u);
  EXPECT_EQ(late.board.physics_time(), every_step.board.physics_time());
}

TEST(WheelBoardEmulator, ArmStartsTheWatchdog) {
  BoardDriver d(exact_config());
  d.hello_and_arm();
  d.idle_for(300ms);
  EXPECT_TRUE(d.board.watchdog_active());
  EXPECT_EQ(d.board.stats().watchdog_trips, 1u);
}

TEST(WheelBoardEmulator, DisarmHoldsZeroVolts) {
  BoardDriver d(exact_config());
  d.hello_and_arm();
  d.command_for(volts({3, 3, 3}), 500ms);
  d.board.on_frame(host_frame(d.seq++, protocol::Arm{.armed = false}), d.now, d.out);
  EXPECT_FALSE(d.board.armed());
  EXPECT_EQ(d.board.wheel(0).voltage_cmd_V, 0.0);
  d.command_for(volts({3, 3, 3}), 2s);
  EXPECT_EQ(d.board.wheel(0).speed_rad_s, 0.0);
}

TEST(WheelBoardEmulator, RefusesACommandWithTheWrongWheelCount) {
  BoardDriver d(exact_config(3));
  d.hello_and_arm();
  d.out.clear();
  d.board.on_frame(host_frame(1, volts({3, 3})), d.now, d.out);
  EXPECT_TRUE(d.out.empty());
  EXPECT_EQ(d.board.stats().commands_refused, 1u);
  d.idle_for(200ms);
  EXPECT_EQ(d.board.wheel(0).speed_rad_s, 0.0);
}

// The wire bytes of a WheelVoltage frame with wheel 1 at `bits` (any float pattern, NaN too),
// with a correct CRC: the encoder refuses NaN, a faulty host need not.
std::vector<std::byte> raw_wheel_voltage(std::uint32_t bits, std::uint16_t seq) {
  std::array<std::byte, protocol::kMaxPacketBytes> packet{};
  const auto size = protocol::encode_packet(host_frame(seq, volts({3, 3, 3})), packet);
  EXPECT_TRUE(size.has_value());
  for (int k = 0; k < 4; ++k) packet[6 + k] = static_cast<std::byte>((bits >> (8 * k)) & 0xFFu);
  const std::uint16_t crc = protocol::crc16_ccitt_false(std::span(packet).first(*size - 2));
  packet[*size - 2] = static_cast<std::byte>(crc & 0xFF);
  packet[*size - 1] = static_cast<std::byte>(crc >> 8);
  std::vector<std::byte> wire(protocol::cobs_max_encoded_size(*size) + 2);
  const auto n = protocol::cobs_encode(std::span(packet).first(*size), std::span(wire).subspan(1));
  wire.resize(n + 2);  // leading and trailing 0x00 stay zero
  return wire;
}

TEST(WheelBoardEmulator, BadCrcOrNanNeverMovesAWheel) {
  BoardDriver d(exact_config());
  d.hello_and_arm();
  // Sanity: the raw builder makes a frame the board accepts with a normal float.
  auto good = raw_wheel_voltage(std::bit_cast<std::uint32_t>(3.0f), 1);
  auto corrupted = good;
  corrupted[2] ^= std::byte{0x10};  // the version byte: CRC fails
  const auto nan =
      raw_wheel_voltage(std::bit_cast<std::uint32_t>(std::numeric_limits<float>::quiet_NaN()), 2);
  for (int i = 0; i < 100; ++i) {
    d.board.receive(corrupted, d.now, d.out);
    d.board.receive(nan, d.now, d.out);
    d.now += 10ms;
    d.board.tick(d.now, d.out);
  }
  EXPECT_EQ(d.board.wheel(0).speed_rad_s, 0.0);
  EXPECT_EQ(d.board.stats().commands_applied, 0u);
  EXPECT_EQ(d.board.stats().decoder.crc_errors, 100u);
  EXPECT_EQ(d.board.stats().decoder.non_finite, 100u);
  EXPECT_TRUE(d.board.watchdog_active());  // neither fed the watchdog

  d.board.receive(good, d.now, d.out);
  EXPECT_EQ(d.board.stats().commands_applied, 1u);
  EXPECT_FALSE(d.board.watchdog_active());
}

TEST(WheelBoardEmulator, BiasFaultPushesAOneVoltCommandOutOfTheDeadZone) {
  auto config = exact_config();
  config.faults = {parse_fault_spec("wheel2:bias=0.5@0")};
  BoardDriver d(config);
  d.hello_and_arm();
  d.command_for(volts({1, 1, 1}), 2s);
  EXPECT_EQ(d.board.wheel(0).speed_rad_s, 0.0);
  const double expected = steady_state_rad_s(config.wheels[1], 1.5);
  EXPECT_NEAR(d.board.wheel(1).speed_rad_s, expected, 1e-3 * expected);
  EXPECT_EQ(d.board.wheel(2).speed_rad_s, 0.0);
}

TEST(WheelBoardEmulator, ScaleFaultScalesTheMotorTorque) {
  auto config = exact_config();
  config.faults = {parse_fault_spec("wheel1:scale=0.5@0")};
  BoardDriver d(config);
  d.hello_and_arm();
  d.command_for(volts({3, 3, 3}), 3s);
  auto scaled = config.wheels[0];
  scaled.torque_constant_Nm_A *= 0.5;
  const double expected = steady_state_rad_s(scaled, 3.0);
  EXPECT_NEAR(d.board.wheel(0).speed_rad_s, expected, 1e-3 * expected);
  EXPECT_LT(d.board.wheel(0).speed_rad_s, d.board.wheel(1).speed_rad_s);
}

TEST(WheelBoardEmulator, FailCoastsAndShortBrakesBothReportedFailed) {
  auto config = exact_config();
  config.faults = {parse_fault_spec("wheel1:fail@1"), parse_fault_spec("wheel2:short@1")};
  BoardDriver d(config);
  d.hello_and_arm();
  d.command_for(volts({3, 3, 3}), 1s);  // faults begin 1 s after the first command
  const double spinning = d.board.wheel(0).speed_rad_s;
  d.out.clear();
  d.command_for(volts({3, 3, 3}), 40ms);
  const double coasting = d.board.wheel(0).speed_rad_s;
  const double shorted = d.board.wheel(1).speed_rad_s;
  const double healthy = d.board.wheel(2).speed_rad_s;
  EXPECT_LT(coasting, spinning);
  EXPECT_LT(shorted, coasting);  // back-EMF braking beats friction alone
  EXPECT_GT(healthy, coasting);
  const auto reports = messages_of<protocol::WheelSpeed>(d.out);
  ASSERT_FALSE(reports.empty());
  EXPECT_TRUE(reports.back().status[0] & protocol::wheel_flag::kFailed);
  EXPECT_TRUE(reports.back().status[1] & protocol::wheel_flag::kFailed);
  EXPECT_FALSE(reports.back().status[2] & protocol::wheel_flag::kFailed);
  d.command_for(volts({3, 3, 3}), 3s);
  EXPECT_EQ(d.board.wheel(0).speed_rad_s, 0.0);
  EXPECT_EQ(d.board.wheel(1).speed_rad_s, 0.0);
}

TEST(WheelBoardEmulator, StuckWheelHoldsItsLastVoltageThroughNewCommandsAndTheWatchdog) {
  auto config = exact_config();
  config.faults = {parse_fault_spec("wheel3:stuck@1")};
  BoardDriver d(config);
  d.hello_and_arm();
  d.command_for(volts({3, 3, 3}), 1s);
  d.command_for(volts({0, 0, 0}), 2s);
  EXPECT_EQ(d.board.wheel(0).speed_rad_s, 0.0);
  const double expected = steady_state_rad_s(config.wheels[2], 3.0);
  EXPECT_NEAR(d.board.wheel(2).speed_rad_s, expected, 1e-3 * expected);
  d.idle_for(1s);  // watchdog trips; the stuck driver does not follow it
  EXPECT_TRUE(d.board.watchdog_active());
  EXPECT_NEAR(d.board.wheel(2).speed_rad_s, expected, 1e-3 * expected);
}

TEST(WheelBoardEmulator, FaultTimesCountFromTheFirstCommandWithTheSessionClock) {
  auto config = exact_config();
  config.faults = {parse_fault_spec("wheel1:fail@0.5")};
  BoardDriver d(config);
  d.hello_and_arm();
  d.idle_for(10s);  // before the session starts nothing is active
  EXPECT_FALSE(d.board.session_start().has_value());
  d.command_for(volts({3, 3, 3}), 400ms);
  EXPECT_FALSE(d.board.wheel(0).status & protocol::wheel_flag::kFailed);
  d.command_for(volts({3, 3, 3}), 200ms);
  EXPECT_TRUE(d.board.wheel(0).status & protocol::wheel_flag::kFailed);
}

TEST(WheelBoardEmulator, StartFaultClockCountsFromPowerOn) {
  auto config = exact_config();
  config.fault_clock = FaultClock::Start;
  config.faults = {parse_fault_spec("wheel1:fail@0.5")};
  BoardDriver d(config);
  d.idle_for(600ms);
  EXPECT_TRUE(d.board.wheel(0).status & protocol::wheel_flag::kFailed);
}

TEST(WheelBoardEmulator, SilentBoardSendsNothingButItsWatchdogStillActs) {
  auto config = exact_config();
  config.report_rate_Hz = 50.0;
  config.faults = {parse_fault_spec("board:silent@1-3")};
  BoardDriver d(config);
  d.hello_and_arm();
  d.command_for(volts({3, 3, 3}), 1s);
  EXPECT_FALSE(d.out.empty());
  d.out.clear();
  d.command_for(volts({3, 3, 3}), 500ms);
  EXPECT_TRUE(d.out.empty());
  EXPECT_GT(d.board.stats().frames_suppressed, 0u);
  d.idle_for(600ms);
  EXPECT_TRUE(d.board.watchdog_active());
  EXPECT_TRUE(d.out.empty());
  d.idle_for(1s);  // silent ends at 3 s: reports resume, showing the watchdog zeroed
  const auto reports = messages_of<protocol::WheelSpeed>(d.out);
  ASSERT_FALSE(reports.empty());
  EXPECT_TRUE(reports.back().status[0] & protocol::wheel_flag::kWatchdogZeroed);
}

TEST(WheelBoardEmulator, SendsBoardStatusAtOneHertzOnceTheHostHasSpoken) {
  BoardDriver d(exact_config());
  d.idle_for(3s);
  EXPECT_TRUE(d.out.empty());  // nothing before the host speaks
  d.board.on_frame(host_frame(0, protocol::Hello{}), d.now, d.out);
  d.out.clear();
  d.idle_for(3500ms);
  const auto status = messages_of<protocol::BoardStatus>(d.out);
  EXPECT_EQ(status.size(), 3u);
  EXPECT_EQ(status.back().frames_rx, 1u);
  EXPECT_FALSE(status.back().flags & protocol::board_flag::kArmed);
}

TEST(WheelBoardEmulator, TachometerReadingsAreQuantisedNoisyAndDelayed) {
  auto config = exact_config();
  config.tach_quantum_rad_s = 0.5;
  config.tach_noise_rad_s = 0.2;
  config.tach_delay = 50ms;
  BoardDriver d(config);
  d.hello_and_arm();
  d.command_for(volts({4, 4, 4}), 10ms, 10ms);  // first command at t0; step response begins
  d.out.clear();
  // 30 ms into the spin-up, the reading is the sample from 50 ms ago: the wheel at rest.
  d.board.on_frame(host_frame(d.seq++, volts({4, 4, 4})), kT0 + 30ms, d.out);
  auto reports = messages_of<protocol::WheelSpeed>(d.out);
  ASSERT_EQ(reports.size(), 1u);
  EXPECT_LE(std::abs(reports[0].speed_rad_s[0]), 1.0f);
  d.now = kT0 + 30ms;
  d.command_for(volts({4, 4, 4}), 2s, 10ms);
  reports = messages_of<protocol::WheelSpeed>(d.out);
  for (const auto& r : reports) {
    const double q = r.speed_rad_s[0] / 0.5;
    EXPECT_NEAR(q, std::round(q), 1e-4);
  }
  EXPECT_NEAR(reports.back().speed_rad_s[0], d.board.wheel(0).speed_rad_s, 2.0);
}

TEST(WheelBoardEmulator, SameSeedSameReadings) {
  auto config = exact_config();
  config.tach_noise_rad_s = 1.0;
  BoardDriver a(config);
  BoardDriver b(config);
  for (auto* d : {&a, &b}) {
    d->hello_and_arm();
    d->command_for(volts({3, 3, 3}), 500ms);
  }
  EXPECT_EQ(a.out, b.out);
}

TEST(WheelBoardEmulator, HostLostDisarmsAndZeroesEveryWheel) {
  BoardDriver d(exact_config());
  d.hello_and_arm();
  d.command_for(volts({3, 3, 3}), 500ms);
  d.board.host_lost(d.now);
  EXPECT_FALSE(d.board.armed());
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(d.board.wheel(i).voltage_cmd_V, 0.0);
  EXPECT_FALSE(d.board.next_deadline().has_value());
}

TEST(WheelBoardEmulator, NextDeadlineIsTheWatchdogExpiryWhileArmed) {
  BoardDriver d(exact_config());
  d.board.on_frame(host_frame(0, protocol::Arm{.armed = true}), d.now, d.out);
  ASSERT_TRUE(d.board.next_deadline().has_value());
  EXPECT_EQ(*d.board.next_deadline(), d.now + 250ms);
}

}  // namespace
}  // namespace hilstation::daemon
