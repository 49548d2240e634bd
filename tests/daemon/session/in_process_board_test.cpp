// The in-process board arms as a board client does: a lost Arm goes again until a board_status
// shows the armed flag (simulate used to leave such a board disarmed for the whole session).

#include "daemon/session/in_process_board.hpp"

#include <gtest/gtest.h>

#include <optional>
#include <span>
#include <vector>

#include "daemon/core/fault_spec.hpp"

namespace hilstation::daemon {
namespace {

using namespace std::chrono_literals;

// A board that answers every Arm with its board_status, and counts the Arms it hears.
struct ArmingBoard {
  protocol::FrameDecoder decoder;
  protocol::Frame frame;
  int arms_heard = 0;
  bool armed = false;
  timing::TimePoint origin;

  void receive(std::span<const std::byte> bytes, timing::TimePoint, std::vector<protocol::Frame>& out) {
    for (const std::byte b : bytes) {
      if (decoder.push(b, frame) != protocol::DecodeStatus::Frame) continue;
      if (const auto* arm = std::get_if<protocol::Arm>(&frame.message)) {
        ++arms_heard;
        armed = arm->armed;
        protocol::BoardStatus status;
        if (armed) status.flags |= protocol::board_flag::kArmed;
        out.push_back({.board_id = frame.board_id, .seq = 0, .message = status});
      }
    }
  }
  void receive_whole(const protocol::Frame& whole, timing::TimePoint at, std::vector<protocol::Frame>& out) {
    const auto encoded = protocol::encode(whole);
    receive(encoded->view(), at, out);
  }
  void tick(timing::TimePoint, std::vector<protocol::Frame>&) {}
  std::optional<timing::TimePoint> fault_origin() const { return origin; }
};

using Board = InProcessBoard<ArmingBoard, protocol::WheelSpeed, drivers::WheelReport>;

TEST(InProcessBoard, ALostArmIsSentAgainUntilTheBoardSaysItIsArmed) {
  const timing::TimePoint t0{};
  ArmingBoard board;
  board.origin = t0;
  LinkImpairmentConfig radio;
  radio.faults = {parse_fault_spec("link:drop@0-0.15")};  // the first Arm and one retry lost
  Board link(board, 1, radio, 1, t0);
  const protocol::WheelVoltage zero{.wheel_count = 3};
  for (auto t = t0; t < t0 + 1s; t += 20ms) (void)link.send(zero, t);
  EXPECT_TRUE(board.armed);
  EXPECT_EQ(board.arms_heard, 1);  // once armed, no more Arms
}

TEST(InProcessBoard, AnArmThatGetsThroughIsSentOnce) {
  const timing::TimePoint t0{};
  ArmingBoard board;
  board.origin = t0;
  Board link(board, 1, LinkImpairmentConfig{}, 1, t0);
  const protocol::WheelVoltage zero{.wheel_count = 3};
  for (auto t = t0; t < t0 + 1s; t += 20ms) (void)link.send(zero, t);
  EXPECT_TRUE(board.armed);
  EXPECT_EQ(board.arms_heard, 1);
}

}  // namespace
}  // namespace hilstation::daemon
