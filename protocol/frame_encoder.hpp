#pragma once
// Encodes a Frame into its wire bytes: 0x00, COBS(header, payload, CRC), 0x00.
// Pure and allocation-free: the result lives in a fixed array sized for the largest frame.

#include <array>
#include <cstddef>
#include <span>

#include "protocol/messages.hpp"
#include "protocol/result.hpp"

namespace hilstation::protocol {

struct EncodedFrame {
  std::array<std::byte, kMaxWireBytes> bytes{};
  std::size_t size = 0;
  [[nodiscard]] std::span<const std::byte> view() const noexcept {
    return std::span<const std::byte>(bytes).first(size);
  }
};

enum class EncodeError : std::uint8_t {
  BadChannelCount,  // wheel_count outside 1..kMaxWheels
  NonFinite,        // a NaN or Inf physical value: never put on the wire
};

[[nodiscard]] Result<EncodedFrame, EncodeError> encode(const Frame& frame) noexcept;

// encode(frame)->size without encoding it (the same refusals), for an in-process radio that
// times frames by their length (daemon/emulator/board_radio.hpp).
[[nodiscard]] Result<std::size_t, EncodeError> encoded_size(const Frame& frame) noexcept;

// Writes the unstuffed packet (header, payload, CRC) into `out`; returns its size.
// Exposed for the golden-vector tests and docs/protocol.md.
[[nodiscard]] Result<std::size_t, EncodeError> encode_packet(
    const Frame& frame, std::span<std::byte, kMaxPacketBytes> out) noexcept;

[[nodiscard]] std::string_view encode_error_text(EncodeError error) noexcept;

}  // namespace hilstation::protocol
