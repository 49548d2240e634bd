// The operator's frame tool as a real process: encode | decode gives back the same fields, and
// garbage between frames loses no valid frame.

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "support/shell_command.hpp"

namespace {

namespace fs = std::filesystem;
using hilstation::test::run_shell;

std::vector<nlohmann::json> json_lines(const std::string& text) {
  std::vector<nlohmann::json> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty()) lines.push_back(nlohmann::json::parse(line));
  }
  return lines;
}

const std::vector<std::string> kFrames = {
    R"({"type":"wheel_voltage","board":1,"seq":7,"volts":[0.5,-1.25,0,2]})",
    R"({"type":"wheel_speed","board":1,"seq":8,"ack_seq":7,"rad_s":[104.7,-0.1,3.3],"status":[0,4,8]})",
    R"({"type":"valve_command","board":2,"seq":9,"valves":[1,0,0,1,0,0,0,1]})",
    R"({"type":"hello","board":1,"seq":0,"board_kind":"wheel","channels":4,"firmware":"1.2.3"})",
    R"({"type":"board_status","board":1,"seq":3,"armed":true,"watchdog_trips":2,"crc_errors":1,"frames_rx":99})",
};

fs::path scratch(const std::string& name) {
  return fs::temp_directory_path() / ("hilstation-frame-" + name + "-" + std::to_string(getpid()));
}

TEST(FrameTool, EncodeThenDecodeGivesBackTheFieldsThroughGarbage) {
  const fs::path input = scratch("in.jsonl"), frames = scratch("frames.bin"),
                 noisy = scratch("noisy.bin");
  {
    std::ofstream out(input);
    for (int repeat = 0; repeat < 20; ++repeat) {
      for (const auto& f : kFrames) out << f << '\n';
    }
  }
  int code = -1;
  run_shell(std::string(HILSTATION_BINARY) + " frame encode < " + input.string() + " > " +
          frames.string(),
      &code);
  ASSERT_EQ(code, 0);
  // Garbage (no 0x00, so it never delimits anything itself) between frames: after a frame's
  // closing delimiter, the second of each pair (COBS data holds no zero).
  std::ifstream raw(frames, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(raw)), {});
  std::mt19937 rng(4);
  std::string stream;
  int zeros = 0;
  for (const char c : bytes) {
    stream += c;
    if (c == '\0' && ++zeros % 2 == 0 && rng() % 2 == 0) {
      for (int g = 0; g < 1 + static_cast<int>(rng() % 20); ++g) {
        stream += static_cast<char>(1 + rng() % 255);
      }
    }
  }
  stream += '\0';  // ends any garbage after the last frame, so nothing is left incomplete
  std::ofstream(noisy, std::ios::binary) << stream;

  const auto lines = json_lines(run_shell(std::string(HILSTATION_BINARY) + " frame decode < " +
                                    noisy.string(), &code));
  ASSERT_EQ(code, 0);
  ASSERT_EQ(lines.size(), 20 * kFrames.size() + 1);
  for (std::size_t i = 0; i + 1 < lines.size(); ++i) {
    const auto expected = nlohmann::json::parse(kFrames[i % kFrames.size()]);
    for (const auto& [key, value] : expected.items()) {
      if (key == "volts" || key == "rad_s") {
        for (std::size_t k = 0; k < value.size(); ++k) {
          EXPECT_FLOAT_EQ(lines[i][key][k].get<float>(), value[k].get<float>()) << key;
        }
      } else if (key == "valves") {
        for (std::size_t k = 0; k < value.size(); ++k) {
          EXPECT_EQ(lines[i][key][k].get<bool>(), value[k].get<int>() == 1);
        }
      } else {
        EXPECT_EQ(lines[i][key], value) << key << " in line " << i;
      }
    }
  }
  const auto& summary = lines.back()["summary"];
  EXPECT_EQ(summary["frames"], 20 * kFrames.size());
  EXPECT_GT(summary["bytes_discarded"].get<int>(), 0);
  EXPECT_EQ(summary["bytes_incomplete"], 0);
}

TEST(FrameTool, HexDecodeAndBadLinesAreReportedWithTheirLineNumber) {
  int code = -1;
  const auto lines = json_lines(run_shell("echo '00 05 01 02 01 2a 04 40 e2 01 03 60 e4 00' | " +
                                    std::string(HILSTATION_BINARY) + " frame decode --hex", &code));
  ASSERT_EQ(code, 0);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0]["type"], "heartbeat");
  EXPECT_EQ(lines[0]["uptime_ms"], 123456);

  const std::string errors =
      run_shell("printf '%s\\n' '{\"type\":\"wheel_voltage\",\"board\":1}' 'not json' | " +
              std::string(HILSTATION_BINARY) + " frame encode --hex 2>&1 >/dev/null",
          &code);
  EXPECT_EQ(code, 1);
  EXPECT_NE(errors.find("stdin line 1: missing field \"volts\""), std::string::npos) << errors;
  EXPECT_NE(errors.find("stdin line 2:"), std::string::npos) << errors;
}

TEST(FrameTool, PortsListsOrSaysThereAreNone) {
  int code = -1;
  const std::string out = run_shell(std::string(HILSTATION_BINARY) + " ports", &code);
  EXPECT_EQ(code, 0);
  EXPECT_FALSE(out.empty());
}

}  // namespace
