#include "protocol/cobs.hpp"

#include <cassert>
#include <cstdint>

namespace hilstation::protocol {

std::size_t cobs_encode(std::span<const std::byte> packet, std::span<std::byte> out) noexcept {
  assert(out.size() >= cobs_max_encoded_size(packet.size()));
  std::size_t code_index = 0;
  std::size_t write = 1;
  std::uint8_t code = 1;
  for (const std::byte b : packet) {
    if (b == std::byte{0}) {
      out[code_index] = std::byte{code};
      code_index = write++;
      code = 1;
      continue;
    }
    out[write++] = b;
    if (++code == 0xFF) {
      out[code_index] = std::byte{code};
      code_index = write++;
      code = 1;
    }
  }
  out[code_index] = std::byte{code};
  return write;
}

std::optional<std::size_t> cobs_decode(std::span<const std::byte> encoded,
                                       std::span<std::byte> out) noexcept {
  std::size_t read = 0;
  std::size_t write = 0;
  while (read < encoded.size()) {
    const auto code = static_cast<std::uint8_t>(encoded[read++]);
    if (code == 0) return std::nullopt;
    const std::size_t run = code - 1u;
    if (read + run > encoded.size() || write + run > out.size()) return std::nullopt;
    for (std::size_t i = 0; i < run; ++i) {
      if (encoded[read] == std::byte{0}) return std::nullopt;
      out[write++] = encoded[read++];
    }
    // A code below 0xFF stands for a zero, except after the last block.
    if (code != 0xFF && read < encoded.size()) {
      if (write >= out.size()) return std::nullopt;
      out[write++] = std::byte{0};
    }
  }
  return write;
}

}  // namespace hilstation::protocol
