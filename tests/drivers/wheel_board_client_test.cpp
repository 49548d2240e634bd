#include "drivers/wheel_board_client.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <limits>

#include "drivers/loopback_transport.hpp"
#include "protocol/byte_order.hpp"
#include "protocol/cobs.hpp"
#include "protocol/crc.hpp"
#include "test_support.hpp"

namespace hilstation::drivers {
namespace {

using namespace std::chrono_literals;
using protocol::Frame;
using ::testing::HasSubstr;

constexpr double kNoLimit_V = std::numeric_limits<double>::infinity();

// A board in the spirit of ros2_control's GenericSystem: answers hello, echoes each voltage
// command as a speed report (speed = 100 x volts) acknowledging its seq, and records commands.
struct FakeBoard {
  FakeBoard(Transport& transport, spdlog::logger& logger, protocol::BoardKind kind, int wheels)
      : link(transport, logger), kind_(kind), wheels_(wheels) {
    link.set_frame_handler([this](const Frame& f) { on_frame(f); });
  }
  void on_frame(const Frame& f) {
    if (std::holds_alternative<protocol::Hello>(f.message)) {
      (void)link.send({.board_id = 1, .seq = seq++,
                       .message = protocol::Hello{.board_kind = kind_,
                                                  .channel_count = static_cast<std::uint8_t>(wheels_),
                                                  .firmware_version = {1, 0, 0}}});
    } else if (const auto* v = std::get_if<protocol::WheelVoltage>(&f.message)) {
      commands.fetch_add(1);
      last_volts_1 = v->voltage_V[0];
      if (!answer.load()) return;
      protocol::WheelSpeed s{.ack_seq = f.seq, .wheel_count = v->wheel_count};
      for (int i = 0; i < v->wheel_count; ++i) s.speed_rad_s[i] = 100.0F * v->voltage_V[i];
      (void)link.send({.board_id = 1, .seq = seq++, .message = s});
    } else if (const auto* a = std::get_if<protocol::Arm>(&f.message)) {
      armed.store(a->armed);
      if (!confirm_arm.load()) return;
      (void)link.send({.board_id = 1, .seq = seq++,
                       .message = protocol::BoardStatus{
                           .flags = a->armed ? protocol::board_flag::kArmed : std::uint8_t{0}}});
    }
  }
  FramedLink link;
  protocol::BoardKind kind_;
  int wheels_;
  std::uint16_t seq = 0;
  std::atomic<int> commands{0};
  std::atomic<float> last_volts_1{-1.0F};
  std::atomic<bool> armed{false};
  std::atomic<bool> answer{true};
  std::atomic<bool> confirm_arm{true};
};

struct ClientFixture : ::testing::Test {
  // A fake board of `kind` with `wheels` channels on the other end, the I/O thread running,
  // and a client for board 1 with 3 wheels.
  WheelBoardClient& connect(protocol::BoardKind kind, int wheels, bool confirm_arm = true) {
    fake_board = std::make_unique<FakeBoard>(*pair.second, *logger, kind, wheels);
    fake_board->confirm_arm.store(confirm_arm);
    fake_board->link.start();
    io_thread = std::make_unique<test::IoThread>(io);
    wheel_client = std::make_unique<WheelBoardClient>(host, clock, 1, 3, *logger);
    return *wheel_client;
  }
  void TearDown() override {
    if (io_thread) io_thread->stop();  // before the client and the board go away
  }

