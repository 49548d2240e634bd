#include "protocol/frame_decoder.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "protocol/byte_order.hpp"
#include "protocol/cobs.hpp"
#include "protocol/crc.hpp"
#include "protocol/frame_encoder.hpp"

namespace hilstation::protocol {
namespace {

std::vector<Frame> one_of_each_message() {
  return {
      {.board_id = 0, .seq = 1,
       .message = Hello{.board_kind = BoardKind::Host, .channel_count = 0,
                        .firmware_version = {0, 1, 0}}},
      {.board_id = 1, .seq = 2,
       .message = Hello{.board_kind = BoardKind::WheelBoard, .channel_count = 4,
                        .firmware_version = {1, 2, 3}}},
      {.board_id = 1, .seq = 3, .message = Heartbeat{.uptime_ms = 0xDEADBEEF}},
      {.board_id = 1, .seq = 4, .message = Arm{.armed = true}},
      {.board_id = 2, .seq = 5,
       .message = BoardStatus{.flags = board_flag::kArmed | board_flag::kWatchdogActive,
                              .watchdog_trips = 3, .crc_errors = 513, .frames_rx = 70000}},
      {.board_id = 1, .seq = 6,
       .message = WheelVoltage{.wheel_count = 4, .voltage_V = {0.5F, -1.25F, 0.0F, 2.0F}}},
      {.board_id = 1, .seq = 7, .message = WheelVoltage{.wheel_count = 1, .voltage_V = {-9.0F}}},
      {.board_id = 1, .seq = 8,
       .message = WheelSpeed{.ack_seq = 6, .wheel_count = 3,
                             .speed_rad_s = {100.0F, -523.5F, 1e-3F},
                             .status = {0, wheel_flag::kSpeedLimited, wheel_flag::kFailed}}},
      {.board_id = 2, .seq = 65535, .message = ValveCommand{.open_mask = 0b1000'0001}},
      {.board_id = 2, .seq = 0,
       .message = ValveReport{.ack_seq = 65535, .applied_mask = 0x81,
                              .status = valve_flag::kInterlock}},
  };
}

std::vector<std::byte> wire(const Frame& frame) {
  const auto encoded = encode(frame);
  EXPECT_TRUE(encoded.has_value());
  const auto view = encoded->view();
  return {view.begin(), view.end()};
}

std::vector<Frame> decode_all(FrameDecoder& decoder, std::span<const std::byte> bytes) {
  std::vector<Frame> frames;
  decoder.push(bytes, [&](const Frame& f) { frames.push_back(f); });
  return frames;
}

// Builds a wire frame by hand from a raw packet body (without CRC), for malformed inputs.
std::vector<std::byte> wire_from_body(std::vector<std::byte> body, bool good_crc = true) {
  std::uint16_t crc = crc16_ccitt_false(body);
  if (!good_crc) crc ^= 0x0100;
  body.push_back(static_cast<std::byte>(crc & 0xFF));
  body.push_back(static_cast<std::byte>(crc >> 8));
  std::vector<std::byte> out(cobs_max_encoded_size(body.size()) + 2);
  out[0] = std::byte{0};
  const std::size_t n = cobs_encode(body, std::span<std::byte>(out).subspan(1));
  out[n + 1] = std::byte{0};
  out.resize(n + 2);
  return out;
}

std::vector<std::byte> body_bytes(std::initializer_list<int> values) {
  std::vector<std::byte> out;
  for (int v : values) out.push_back(static_cast<std::byte>(v));
  return out;
}

TEST(FrameDecoder, RoundTripsEveryMessageType) {
  FrameDecoder decoder;
  for (const Frame& frame : one_of_each_message()) {
    const auto frames = decode_all(decoder, wire(frame));
    ASSERT_EQ(frames.size(), 1u);
    EXPECT_EQ(frames[0], frame);
  }
  EXPECT_EQ(decoder.stats().frames, one_of_each_message().size());
  EXPECT_EQ(decoder.stats().bytes_discarded, 0u);
}

TEST(FrameDecoder, FloatsTravelAsLittleEndianBinary32) {
  const Frame frame{.board_id = 1, .seq = 0x0201,
                    .message = WheelVoltage{.wheel_count = 1, .voltage_V = {1.0F}}};
  std::array<std::byte, kMaxPacketBytes> packet{};
  const auto size = encode_packet(frame, packet);
  ASSERT_TRUE(size.has_value());
  // version, type, board, seq lo, seq hi, count, 1.0f = 0x3F800000 little-endian, crc
  const std::vector<std::byte> expected_head =
      body_bytes({0x01, 0x10, 0x01, 0x01, 0x02, 0x01, 0x00, 0x00, 0x80, 0x3F});
  ASSERT_EQ(*size, expected_head.size() + 2);
  EXPECT_TRUE(std::equal(expected_head.begin(), expected_head.end(), packet.begin()));
}

TEST(FrameDecoder, EveryFrameArrivesExactlyOnceThroughRandomChunkingAndGarbage) {
  std::mt19937 rng(20261213);
  const auto messages = one_of_each_message();
  std::vector<std::byte> stream;
  std::vector<Frame> sent;
  for (int i = 0; i < 2000; ++i) {
    Frame frame = messages[rng() % messages.size()];
    frame.seq = static_cast<std::uint16_t>(i);
    sent.push_back(frame);
    const auto bytes = wire(frame);
    stream.insert(stream.end(), bytes.begin(), bytes.end());
    const std::size_t garbage = rng() % 4 == 0 ? rng() % 80 : 0;
    for (std::size_t g = 0; g < garbage; ++g) stream.push_back(static_cast<std::byte>(rng()));
  }
  FrameDecoder decoder;
  std::vector<Frame> received;
  for (std::size_t pos = 0; pos < stream.size();) {
    const std::size_t chunk = std::min<std::size_t>(1 + rng() % 64, stream.size() - pos);
    decoder.push(std::span<const std::byte>(stream).subspan(pos, chunk),
                 [&](const Frame& f) { received.push_back(f); });
    pos += chunk;
  }
  // Garbage can, rarely, form a valid frame by chance (1 in 65536 per garbage run with a
  // good COBS shape and CRC); every sent frame must still be there, in order.
  std::size_t next = 0;
  for (const Frame& f : received) {
    if (next < sent.size() && f == sent[next]) ++next;
  }
  EXPECT_EQ(next, sent.size());
  EXPECT_LE(received.size(), sent.size() + 2);
  EXPECT_GT(decoder.stats().bytes_discarded, 0u);
}

TEST(FrameDecoder, RecoversOnNextFrameAfterBadCrc) {
  const auto frames = one_of_each_message();
  std::vector<std::byte> stream = wire(frames[5]);
  stream[4] ^= std::byte{0x40};  // flip a payload bit: CRC must catch it
  const auto good = wire(frames[6]);
  stream.insert(stream.end(), good.begin(), good.end());
  FrameDecoder decoder;
  const auto out = decode_all(decoder, stream);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0], frames[6]);
  EXPECT_EQ(decoder.stats().crc_errors + decoder.stats().framing_errors, 1u);
}

TEST(FrameDecoder, TruncatedFrameIsDiscardedAndTheNextOneSurvives) {
  const auto frames = one_of_each_message();
  auto cut = wire(frames[7]);
  cut.resize(cut.size() / 2);
  const auto good = wire(frames[8]);
  cut.insert(cut.end(), good.begin(), good.end());
  FrameDecoder decoder;
  const auto out = decode_all(decoder, cut);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0], frames[8]);
  EXPECT_EQ(decoder.stats().bytes_discarded, wire(frames[7]).size() / 2 - 1);
}

