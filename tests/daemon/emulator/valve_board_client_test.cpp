// Tests for drivers/valve_board_client.hpp against the real emulated valve board
// (daemon/emulator/valve_board_emulator.hpp) over drivers' LoopbackTransport: handshake, arming,
// acknowledged commands, the interlock seen from the host, deactivation that waits for every
// valve closed, a silent board, and a board of another kind. (In tests/daemon because the
// emulator is a daemon unit; drivers must not depend on it.)
#include "drivers/valve_board_client.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <random>
#include <thread>
#include <vector>

#include "daemon/emulator/valve_board_emulator.hpp"
#include "daemon/emulator/wheel_board_emulator.hpp"
#include "drivers/loopback_transport.hpp"
#include "drivers/test_support.hpp"

namespace hilstation::daemon {
namespace {

using namespace std::chrono_literals;
using drivers::BoardState;
using drivers::SendStatus;
using ::testing::HasSubstr;

// An emulated board on the far end of a loopback link: frames from the host and a 1 ms ticker
// drive it on the steady clock; whatever it transmits goes back over the link.
template <class Board>
class BoardOnLoopback {
 public:
  template <class... Args>
  BoardOnLoopback(drivers::Transport& transport, spdlog::logger& logger, Args&&... args)
      : board_(std::forward<Args>(args)..., clock_.now()), link_(transport, logger) {
    link_.set_frame_handler([this](const protocol::Frame& frame) {
      run([&](Board& b, std::vector<protocol::Frame>& out) {
        b.on_frame(frame, clock_.now(), out);
      });
    });
    link_.start();
    ticker_ = std::thread([this] {
      while (!stop_.load()) {
        run([&](Board& b, std::vector<protocol::Frame>& out) { b.tick(clock_.now(), out); });
        std::this_thread::sleep_for(1ms);
      }
    });
  }
  BoardOnLoopback(const BoardOnLoopback&) = delete;
  BoardOnLoopback& operator=(const BoardOnLoopback&) = delete;
  ~BoardOnLoopback() {
    stop_.store(true);
    ticker_.join();
  }

  // Reads the board under its lock.
  template <class F>
  auto inspect(F f) {
    std::lock_guard lock(mutex_);
    return f(static_cast<const Board&>(board_));
  }

 private:
  void run(const std::function<void(Board&, std::vector<protocol::Frame>&)>& step) {
    std::vector<protocol::Frame> out;
    {
      std::lock_guard lock(mutex_);
      step(board_, out);
    }
    for (const auto& frame : out) (void)link_.send(frame);
  }

  timing::SteadyClock clock_;
  std::mutex mutex_;
  Board board_;
  drivers::FramedLink link_;
  std::atomic<bool> stop_{false};
  std::thread ticker_;
};

bool wait_for(const std::function<bool()>& done) {
  const auto deadline = std::chrono::steady_clock::now() + drivers::test::kDeadline;
  while (!done()) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(1ms);
  }
  return true;
}

struct ValveClientFixture : ::testing::Test {
  drivers::ValveBoardClient& connect(ValveBoardConfig config = {}) {
    board = std::make_unique<BoardOnLoopback<ValveBoardEmulator>>(*pair.second, *logger,
                                                                   std::move(config));
    io_thread = std::make_unique<drivers::test::IoThread>(io);
    client = std::make_unique<drivers::ValveBoardClient>(host, clock, 2, *logger);
    return *client;
  }
  drivers::ValveBoardClient& connect_active(ValveBoardConfig config = {}) {
    drivers::ValveBoardClient& c = connect(std::move(config));
    (void)c.configure(5s);
    c.activate(5s);
    return c;
  }
  // Commands `mask` every 20 ms until a report acknowledging the latest command shows
  // `applied` open.
  bool command_until_applied(std::uint8_t mask, std::uint8_t applied) {
    return wait_for([&] {
      (void)client->command(mask);
      std::this_thread::sleep_for(19ms);
      const auto r = client->latest_report();
      return r && r->value.ack_seq == client->last_command_seq() && r->value.applied_mask == applied;
    });
  }
  void TearDown() override {
    if (io_thread) io_thread->stop();  // before the board and the client go away
  }

