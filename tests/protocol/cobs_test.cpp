#include "protocol/cobs.hpp"

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace hilstation::protocol {
namespace {

std::vector<std::byte> bytes(std::initializer_list<int> values) {
  std::vector<std::byte> out;
  for (int v : values) out.push_back(static_cast<std::byte>(v));
  return out;
}

std::vector<std::byte> encoded(const std::vector<std::byte>& packet) {
  std::vector<std::byte> out(cobs_max_encoded_size(packet.size()));
  out.resize(cobs_encode(packet, out));
  return out;
}

// Vectors from Cheshire & Baker's paper and the usual COBS examples.
TEST(Cobs, EncodesReferenceVectors) {
  EXPECT_EQ(encoded(bytes({0x00})), bytes({0x01, 0x01}));
  EXPECT_EQ(encoded(bytes({0x00, 0x00})), bytes({0x01, 0x01, 0x01}));
  EXPECT_EQ(encoded(bytes({0x11, 0x22, 0x00, 0x33})), bytes({0x03, 0x11, 0x22, 0x02, 0x33}));
  EXPECT_EQ(encoded(bytes({0x11, 0x00, 0x00, 0x00})), bytes({0x02, 0x11, 0x01, 0x01, 0x01}));
  EXPECT_EQ(encoded({}), bytes({0x01}));
}

TEST(Cobs, RoundTripsRandomPacketsWithoutZerosInOutput) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 500; ++trial) {
    std::vector<std::byte> packet(rng() % 600);
    for (auto& b : packet) b = static_cast<std::byte>(rng() % 4 == 0 ? 0 : rng() % 256);
    const auto stuffed = encoded(packet);
    for (auto b : stuffed) ASSERT_NE(b, std::byte{0});
    std::vector<std::byte> back(packet.size() + 1);
    const auto size = cobs_decode(stuffed, back);
    ASSERT_TRUE(size.has_value());
    back.resize(*size);
    EXPECT_EQ(back, packet);
  }
}

TEST(Cobs, RejectsCodeBytePointingPastTheEnd) {
  std::vector<std::byte> out(16);
  EXPECT_FALSE(cobs_decode(bytes({0x05, 0x11, 0x22}), out).has_value());
}

TEST(Cobs, RejectsZeroInsideEncodedData) {
  std::vector<std::byte> out(16);
  EXPECT_FALSE(cobs_decode(bytes({0x03, 0x11, 0x00}), out).has_value());
}

TEST(Cobs, RejectsOutputThatDoesNotFit) {
  std::vector<std::byte> out(2);
  EXPECT_FALSE(cobs_decode(bytes({0x04, 0x11, 0x22, 0x33}), out).has_value());
}

}  // namespace
}  // namespace hilstation::protocol
