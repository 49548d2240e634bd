#pragma once
// CRC-16/CCITT-FALSE (catalogue name; also CRC-16/IBM-3740): width 16, poly 0x1021,
// init 0xFFFF, refin false, refout false, xorout 0x0000, check 0x29B1 over ASCII "123456789".
// The firmware side verifies its implementation against the same check value.

#include <cstddef>
#include <cstdint>
#include <span>

namespace hilstation::protocol {

inline constexpr std::uint16_t kCrc16CcittFalseCheck = 0x29B1;

class Crc16CcittFalse {
 public:
  void update(std::span<const std::byte> data) noexcept;
  [[nodiscard]] std::uint16_t value() const noexcept { return crc_; }

 private:
  std::uint16_t crc_ = 0xFFFF;
};

[[nodiscard]] std::uint16_t crc16_ccitt_false(std::span<const std::byte> data) noexcept;

}  // namespace hilstation::protocol