TEST(FrameDecoder, RejectsNonFiniteSpeedReportAndCountsIt) {
  for (const std::uint32_t bits : {0x7FC00000u, 0x7F800000u, 0xFF800000u}) {
    std::vector<std::byte> body = body_bytes({0x01, 0x11, 0x01, 0x09, 0x00, 0x09, 0x00, 0x01});
    for (int i = 0; i < 4; ++i) body.push_back(static_cast<std::byte>((bits >> (8 * i)) & 0xFF));
    body.push_back(std::byte{0});
    FrameDecoder decoder;
    Frame out;
    DecodeStatus last = DecodeStatus::NeedMore;
    for (auto b : wire_from_body(body)) {
      const auto status = decoder.push(b, out);
      if (status != DecodeStatus::NeedMore) last = status;
    }
    EXPECT_EQ(last, DecodeStatus::NonFinite);
    EXPECT_EQ(decoder.stats().non_finite, 1u);
    EXPECT_EQ(decoder.stats().frames, 0u);
  }
}

TEST(FrameDecoder, RefusesOtherProtocolVersionAndNamesIt) {
  FrameDecoder decoder;
  const auto out = decode_all(
      decoder, wire_from_body(body_bytes({0x02, 0x02, 0x01, 0x00, 0x00, 1, 2, 3, 4})));
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(decoder.stats().version_mismatches, 1u);
  ASSERT_TRUE(decoder.peer_version().has_value());
  EXPECT_EQ(*decoder.peer_version(), 2);
}

