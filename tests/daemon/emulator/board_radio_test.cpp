// The radio that carries whole frames (BoardRadio::Carriage::Frames) delivers what the byte
// radio delivers, at the same times and with the same losses, on every link that keeps frames
// whole; a link that corrupts bytes or has a link fault does not keep them whole.

#include "daemon/emulator/board_radio.hpp"

#include <gtest/gtest.h>

#include <random>
#include <span>
#include <vector>

#include "protocol/frame_decoder.hpp"
#include "protocol/frame_encoder.hpp"

namespace hilstation::daemon {
namespace {

using namespace std::chrono_literals;

constexpr timing::TimePoint kT0{std::chrono::seconds(3)};

// Answers every wheel command with a report of its voltages, and a status now and then; keeps
// what it heard and when.
struct EchoBoard {
  protocol::FrameDecoder decoder;
  std::vector<TimedFrame> heard;

  void receive(std::span<const std::byte> bytes, timing::TimePoint at, std::vector<protocol::Frame>& out) {
    decoder.push(bytes, [&](const protocol::Frame& frame) { receive_whole(frame, at, out); });
  }
  void receive_whole(const protocol::Frame& frame, timing::TimePoint at, std::vector<protocol::Frame>& out) {
    heard.push_back({.at = at, .frame = frame});
    const auto& command = std::get<protocol::WheelVoltage>(frame.message);
    protocol::WheelSpeed report{.ack_seq = frame.seq, .wheel_count = command.wheel_count};
    for (std::size_t i = 0; i < command.wheel_count; ++i) report.speed_rad_s[i] = 10.0f * command.voltage_V[i];
    out.push_back({.board_id = frame.board_id, .seq = frame.seq, .message = report});
    if (frame.seq % 7 == 0) out.push_back({.board_id = frame.board_id, .message = protocol::BoardStatus{.frames_rx = frame.seq}});
  }
  void tick(timing::TimePoint, std::vector<protocol::Frame>&) {}
  [[nodiscard]] std::optional<timing::TimePoint> fault_origin() const { return kT0; }
};

LinkImpairmentConfig link(double baud_Bd, std::chrono::nanoseconds latency,
                          std::chrono::nanoseconds jitter, double loss, double corrupt = 0.0) {
  LinkImpairmentConfig config;
  config.baud_rate_Bd = baud_Bd;
  config.latency = latency;
  config.jitter = jitter;
  config.loss_probability = loss;
  config.corrupt_probability = corrupt;
  return config;
}

struct Run {
  std::vector<TimedFrame> board_heard;
  std::vector<TimedFrame> host_heard;
  LinkImpairmentStats h2b, b2h;
};

// Commands at random times (bursts faster than the line among them), exchanges at other random
// times, the same draws for both carriages.
Run run(const LinkImpairmentConfig& config, BoardRadio::Carriage carriage) {
  BoardRadio radio(config, 42, carriage);
  EchoBoard board;
  Run r;
  protocol::FrameDecoder host_decoder;
  protocol::Frame frame;
  std::mt19937_64 times(7);
  timing::TimePoint t = kT0;
  for (std::uint16_t seq = 0; seq < 2000; ++seq) {
    t += std::chrono::microseconds(std::uniform_int_distribution<int>(0, 8000)(times));
    protocol::WheelVoltage command{.wheel_count = static_cast<std::uint8_t>(1 + seq % 4)};
    command.voltage_V[0] = static_cast<float>(seq) * 0.01f;
    const protocol::Frame sent{.board_id = 1, .seq = seq, .message = command};
    if (carriage == BoardRadio::Carriage::Frames) {
      EXPECT_TRUE(radio.from_host_whole(sent, t));
    } else {
      radio.from_host(protocol::encode(sent)->view(), t);
    }
    if (seq % 3 == 0) continue;  // several commands between two exchanges
    const auto now = t + std::chrono::microseconds(std::uniform_int_distribution<int>(0, 6000)(times));
    if (carriage == BoardRadio::Carriage::Frames) {
      for (const TimedFrame& f : radio.exchange_whole(board, now)) r.host_heard.push_back(f);
    } else {
      for (const TimedByte& b : radio.exchange(board, now)) {
        if (host_decoder.push(b.value, frame) == protocol::DecodeStatus::Frame) r.host_heard.push_back({b.at, frame});
      }
    }
    t = std::max(t, now);
  }
  r.board_heard = board.heard;
  r.h2b = radio.host_to_board();
  r.b2h = radio.board_to_host();
  return r;
}

void expect_same(const std::vector<TimedFrame>& a, const std::vector<TimedFrame>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].at, b[i].at) << i;
    EXPECT_EQ(a[i].frame, b[i].frame) << i;
  }
}

void expect_same_runs(const LinkImpairmentConfig& config) {
  ASSERT_TRUE(keeps_frames_whole(config));
  const Run bytes = run(config, BoardRadio::Carriage::Bytes);
  const Run frames = run(config, BoardRadio::Carriage::Frames);
  ASSERT_GT(bytes.host_heard.size(), 500u);
  expect_same(frames.board_heard, bytes.board_heard);
  expect_same(frames.host_heard, bytes.host_heard);
  EXPECT_EQ(frames.h2b.frames_in, bytes.h2b.frames_in);
  EXPECT_EQ(frames.h2b.frames_lost, bytes.h2b.frames_lost);
  EXPECT_EQ(frames.h2b.bytes_lost, bytes.h2b.bytes_lost);
  EXPECT_EQ(frames.b2h.frames_in, bytes.b2h.frames_in);
  EXPECT_EQ(frames.b2h.frames_lost, bytes.b2h.frames_lost);
  EXPECT_EQ(frames.b2h.bytes_in, bytes.b2h.bytes_in);
}

TEST(BoardRadio, WholeFramesArriveAsTheirBytesDoOnAPacedLinkWithLatency) {
  expect_same_runs(link(57600.0, 5ms, 0ms, 0.0));
}

TEST(BoardRadio, WholeFramesArriveAsTheirBytesDoWithLossAndJitter) {
  const LinkImpairmentConfig config = link(19200.0, 3ms, 4ms, 0.1);
  expect_same_runs(config);
  EXPECT_GT(run(config, BoardRadio::Carriage::Frames).h2b.frames_lost, 100u);
}

TEST(BoardRadio, WholeFramesArriveAsTheirBytesDoWithoutPacing) {
  expect_same_runs(link(0.0, 0ms, 0ms, 0.02));
}

TEST(BoardRadio, ALinkThatCorruptsOrHasALinkFaultDoesNotKeepFramesWhole) {
  EXPECT_TRUE(keeps_frames_whole(link(57600.0, 5ms, 2ms, 0.5)));
  EXPECT_FALSE(keeps_frames_whole(link(57600.0, 5ms, 0ms, 0.0, 1e-4)));
  LinkImpairmentConfig faulted;
  faulted.faults = {parse_fault_spec("link:latency=20@5-6")};
  EXPECT_FALSE(keeps_frames_whole(faulted));
  faulted.faults = {parse_fault_spec("wheel1:bias=0.1@5")};  // not the radio's
  EXPECT_TRUE(keeps_frames_whole(faulted));
}

}  // namespace
}  // namespace hilstation::daemon
