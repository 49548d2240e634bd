#include "drivers/framed_link.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "drivers/loopback_transport.hpp"
#include "drivers/tty_transport.hpp"
#include "protocol/frame_encoder.hpp"
#include "test_support.hpp"

namespace hilstation::drivers {
namespace {

using protocol::Frame;

// A deterministic mix of every direction's messages, board ids 1..3, per-board sequence numbers
// starting near the u16 wrap so that the wrap is crossed.
std::vector<Frame> make_frames(std::size_t count, std::mt19937& rng) {
  std::vector<Frame> frames;
  std::array<std::uint16_t, 4> next_seq{0, 65500, 65400, 100};
  std::uniform_real_distribution<float> volts(-12.0f, 12.0f);
  for (std::size_t i = 0; i < count; ++i) {
    Frame frame;
    frame.board_id = static_cast<std::uint8_t>(1 + rng() % 3);
    frame.seq = next_seq[frame.board_id]++;
    switch (rng() % 5) {
      case 0: {
        protocol::WheelSpeed speed;
        speed.ack_seq = static_cast<std::uint16_t>(rng());
        speed.wheel_count = static_cast<std::uint8_t>(1 + rng() % 4);
        for (std::size_t w = 0; w < speed.wheel_count; ++w) speed.speed_rad_s[w] = volts(rng) * 30;
        frame.message = speed;
        break;
      }
      case 1: {
        protocol::WheelVoltage voltage;
        voltage.wheel_count = static_cast<std::uint8_t>(1 + rng() % 4);
        for (std::size_t w = 0; w < voltage.wheel_count; ++w) voltage.voltage_V[w] = volts(rng);
        frame.message = voltage;
        break;
      }
      case 2:
        frame.message = protocol::Heartbeat{.uptime_ms = static_cast<std::uint32_t>(rng())};
        break;
      case 3:
        frame.message = protocol::ValveReport{.ack_seq = static_cast<std::uint16_t>(rng()),
                                              .applied_mask = static_cast<std::uint8_t>(rng()),
                                              .status = 0};
        break;
      default:
        frame.message = protocol::BoardStatus{.flags = 1,
                                              .watchdog_trips = 2,
                                              .crc_errors = 3,
                                              .frames_rx = static_cast<std::uint32_t>(rng())};
        break;
    }
    frames.push_back(frame);
  }
  return frames;
}

std::vector<std::byte> encode_or_die(const Frame& frame) {
  const auto encoded = protocol::encode(frame);
  if (!encoded) throw std::runtime_error("test frame failed to encode");
  const auto view = encoded->view();
  return {view.begin(), view.end()};
}

// Encoder -> pty master -> TtyTransport -> FramedLink (decoder), with random garbage and
// corrupted frames between the valid ones and random chunking of the byte stream.
TEST(FramedLinkOverPty, EveryValidFrameArrivesExactlyOnceThroughGarbageAndChunking) {
  std::mt19937 rng(20240611);
  const std::vector<Frame> frames = make_frames(600, rng);

  std::vector<std::byte> wire;
  std::size_t corrupted = 0;
  for (const Frame& frame : frames) {
    const std::size_t garbage = rng() % 4 == 0 ? rng() % 48 : 0;
    for (std::size_t i = 0; i < garbage; ++i) wire.push_back(static_cast<std::byte>(rng() & 0xff));
    if (rng() % 10 == 0) {  // a damaged copy of the frame, then the frame itself
      std::vector<std::byte> damaged = encode_or_die(frame);
      const std::size_t at = 1 + rng() % (damaged.size() - 2);  // inside the delimiters
      damaged[at] ^= static_cast<std::byte>(1 + rng() % 255);
      wire.insert(wire.end(), damaged.begin(), damaged.end());
      ++corrupted;
    }
    const std::vector<std::byte> bytes = encode_or_die(frame);
    wire.insert(wire.end(), bytes.begin(), bytes.end());
  }
  for (int i = 0; i < 20; ++i) wire.push_back(static_cast<std::byte>(rng() & 0xff));
  const Frame sentinel{.board_id = 4, .seq = 0, .message = protocol::Heartbeat{}};
  const std::vector<std::byte> sentinel_bytes = encode_or_die(sentinel);
  wire.insert(wire.end(), sentinel_bytes.begin(), sentinel_bytes.end());
  std::vector<Frame> expected = frames;
  expected.push_back(sentinel);
  ASSERT_GT(corrupted, 20u);

  boost::asio::io_context io;
  auto logger = test::make_null_logger();
  test::PtyPair pty;
  TtyTransport transport(io, *logger);
  FramedLink link(transport, *logger);
  test::Collector<Frame> received;
  test::Collector<TransportError> errors;
  link.set_frame_handler([&](const Frame& frame) { received.push(frame); });
  link.set_error_handler([&](const TransportError& error) { errors.push(error); });
  transport.open(PtyLink{.path = pty.slave_path()});
  link.start();
  test::IoThread io_thread(io);

  for (std::size_t offset = 0; offset < wire.size();) {
    const std::size_t n = std::min<std::size_t>(1 + rng() % 97, wire.size() - offset);
    pty.write_all(std::span<const std::byte>(wire).subspan(offset, n));
    offset += n;
  }
  // The sentinel is the last frame on the wire: once it is in, every byte has been read.
  ASSERT_TRUE(received.wait_for_count(expected.size())) << "got " << received.size();
  io_thread.stop();

  EXPECT_EQ(received.values(), expected);  // each exactly once, in order, bit-exact
  const LinkStats stats = link.stats();    // final: the I/O thread has stopped
  EXPECT_EQ(stats.frames_rx, expected.size());
  EXPECT_EQ(stats.bytes_rx, wire.size());
  EXPECT_EQ(stats.lost_frames, 0u);
  EXPECT_EQ(stats.duplicate_frames, 0u);
  EXPECT_EQ(stats.sequence_resets, 0u);
  EXPECT_GE(stats.crc_errors + stats.framing_errors + stats.oversize_frames, corrupted);
  EXPECT_GT(stats.bytes_discarded, 0u);
  EXPECT_EQ(errors.size(), 0u);
}

// The other direction: FramedLink::send from the control thread -> pty -> a decoder in the test.
TEST(FramedLinkOverPty, SentFramesDecodeOnThePeerInOrder) {
  std::mt19937 rng(99);
  const std::vector<Frame> frames = make_frames(300, rng);
  boost::asio::io_context io;
  auto logger = test::make_null_logger();
  test::PtyPair pty;
  TtyTransport transport(io, *logger, TransportOptions{.tx_buffer_bytes = 512});
  FramedLink link(transport, *logger);
  transport.open(PtyLink{.path = pty.slave_path()});
  link.start();
  test::IoThread io_thread(io);

  std::size_t wire_bytes = 0;
  for (const Frame& frame : frames) wire_bytes += encode_or_die(frame).size();
  std::vector<std::byte> read_back;
  std::thread reader([&] { read_back = pty.read_exactly(wire_bytes); });
  for (const Frame& frame : frames) {
    SendStatus status;
    const auto deadline = std::chrono::steady_clock::now() + test::kDeadline;
    while ((status = link.send(frame)) == SendStatus::Retry &&
           std::chrono::steady_clock::now() < deadline) {
      std::this_thread::yield();
    }
    ASSERT_EQ(status, SendStatus::Ok);
  }
  reader.join();

  protocol::FrameDecoder decoder;
  std::vector<Frame> decoded;
  decoder.push(std::span<const std::byte>(read_back),
               [&](const Frame& frame) { decoded.push_back(frame); });
  EXPECT_EQ(decoded, frames);
  const LinkStats stats = link.stats();
  EXPECT_EQ(stats.frames_tx, frames.size());
  EXPECT_EQ(stats.bytes_tx, wire_bytes);
}

TEST(FramedLink, NaNCommandIsNeverSentAndIsCounted) {
  boost::asio::io_context io;
  auto logger = test::make_null_logger();
  auto [a, b] = LoopbackTransport::make_pair(io);
  FramedLink link(*a, *logger);
  protocol::WheelVoltage voltage;
  voltage.wheel_count = 1;
  voltage.voltage_V[0] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(link.send(Frame{.board_id = 1, .seq = 0, .message = voltage}), SendStatus::Error);
  EXPECT_TRUE(a->sent_chunks().empty());
  EXPECT_EQ(link.stats().tx_refused, 1u);
}

TEST(FramedLink, LoopbackPairCarriesFramesAndCountsGaps) {
  boost::asio::io_context io;
  auto logger = test::make_null_logger();
  auto [a, b] = LoopbackTransport::make_pair(io);
  FramedLink host(*a, *logger);
  FramedLink board(*b, *logger);
  std::vector<Frame> got;
  board.set_frame_handler([&](const Frame& frame) { got.push_back(frame); });
  host.start();
  board.start();
  for (const std::uint16_t seq :
       std::initializer_list<std::uint16_t>{1, 2, 5, 6}) {  // 3 and 4 "lost"
    ASSERT_EQ(host.send(Frame{.board_id = 2, .seq = seq, .message = protocol::Heartbeat{}}),
              SendStatus::Ok);
  }
  ASSERT_TRUE(test::run_until(io, [&] { return got.size() == 4; }));
  EXPECT_EQ(board.stats().lost_frames, 2u);
  EXPECT_EQ(host.stats().frames_tx, 4u);
  EXPECT_EQ(a->sent_chunks().size(), 4u);  // one chunk per frame
}

}  // namespace
}  // namespace hilstation::drivers
