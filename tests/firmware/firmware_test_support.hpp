#pragma once
// Test support for the C firmware: fw_frame <-> protocol::Frame, the golden vectors of
// docs/protocol.md, random frames, and a bench that runs one board on the host port with the C++
// protocol/ codec as the host side, so every board test also crosses the two codecs.

#include <cstddef>
#include <cstdint>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "firmware/core/messages.h"
#include "firmware/core/valve_board.h"
#include "firmware/core/wheel_board.h"
#include "firmware/ports/host/host_port.h"
#include "protocol/frame_decoder.hpp"
#include "protocol/messages.hpp"
#include "support/golden_frames.hpp"

namespace hilstation::firmware_test {

[[nodiscard]] protocol::Frame to_cpp(const fw_frame& frame);
[[nodiscard]] fw_frame to_c(const protocol::Frame& frame);

using test::golden_wire_frames;  // docs/protocol.md's golden frames (support/golden_frames.hpp)

// A frame of a random type with random fields (finite floats, valid counts).
[[nodiscard]] protocol::Frame random_frame(std::mt19937_64& rng);

[[nodiscard]] std::vector<std::uint8_t> wire_of(const protocol::Frame& frame);

// The board config every test starts from (board id 1 for wheels, 2 for valves).
[[nodiscard]] fw_board_config board_config(std::uint8_t board_id);

// One board on the host port. The host side encodes with protocol::encode and decodes the
// board's bytes with protocol::FrameDecoder.
class Bench {
 public:
  Bench();
  Bench(const Bench&) = delete;
  Bench& operator=(const Bench&) = delete;

  void init_wheels(const fw_wheel_config& wheels, const fw_board_config& board = board_config(1));
  void init_valves(const fw_valve_config& valves, const fw_board_config& board = board_config(2));

  // Feeds the frame's wire bytes (or raw bytes) at the current time and polls once.
  void send(const protocol::Frame& frame);
  void send_bytes(std::span<const std::uint8_t> bytes);
  // Moves the clock to t_ms and polls once.
  void advance_to(std::uint32_t t_ms);
  // Moves the clock one millisecond at a time to t_ms, polling at each.
  void run_to(std::uint32_t t_ms);
  // Frames the board transmitted since the last call, decoded by protocol/.
  [[nodiscard]] std::vector<protocol::Frame> take();

  [[nodiscard]] fw_host_port& port() noexcept { return port_; }
  [[nodiscard]] fw_board& board() noexcept;
  [[nodiscard]] fw_wheel_board& wheels() noexcept { return wheels_; }
  [[nodiscard]] fw_valve_board& valves() noexcept { return valves_; }
  [[nodiscard]] const protocol::DecoderStats& host_decoder_stats() const noexcept {
    return host_decoder_.stats();
  }

 private:
  void poll();

  fw_host_port port_{};
  fw_wheel_board wheels_{};
  fw_valve_board valves_{};
  bool is_valve_ = false;
  protocol::FrameDecoder host_decoder_;
};

// Host-side frames the tests send.
[[nodiscard]] protocol::Frame arm(bool armed, std::uint8_t board_id = 1, std::uint16_t seq = 0);
[[nodiscard]] protocol::Frame volts(std::vector<float> v, std::uint16_t seq = 0,
                                    std::uint8_t board_id = 1);
[[nodiscard]] protocol::Frame valves(std::uint8_t mask, std::uint16_t seq = 0,
                                     std::uint8_t board_id = 2);

// The frames of one message type in a batch.
template <class T>
[[nodiscard]] std::vector<T> messages_of(const std::vector<protocol::Frame>& frames) {
  std::vector<T> out;
  for (const auto& f : frames) {
    if (const auto* m = std::get_if<T>(&f.message)) out.push_back(*m);
  }
  return out;
}

}  // namespace hilstation::firmware_test
