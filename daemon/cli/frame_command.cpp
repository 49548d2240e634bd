// `hilstation frame encode|decode`: the operator's link debugging tool.

#include <array>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "daemon/cli/commands.hpp"
#include "daemon/cli/frame_json.hpp"
#include "protocol/frame_encoder.hpp"

namespace hilstation::daemon {

namespace {

using nlohmann::json;

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::string to_hex(std::span<const std::byte> bytes) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string out;
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    if (i > 0) out += ' ';
    const auto b = static_cast<unsigned>(bytes[i]);
    out += kDigits[b >> 4];
    out += kDigits[b & 0xF];
  }
  return out;
}

// Reads one JSON object per line; writes each encoded frame (raw bytes, or a hex line).
int encode_stdin(bool hex_output) {
  std::string line;
  int line_number = 0;
  int failures = 0;
  while (std::getline(std::cin, line)) {
    ++line_number;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    try {
      const auto frame = frame_from_json(json::parse(line));
      const auto encoded = protocol::encode(frame);
      if (!encoded) {
        throw std::invalid_argument(std::string(protocol::encode_error_text(encoded.error())));
      }
      if (hex_output) {
        std::printf("%s\n", to_hex(encoded->view()).c_str());
      } else {
        std::fwrite(encoded->view().data(), 1, encoded->size, stdout);
      }
    } catch (const std::exception& e) {  // json::parse_error and our invalid_argument
      std::fprintf(stderr, "hilstation frame encode: stdin line %d: %s\n", line_number, e.what());
      ++failures;
    }
  }
  std::fflush(stdout);
  return failures == 0 ? 0 : 1;
}

// Hex text to bytes; whitespace, ':' and ',' separate nothing, an optional "0x" prefix per
// byte is accepted. Throws on any other character or an odd digit count.
std::vector<std::byte> hex_to_bytes(const std::string& text, int line_number) {
  std::vector<std::byte> out;
  int high = -1;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == ' ' || c == '\t' || c == '\r' || c == ':' || c == ',') continue;
    if (c == '0' && i + 1 < text.size() && (text[i + 1] == 'x' || text[i + 1] == 'X') &&
        high < 0) {
      ++i;
      continue;
    }
    const int digit = hex_digit(c);
    if (digit < 0) {
      throw std::invalid_argument("stdin line " + std::to_string(line_number) +
                                  ": not a hex digit: '" + std::string(1, c) + "'");
    }
    if (high < 0) {
      high = digit;
    } else {
      out.push_back(static_cast<std::byte>(high << 4 | digit));
      high = -1;
    }
  }
  if (high >= 0) {
    throw std::invalid_argument("stdin line " + std::to_string(line_number) +
                                ": odd number of hex digits");
  }
  return out;
}

int decode_stdin(bool hex_input) {
  protocol::FrameDecoder decoder;
  const auto print_frame = [](const protocol::Frame& frame) {
    std::printf("%s\n", frame_to_json(frame).dump().c_str());
  };
  int status = 0;
  if (hex_input) {
    std::string line;
    int line_number = 0;
    while (std::getline(std::cin, line)) {
      try {
        const auto bytes = hex_to_bytes(line, ++line_number);
        decoder.push(bytes, print_frame);
      } catch (const std::invalid_argument& e) {
        std::fprintf(stderr, "hilstation frame decode: %s\n", e.what());
        status = 1;
      }
    }
  } else {
    std::array<std::byte, 4096> chunk{};
    std::size_t n = 0;
    while ((n = std::fread(chunk.data(), 1, chunk.size(), stdin)) > 0) {
      decoder.push(std::span<const std::byte>(chunk).first(n), print_frame);
      std::fflush(stdout);
    }
  }
  auto summary = decoder_stats_to_json(decoder.stats());
  summary["bytes_incomplete"] = decoder.pending_bytes();
  if (const auto peer = decoder.peer_version()) {
    summary["peer_protocol_version"] = *peer;
    std::fprintf(stderr,
                 "hilstation frame decode: %llu frame(s) of protocol version %u refused; this "
                 "build speaks version %u\n",
                 static_cast<unsigned long long>(decoder.stats().version_mismatches), *peer,
                 protocol::kProtocolVersion);
  }
  std::printf("%s\n", nlohmann::ordered_json{{"summary", summary}}.dump().c_str());
  return status;
}

}  // namespace

void add_frame_command(CLI::App& app, int& exit_code) {
  auto* frame = app.add_subcommand("frame", "Encode or decode board-link frames (link debugging)");
  frame->require_subcommand(1);

  auto* encode = frame->add_subcommand(
      "encode",
      "Read one JSON object per line on stdin, e.g.\n"
      "  {\"type\":\"wheel_voltage\",\"board\":1,\"seq\":7,\"volts\":[0.5,-1.25,0,2]}\n"
      "and write the encoded frames to stdout (fields per type: docs/protocol.md)");
  // CLI11 binds flags by reference; the options live as long as the callbacks that read them.
  auto hex = std::make_shared<bool>(false);
  encode->add_flag("--hex", *hex, "Write each frame as a line of hex text instead of bytes");
  encode->callback([&exit_code, hex] { exit_code = encode_stdin(*hex); });

  auto* decode = frame->add_subcommand(
      "decode",
      "Read raw bytes on stdin; write one JSON line per valid frame, then one line of counters");
  decode->add_flag("--hex", *hex, "Read hex text (whitespace-separated bytes) instead of raw bytes");
  decode->callback([&exit_code, hex] { exit_code = decode_stdin(*hex); });
}

}  // namespace hilstation::daemon
