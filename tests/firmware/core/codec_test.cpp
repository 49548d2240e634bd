// The C codec (firmware/core: CRC, COBS, packing, messages, decoder) against docs/protocol.md's
// golden vectors and against protocol/'s C++ encoder and decoder, both ways.

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "firmware/core/cobs.h"
#include "firmware/core/crc16.h"
#include "firmware/core/decoder.h"
#include "firmware/core/pack.h"
#include "firmware/firmware_test_support.hpp"
#include "protocol/cobs.hpp"
#include "protocol/frame_decoder.hpp"

namespace hilstation::firmware_test {
namespace {

std::vector<std::uint8_t> fw_wire_of(const fw_frame& frame) {
  std::vector<std::uint8_t> out(FW_MAX_WIRE_BYTES);
  out.resize(fw_encode_frame(&frame, out.data()));
  return out;
}

// Feeds bytes to the C decoder; returns the frames it delivered.
std::vector<protocol::Frame> fw_decode(fw_decoder& d, const std::vector<std::uint8_t>& bytes) {
  std::vector<protocol::Frame> frames;
  fw_frame frame;
  for (const std::uint8_t b : bytes) {
    if (fw_decoder_push(&d, b, &frame) == FW_DECODE_FRAME) frames.push_back(to_cpp(frame));
  }
  return frames;
}

TEST(FirmwareCrc16, CheckValueOf123456789Is0x29B1) {
  const std::uint8_t text[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(fw_crc16_update(FW_CRC16_INIT, text, sizeof text), 0x29B1);
}

TEST(FirmwareCrc16, RunningUpdateEqualsOneShot) {
  const std::uint8_t text[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(fw_crc16_update(fw_crc16_update(FW_CRC16_INIT, text, 4), text + 4, 5), 0x29B1);
}

TEST(FirmwareCobs, StuffsLikeProtocolCobsOnRandomPacketsAndUnstuffsBack) {
  std::mt19937_64 rng(10);
  for (int round = 0; round < 2000; ++round) {
    std::vector<std::uint8_t> packet(rng() % 300);
    for (auto& b : packet) b = (rng() % 3 == 0) ? 0 : static_cast<std::uint8_t>(rng());
    std::vector<std::uint8_t> c(FW_COBS_MAX_ENCODED(packet.size()));
    c.resize(fw_cobs_encode(packet.data(), packet.size(), c.data()));
    std::vector<std::byte> cpp(protocol::cobs_max_encoded_size(packet.size()));
    cpp.resize(protocol::cobs_encode(std::as_bytes(std::span(packet)), cpp));
    ASSERT_EQ(c.size(), cpp.size());
    for (std::size_t i = 0; i < c.size(); ++i) ASSERT_EQ(c[i], static_cast<std::uint8_t>(cpp[i]));
    std::vector<std::uint8_t> back(packet.size() + 1);
    std::size_t n = 0;
    ASSERT_TRUE(fw_cobs_decode(c.data(), c.size(), back.data(), back.size(), &n));
    back.resize(n);
    EXPECT_EQ(back, packet);
  }
}

TEST(FirmwareCobs, RefusesAZeroInsideAndARunPastTheEnd) {
  std::uint8_t out[8];
  std::size_t n = 0;
  const std::uint8_t zero_inside[] = {0x03, 0x11, 0x00};
  const std::uint8_t run_past_end[] = {0x05, 0x11, 0x22};
  EXPECT_FALSE(fw_cobs_decode(zero_inside, sizeof zero_inside, out, sizeof out, &n));
  EXPECT_FALSE(fw_cobs_decode(run_past_end, sizeof run_past_end, out, sizeof out, &n));
}

TEST(FirmwarePack, FloatsTravelAsTheirBinary32PatternLeastSignificantByteFirst) {
  std::uint8_t bytes[4];
  fw_put_f32(bytes, -1.25F);  // 0xBFA00000
  EXPECT_EQ(bytes[0], 0x00);
  EXPECT_EQ(bytes[1], 0x00);
  EXPECT_EQ(bytes[2], 0xA0);
  EXPECT_EQ(bytes[3], 0xBF);
  EXPECT_EQ(fw_get_f32(bytes), -1.25F);
  fw_put_u32(bytes, 0x01020304U);
  EXPECT_EQ(bytes[0], 0x04);
  EXPECT_EQ(fw_get_u32(bytes), 0x01020304U);
  EXPECT_EQ(fw_get_u16(bytes + 2), 0x0102);
}

TEST(FirmwarePack, NaNAndInfinitiesAreNotFinite) {
  EXPECT_FALSE(fw_f32_is_finite(std::numeric_limits<float>::quiet_NaN()));
  EXPECT_FALSE(fw_f32_is_finite(std::numeric_limits<float>::infinity()));
  EXPECT_FALSE(fw_f32_is_finite(-std::numeric_limits<float>::infinity()));
  EXPECT_TRUE(fw_f32_is_finite(std::numeric_limits<float>::max()));
  EXPECT_TRUE(fw_f32_is_finite(std::numeric_limits<float>::denorm_min()));
  EXPECT_TRUE(fw_f32_is_finite(-0.0F));
}

TEST(FirmwareGoldenVectors, DocumentHoldsTenVectors) { EXPECT_EQ(golden_wire_frames().size(), 10u); }

TEST(FirmwareGoldenVectors, FirmwareDecodesEachToProtocolsFrameAndEncodesItToTheSameBytes) {
  for (const auto& wire : golden_wire_frames()) {
    protocol::FrameDecoder cpp;
    std::vector<protocol::Frame> expected;
    cpp.push(std::as_bytes(std::span(wire)), [&](const protocol::Frame& f) { expected.push_back(f); });
    ASSERT_EQ(expected.size(), 1u);
    fw_decoder d;
    fw_decoder_init(&d);
    const auto decoded = fw_decode(d, wire);
    ASSERT_EQ(decoded.size(), 1u);
    EXPECT_EQ(decoded[0], expected[0]);
    EXPECT_EQ(fw_wire_of(to_c(expected[0])), wire);
  }
}

TEST(FirmwareCodec, ProtocolEncodedRandomFramesDecodeInFirmwareToTheSameFrame) {
  std::mt19937_64 rng(11);
  fw_decoder d;
  fw_decoder_init(&d);
  for (int round = 0; round < 5000; ++round) {
    const protocol::Frame frame = random_frame(rng);
    const auto decoded = fw_decode(d, wire_of(frame));
    ASSERT_EQ(decoded.size(), 1u);
    ASSERT_EQ(decoded[0], frame) << "round " << round;
  }
  EXPECT_EQ(d.stats.frames, 5000u);
  EXPECT_EQ(d.stats.bytes_discarded, 0u);
}

TEST(FirmwareCodec, FirmwareEncodedRandomFramesDecodeInProtocolToTheSameFrame) {
  std::mt19937_64 rng(12);
  protocol::FrameDecoder cpp;
  for (int round = 0; round < 5000; ++round) {
    const protocol::Frame frame = random_frame(rng);
    const auto wire = fw_wire_of(to_c(frame));
    ASSERT_EQ(wire, wire_of(frame)) << "round " << round;
    std::vector<protocol::Frame> decoded;
    cpp.push(std::as_bytes(std::span(wire)), [&](const protocol::Frame& f) { decoded.push_back(f); });
    ASSERT_EQ(decoded.size(), 1u);
    ASSERT_EQ(decoded[0], frame) << "round " << round;
  }
}

TEST(FirmwareCodec, EncoderRefusesNonFiniteValuesAndBadWheelCounts) {
  fw_frame f = to_c(volts({1.0F, 2.0F}));
  f.u.wheel_voltage.voltage_V[1] = std::numeric_limits<float>::quiet_NaN();
  std::uint8_t out[FW_MAX_WIRE_BYTES];
  EXPECT_EQ(fw_encode_frame(&f, out), 0u);
  f.u.wheel_voltage.voltage_V[1] = 1.0F;
  f.u.wheel_voltage.wheel_count = 5;
  EXPECT_EQ(fw_encode_frame(&f, out), 0u);
}

// Garbage, corrupted frames, oversize runs, other versions and NaNs in the same stream: the C
// decoder delivers the same frames as protocol::FrameDecoder and ends with the same counters.
TEST(FirmwareDecoder, KeepsProtocolsCountersOnAStreamOfDamagedFrames) {
  std::mt19937_64 rng(13);
  std::vector<std::uint8_t> stream;
  for (int round = 0; round < 3000; ++round) {
    auto wire = wire_of(random_frame(rng));
    switch (rng() % 7) {
      case 0:  // one bit flipped
        wire[1 + rng() % (wire.size() - 2)] ^= static_cast<std::uint8_t>(1U << (rng() % 8));
        break;
      case 1:  // garbage before the frame
        for (int i = 0; i < static_cast<int>(rng() % 40); ++i) stream.push_back(static_cast<std::uint8_t>(rng()));
        break;
      case 2:  // truncated
        wire.resize(1 + rng() % (wire.size() - 1));
        break;
      case 3: {  // another protocol version with a valid CRC, or a NaN in a wheel frame
        std::vector<std::uint8_t> packet(FW_MAX_PACKET_BYTES);
        std::size_t n = 0;
        ASSERT_TRUE(fw_cobs_decode(wire.data() + 1, wire.size() - 2, packet.data(), packet.size(), &n));
        if (packet[1] == FW_MSG_WHEEL_VOLTAGE) {
          fw_put_f32(packet.data() + 6, std::numeric_limits<float>::infinity());
        } else {
          packet[0] = 2;
        }
        fw_put_u16(packet.data() + n - 2, fw_crc16_update(FW_CRC16_INIT, packet.data(), n - 2));
        wire.assign(FW_MAX_WIRE_BYTES, 0);
        wire.resize(fw_cobs_encode(packet.data(), n, wire.data() + 1) + 2);
        wire.back() = 0;
        break;
      }
      case 4:  // an oversize run of non-zero bytes
        for (int i = 0; i < 40; ++i) stream.push_back(static_cast<std::uint8_t>(1 + rng() % 255));
        break;
      default: break;
    }
    stream.insert(stream.end(), wire.begin(), wire.end());
  }
  protocol::FrameDecoder cpp;
  std::vector<protocol::Frame> expected;
  cpp.push(std::as_bytes(std::span(stream)), [&](const protocol::Frame& f) { expected.push_back(f); });
  fw_decoder d;
  fw_decoder_init(&d);
  EXPECT_EQ(fw_decode(d, stream), expected);
  const protocol::DecoderStats& s = cpp.stats();
  EXPECT_EQ(d.stats.frames, s.frames);
  EXPECT_EQ(d.stats.crc_errors, s.crc_errors);
  EXPECT_EQ(d.stats.framing_errors, s.framing_errors);
  EXPECT_EQ(d.stats.oversize_frames, s.oversize_frames);
  EXPECT_EQ(d.stats.non_finite, s.non_finite);
  EXPECT_EQ(d.stats.version_mismatches, s.version_mismatches);
  EXPECT_EQ(d.stats.bytes_discarded, s.bytes_discarded);
  EXPECT_EQ(d.peer_version, 2);
  // Every kind of damage occurred, so the comparison covers each counter.
  EXPECT_GT(s.crc_errors, 0u);
  EXPECT_GT(s.framing_errors, 0u);
  EXPECT_GT(s.oversize_frames, 0u);
  EXPECT_GT(s.non_finite, 0u);
  EXPECT_GT(s.version_mismatches, 0u);
}

}  // namespace
}  // namespace hilstation::firmware_test
