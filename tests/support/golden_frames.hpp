#pragma once
// The golden block of docs/protocol.md, read from the document itself, for every codec checked
// against it: protocol/ (tests/daemon/cli), the firmware's C core on the host (tests/firmware)
// and on the simulated AVR (tests/firmware_sim). The block holds pairs of lines: a frame as JSON,
// then its wire bytes in hex.

#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace hilstation::test {

struct GoldenVector {
  std::string json_line;
  std::string hex_line;
};

inline std::vector<GoldenVector> read_golden_vectors() {
  std::ifstream doc(std::string(HILSTATION_SOURCE_DIR) + "/docs/protocol.md");
  EXPECT_TRUE(doc.good()) << "docs/protocol.md not found";
  std::vector<GoldenVector> vectors;
  std::string line;
  bool inside = false;
  while (std::getline(doc, line)) {
    if (line == "```golden") {
      inside = true;
    } else if (inside && line == "```") {
      break;
    } else if (inside) {
      GoldenVector v{.json_line = line, .hex_line = {}};
      std::getline(doc, v.hex_line);
      vectors.push_back(v);
    }
  }
  return vectors;
}

// The wire bytes of each vector, in order.
inline std::vector<std::vector<std::uint8_t>> golden_wire_frames() {
  std::vector<std::vector<std::uint8_t>> frames;
  for (const GoldenVector& v : read_golden_vectors()) {
    std::vector<std::uint8_t> bytes;
    std::istringstream in(v.hex_line);
    unsigned value = 0;
    while (in >> std::hex >> value) bytes.push_back(static_cast<std::uint8_t>(value));
    frames.push_back(bytes);
  }
  return frames;
}

}  // namespace hilstation::test
