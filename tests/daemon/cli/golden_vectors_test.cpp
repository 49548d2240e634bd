// Pins the golden vectors of docs/protocol.md both ways, reading them from the document itself
// so the contract the firmware authors read is the one the tests check.

#include <gtest/gtest.h>

#include <cstdio>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "daemon/cli/frame_json.hpp"
#include "protocol/frame_decoder.hpp"
#include "protocol/frame_encoder.hpp"
#include "support/golden_frames.hpp"

namespace hilstation::daemon {
namespace {

using test::read_golden_vectors;

std::string to_hex(std::span<const std::byte> bytes) {
  std::ostringstream out;
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    char text[4];
    std::snprintf(text, sizeof text, i == 0 ? "%02x" : " %02x", static_cast<unsigned>(bytes[i]));
    out << text;
  }
  return out.str();
}

std::vector<std::byte> from_hex(const std::string& hex) {
  std::vector<std::byte> out;
  std::istringstream in(hex);
  unsigned value = 0;
  while (in >> std::hex >> value) out.push_back(static_cast<std::byte>(value));
  return out;
}

TEST(GoldenVectors, DocumentHoldsOneVectorPerMessageType) {
  const auto vectors = read_golden_vectors();
  std::set<std::string> types;
  for (const auto& v : vectors) types.insert(nlohmann::json::parse(v.json_line).at("type"));
  EXPECT_EQ(types.size(), 8u);
}

TEST(GoldenVectors, EncodeGivesTheDocumentedBytes) {
  for (const auto& v : read_golden_vectors()) {
    const auto frame = frame_from_json(nlohmann::json::parse(v.json_line));
    const auto encoded = protocol::encode(frame);
    ASSERT_TRUE(encoded.has_value()) << v.json_line;
    EXPECT_EQ(to_hex(encoded->view()), v.hex_line) << v.json_line;
  }
}

TEST(GoldenVectors, DecodeGivesTheDocumentedFrame) {
  for (const auto& v : read_golden_vectors()) {
    protocol::FrameDecoder decoder;
    std::vector<protocol::Frame> frames;
    decoder.push(from_hex(v.hex_line), [&](const protocol::Frame& f) { frames.push_back(f); });
    ASSERT_EQ(frames.size(), 1u) << v.hex_line;
    EXPECT_EQ(frames[0], frame_from_json(nlohmann::json::parse(v.json_line))) << v.hex_line;
  }
}

}  // namespace
}  // namespace hilstation::daemon