  timing::SteadyClock clock;
  boost::asio::io_context io;
  std::shared_ptr<spdlog::logger> logger = drivers::test::make_null_logger();
  drivers::LoopbackTransport::Pair pair = drivers::LoopbackTransport::make_pair(io);
  drivers::FramedLink host{*pair.first, *logger};
  std::unique_ptr<BoardOnLoopback<ValveBoardEmulator>> board;
  std::unique_ptr<drivers::test::IoThread> io_thread;
  std::unique_ptr<drivers::ValveBoardClient> client;
};

TEST_F(ValveClientFixture, HandshakeFindsEightValvesAndArmsTheBoard) {
  drivers::ValveBoardClient& c = connect();
  const auto info = c.configure(5s);
  EXPECT_EQ(info.channel_count, 8);
  EXPECT_EQ(c.state(), BoardState::Inactive);
  c.activate(5s);
  EXPECT_EQ(c.state(), BoardState::Active);
  EXPECT_TRUE(board->inspect([](const ValveBoardEmulator& b) { return b.armed(); }));
  const auto status = c.latest_board_status();
  ASSERT_TRUE(status.has_value());
  EXPECT_TRUE(status->flags & protocol::board_flag::kArmed);
}

TEST_F(ValveClientFixture, InactiveClientSendsNoValveFrames) {
  drivers::ValveBoardClient& c = connect();
  (void)c.configure(5s);
  EXPECT_EQ(c.command(0x03), SendStatus::Error);
  std::this_thread::sleep_for(50ms);
  EXPECT_EQ(board->inspect([](const ValveBoardEmulator& b) { return b.stats().commands_applied +
                                                                    b.stats().commands_disarmed; }),
            0u);
}

TEST_F(ValveClientFixture, CommandsAreAcknowledgedWithTheValvesActuallyOpen) {
  drivers::ValveBoardClient& c = connect_active();
  ASSERT_TRUE(command_until_applied(0x30, 0x30));  // B pair, after the 10 ms opening delay
  const auto report = c.latest_report();
  ASSERT_TRUE(report.has_value());
  EXPECT_EQ(report->value.status, 0);
  EXPECT_GT(report->value.t_rx_ns, 0);
  EXPECT_GE(host.stats().rtt.count, 1u);
  EXPECT_EQ(board->inspect([](const ValveBoardEmulator& b) { return b.valves_open(); }),
            sim::ValveMask{0x30});
}

TEST_F(ValveClientFixture, AnOpposingPairComesBackFlaggedAndClosed) {
  drivers::ValveBoardClient& c = connect_active();
  ASSERT_TRUE(command_until_applied(0x3F, 0x30));  // L and R refused, B applied
  EXPECT_TRUE(c.latest_report()->value.status & protocol::valve_flag::kInterlock);
}

TEST_F(ValveClientFixture, DeactivateWaitsForEveryValveClosedThenDisarms) {
  drivers::ValveBoardClient& c = connect_active();
  ASSERT_TRUE(command_until_applied(0x03, 0x03));
  const auto result = c.deactivate(5s);
  EXPECT_TRUE(result.acknowledged);
  EXPECT_EQ(c.latest_report()->value.applied_mask, 0);
  EXPECT_EQ(c.state(), BoardState::Inactive);
  EXPECT_TRUE(wait_for([&] {
    return board->inspect([](const ValveBoardEmulator& b) { return !b.armed(); });
  }));
  EXPECT_EQ(board->inspect([](const ValveBoardEmulator& b) { return b.valves_open(); }),
            sim::ValveMask{});
}

TEST_F(ValveClientFixture, SilentBoardLeavesTheStopUnacknowledgedButItsValvesClose) {
  ValveBoardConfig config;
  config.faults = {parse_fault_spec("board:silent@0")};  // from the first command on
  drivers::ValveBoardClient& c = connect_active(config);
  ASSERT_EQ(c.command(0x03), SendStatus::Ok);
  const auto result = c.deactivate(200ms);
  EXPECT_FALSE(result.acknowledged);
  EXPECT_GE(result.waited, 200ms);
  EXPECT_TRUE(wait_for([&] {
    return board->inspect(
        [](const ValveBoardEmulator& b) { return !b.armed() && b.valves_open().none(); });
  }));
}

TEST_F(ValveClientFixture, RefusesAWheelBoard) {
  std::mt19937_64 rng{1};
  WheelBoardConfig wheels;
  wheels.board_id = 2;
  BoardOnLoopback<WheelBoardEmulator> wheel_board(*pair.second, *logger, wheels, rng);
  io_thread = std::make_unique<drivers::test::IoThread>(io);
  drivers::ValveBoardClient c(host, clock, 2, *logger);
  try {
    (void)c.configure(5s);
    ADD_FAILURE() << "a wheel board was accepted as a valve board";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("board 2 is a wheel board, not a valve board"));
  }
  io_thread->stop();
}

TEST_F(ValveClientFixture, NoAnswerNamesTheValveBoardAndTheTimeout) {
  pair.second->start();
  io_thread = std::make_unique<drivers::test::IoThread>(io);
  drivers::ValveBoardClient c(host, clock, 9, *logger);
  try {
    (void)c.configure(300ms);
    ADD_FAILURE() << "configure without a board succeeded";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("no hello from valve board 9 within 300 ms"));
  }
  EXPECT_EQ(c.state(), BoardState::Failed);
  io_thread->stop();
}

}  // namespace
}  // namespace hilstation::daemon