  timing::SteadyClock clock;
  boost::asio::io_context io;
  std::shared_ptr<spdlog::logger> logger = test::make_null_logger();
  LoopbackTransport::Pair pair = LoopbackTransport::make_pair(io);
  FramedLink host{*pair.first, *logger};
  std::unique_ptr<FakeBoard> fake_board;
  std::unique_ptr<test::IoThread> io_thread;
  std::unique_ptr<WheelBoardClient> wheel_client;
};

TEST_F(ClientFixture, HandshakeArmsAndCommandsAreAcknowledged) {
  WheelBoardClient& client = connect(protocol::BoardKind::WheelBoard, 3);
  const auto info = client.configure(5s);
  EXPECT_EQ(info.channel_count, 3);
  EXPECT_EQ(client.state(), BoardState::Inactive);
  client.activate(5s);
  const std::array<double, 3> volts{1.5, -2.0, 0.25};
  ASSERT_EQ(client.command(WheelCommand::make(volts, 3, kNoLimit_V)), SendStatus::Ok);
  const auto deadline = std::chrono::steady_clock::now() + test::kDeadline;
  while (!client.latest_report() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(1ms);
  }
  const auto report = client.latest_report();
  ASSERT_TRUE(report.has_value());
  EXPECT_EQ(report->value.ack_seq, client.last_command_seq());
  EXPECT_FLOAT_EQ(report->value.speed_rad_s[1], -200.0F);
  EXPECT_TRUE(fake_board->armed.load());
  EXPECT_GE(host.stats().rtt.count, 1u);
}

TEST_F(ClientFixture, ArmingThatIsNeverConfirmedIsRefused) {
  WheelBoardClient& client = connect(protocol::BoardKind::WheelBoard, 3, false);
  (void)client.configure(5s);
  try {
    client.activate(300ms);
    ADD_FAILURE() << "activate without confirmation succeeded";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("did not confirm arming within 300 ms"));
  }
  EXPECT_EQ(client.state(), BoardState::Inactive);
  const std::array<double, 3> volts{1.0, 1.0, 1.0};
  EXPECT_EQ(client.command(WheelCommand::make(volts, 3, kNoLimit_V)), SendStatus::Error);
}

TEST_F(ClientFixture, InactiveClientSendsNoVoltageFrames) {
  WheelBoardClient& client = connect(protocol::BoardKind::WheelBoard, 3);
  (void)client.configure(5s);
  const std::array<double, 3> volts{1.0, 1.0, 1.0};
  EXPECT_EQ(client.command(WheelCommand::make(volts, 3, kNoLimit_V)), SendStatus::Error);
  std::this_thread::sleep_for(50ms);
  EXPECT_EQ(fake_board->commands.load(), 0);
}

TEST_F(ClientFixture, NonFiniteCommandGoesOutAsZeroVoltsAndIsCounted) {
  WheelBoardClient& client = connect(protocol::BoardKind::WheelBoard, 3);
  (void)client.configure(5s);
  client.activate(5s);
  const std::array<double, 3> volts{std::numeric_limits<double>::quiet_NaN(), 1.0, 1.0};
  ASSERT_EQ(client.command(WheelCommand::make(volts, 3, kNoLimit_V)), SendStatus::Ok);
  const auto deadline = std::chrono::steady_clock::now() + test::kDeadline;
  while (fake_board->commands.load() == 0 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(1ms);
  }
  EXPECT_FLOAT_EQ(fake_board->last_volts_1.load(), 0.0F);
  EXPECT_EQ(client.non_finite_commands(), 1u);
}

TEST_F(ClientFixture, DeactivateWaitsForTheZeroVoltAcknowledgementThenDisarms) {
  WheelBoardClient& client = connect(protocol::BoardKind::WheelBoard, 3);
  (void)client.configure(5s);
  client.activate(5s);
  const auto result = client.deactivate(5s);
  EXPECT_TRUE(result.acknowledged);
  EXPECT_FLOAT_EQ(fake_board->last_volts_1.load(), 0.0F);
  const auto deadline = std::chrono::steady_clock::now() + test::kDeadline;
  while (fake_board->armed.load() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(1ms);
  }
  EXPECT_FALSE(fake_board->armed.load());
  EXPECT_EQ(client.state(), BoardState::Inactive);
}

TEST_F(ClientFixture, SilentBoardLeavesTheStopUnacknowledgedAfterTheTimeout) {
  WheelBoardClient& client = connect(protocol::BoardKind::WheelBoard, 3);
  (void)client.configure(5s);
  client.activate(5s);
  fake_board->answer.store(false);
  const auto result = client.deactivate(200ms);
  EXPECT_FALSE(result.acknowledged);
  EXPECT_GE(result.waited, 200ms);
  EXPECT_GE(fake_board->commands.load(), 1);  // the 0 V frames still went out
}

TEST_F(ClientFixture, RefusesAWheelBoardWithAnotherWheelCount) {
  WheelBoardClient& client = connect(protocol::BoardKind::WheelBoard, 4);
  try {
    (void)client.configure(5s);
    FAIL() << "a 4-wheel board was accepted for 3 wheels";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("reports 4 wheels, the session is configured for 3"));
  }
}

TEST_F(ClientFixture, RefusesABoardOfAnotherKind) {
  WheelBoardClient& client = connect(protocol::BoardKind::ValveBoard, 8);
  try {
    (void)client.configure(5s);
    FAIL() << "a valve board was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("is a valve board, not a wheel board"));
  }
}

TEST_F(ClientFixture, RefusesAnotherProtocolVersionNamingBoth) {
  pair.second->start();
  WheelBoardClient client(host, clock, 1, 3, *logger);
  test::IoThread thread(io);  // declared after the client: stopped before it goes away
  // A hello of protocol version 2, built by hand: version byte 2, then a valid CRC.
  std::array<std::byte, 32> packet{};
  protocol::ByteWriter w(packet);
  for (const int b : {2, 0x01, 1, 0, 0, 1, 3, 2, 0, 0}) w.u8(static_cast<std::uint8_t>(b));
  w.u16(protocol::crc16_ccitt_false(w.written()));
  std::vector<std::byte> wire(40);
  wire[0] = std::byte{0};
  const std::size_t n = protocol::cobs_encode(w.written(), std::span<std::byte>(wire).subspan(1));
  wire[n + 1] = std::byte{0};
  wire.resize(n + 2);
  std::atomic<bool> stop{false};
  std::thread board([&] {
    while (!stop.load()) {
      pair.second->send(wire);
      std::this_thread::sleep_for(20ms);
    }
  });
  try {
    (void)client.configure(5s);
    ADD_FAILURE() << "a version 2 board was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("wheel board speaks protocol version 2, this daemon speaks "
                                    "version 1"));
  }
  stop.store(true);
  board.join();
}

TEST_F(ClientFixture, NoAnswerNamesTheBoardAndTheTimeout) {
  pair.second->start();
  WheelBoardClient client(host, clock, 7, 3, *logger);
  test::IoThread thread(io);  // declared after the client: stopped before it goes away
  try {
    (void)client.configure(300ms);
    ADD_FAILURE() << "configure without a board succeeded";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("no hello from wheel board 7 within 300 ms"));
  }
  EXPECT_EQ(client.state(), BoardState::Failed);
}

TEST_F(ClientFixture, HandshakeTimeoutIsCountedOnTheInjectedClock) {
  // On a ManualClock the client's waits jump: a one-minute handshake gives up at once, after
  // exactly one minute of the clock's time.
  pair.second->start();
  timing::ManualClock manual;
  WheelBoardClient client(host, manual, 7, 3, *logger);
  test::IoThread thread(io);  // declared after the client: stopped before it goes away
  const timing::TimePoint start = manual.now();
  try {
    (void)client.configure(60s);
    ADD_FAILURE() << "configure without a board succeeded";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("no hello from wheel board 7 within 60000 ms"));
  }
  EXPECT_GE(manual.now() - start, 60s);
  EXPECT_EQ(client.state(), BoardState::Failed);
}

}  // namespace
}  // namespace hilstation::drivers
