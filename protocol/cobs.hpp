#pragma once
// Consistent Overhead Byte Stuffing (Cheshire & Baker, 1999): removes every 0x00 from a packet
// so that 0x00 can delimit frames on the wire. Overhead: one byte per started 254 bytes.

#include <cstddef>
#include <optional>
#include <span>

namespace hilstation::protocol {

[[nodiscard]] constexpr std::size_t cobs_max_encoded_size(std::size_t packet_bytes) noexcept {
  return packet_bytes + packet_bytes / 254 + 1;
}

// Writes the stuffed form of `packet` into `out` (at least cobs_max_encoded_size bytes) and
// returns the number of bytes written.
std::size_t cobs_encode(std::span<const std::byte> packet, std::span<std::byte> out) noexcept;

// Unstuffs `encoded` (no delimiter) into `out`; nullopt if the input is not valid COBS
// (a 0x00 inside, a code byte pointing past the end) or does not fit.
std::optional<std::size_t> cobs_decode(std::span<const std::byte> encoded,
                                       std::span<std::byte> out) noexcept;

}  // namespace hilstation::protocol