TEST(FrameDecoder, CountsMalformedPayloadsAsFramingErrors) {
  const std::vector<std::vector<std::byte>> bodies = {
      body_bytes({0x01, 0x7E, 0x01, 0x00, 0x00}),              // unknown type
      body_bytes({0x01, 0x10, 0x01, 0x00, 0x00, 0x05}),        // 5 wheels
      body_bytes({0x01, 0x10, 0x01, 0x00, 0x00, 0x02, 0, 0}),  // short payload
      body_bytes({0x01, 0x03, 0x01, 0x00, 0x00, 0x02}),        // arm value 2
      body_bytes({0x01, 0x02, 0x01, 0x00, 0x00, 1, 2, 3, 4, 5}),  // long heartbeat
      body_bytes({0x01, 0x02}),                                // shorter than a header
  };
  FrameDecoder decoder;
  for (const auto& body : bodies) EXPECT_TRUE(decode_all(decoder, wire_from_body(body)).empty());
  EXPECT_EQ(decoder.stats().framing_errors, bodies.size());
  EXPECT_EQ(decoder.stats().frames, 0u);
}

TEST(FrameDecoder, DropsOversizeRunAndResyncs) {
  std::vector<std::byte> stream(500, std::byte{0x55});
  const auto good = wire(one_of_each_message()[2]);
  stream.insert(stream.end(), good.begin(), good.end());
  FrameDecoder decoder;
  const auto out = decode_all(decoder, stream);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(decoder.stats().oversize_frames, 1u);
  EXPECT_EQ(decoder.stats().bytes_discarded, 500u);
}

TEST(FrameEncoder, RefusesNonFiniteCommandAndBadWheelCount) {
  Frame frame{.board_id = 1, .seq = 0,
              .message = WheelVoltage{.wheel_count = 2,
                                      .voltage_V = {1.0F, std::numeric_limits<float>::quiet_NaN()}}};
  ASSERT_FALSE(encode(frame).has_value());
  EXPECT_EQ(encode(frame).error(), EncodeError::NonFinite);
  frame.message = WheelVoltage{.wheel_count = 0};
  EXPECT_EQ(encode(frame).error(), EncodeError::BadChannelCount);
  frame.message = WheelSpeed{.wheel_count = 5};
  EXPECT_EQ(encode(frame).error(), EncodeError::BadChannelCount);
}

TEST(FrameEncoder, EncodedSizeIsTheSizeOfTheEncodingAndRefusesWhatEncodeRefuses) {
  for (const Frame& frame : one_of_each_message()) {
    EXPECT_EQ(encoded_size(frame).value(), encode(frame)->size) << message_name(message_type(frame.message));
  }
  for (std::uint8_t n = 1; n <= kMaxWheels; ++n) {  // zeros in the packet do not change it
    const Frame zeros{.message = WheelSpeed{.wheel_count = n}};
    EXPECT_EQ(encoded_size(zeros).value(), encode(zeros)->size) << int{n};
  }
  const Frame nan{.message = WheelVoltage{.wheel_count = 1, .voltage_V = {std::numeric_limits<float>::infinity()}}};
  EXPECT_EQ(encoded_size(nan).error(), EncodeError::NonFinite);
  EXPECT_EQ(encoded_size(Frame{.message = WheelSpeed{.wheel_count = 0}}).error(), EncodeError::BadChannelCount);
}

TEST(FrameEncoder, LargestFrameFitsTheDeclaredWireBound) {
  const Frame frame{.board_id = 1, .seq = 0xFFFF,
                    .message = WheelSpeed{.ack_seq = 0xFFFF, .wheel_count = 4,
                                          .speed_rad_s = {1, 2, 3, 4}, .status = {1, 2, 3, 4}}};
  EXPECT_EQ(wire(frame).size(), kMaxWireBytes);
}

}  // namespace
}  // namespace hilstation::protocol
