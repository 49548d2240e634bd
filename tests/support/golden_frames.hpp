#pragma once
// The wire frames of docs/protocol.md's golden block (its hex lines, in order), for every codec
// checked against the document: protocol/ (tests/daemon/cli), the firmware's C core on the host
// (tests/firmware) and on the simulated AVR (tests/firmware_sim).

#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace hilstation::test {

inline std::vector<std::vector<std::uint8_t>> golden_wire_frames() {
  std::ifstream doc(std::string(HILSTATION_SOURCE_DIR) + "/docs/protocol.md");
  EXPECT_TRUE(doc.good()) << "docs/protocol.md not found";
  std::vector<std::vector<std::uint8_t>> frames;
  std::string line;
  bool inside = false;
  while (std::getline(doc, line)) {
    if (line == "```golden") {
      inside = true;
    } else if (inside && line == "```") {
      break;
    } else if (inside && !line.starts_with("{")) {
      std::vector<std::uint8_t> bytes;
      std::istringstream in(line);
      unsigned value = 0;
      while (in >> std::hex >> value) bytes.push_back(static_cast<std::uint8_t>(value));
      frames.push_back(bytes);
    }
  }
  return frames;
}

}  // namespace hilstation::test
