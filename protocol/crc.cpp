#include "protocol/crc.hpp"

#include <boost/crc.hpp>

namespace hilstation::protocol {

namespace {
using BoostCrc16CcittFalse = boost::crc_optimal<16, 0x1021, 0xFFFF, 0x0000, false, false>;
}

void Crc16CcittFalse::update(std::span<const std::byte> data) noexcept {
  // Boost's crc_optimal keeps the running remainder; seeding it with ours continues the CRC.
  BoostCrc16CcittFalse crc(crc_);
  crc.process_bytes(data.data(), data.size());
  crc_ = static_cast<std::uint16_t>(crc.checksum());
}

std::uint16_t crc16_ccitt_false(std::span<const std::byte> data) noexcept {
  Crc16CcittFalse crc;
  crc.update(data);
  return crc.value();
}

}  // namespace hilstation::protocol
