#include "protocol/crc.hpp"

#include <gtest/gtest.h>

#include <string_view>

namespace hilstation::protocol {
namespace {

std::span<const std::byte> bytes_of(std::string_view text) {
  return std::as_bytes(std::span<const char>(text.data(), text.size()));
}

TEST(Crc16CcittFalse, MatchesCatalogueCheckValue) {
  EXPECT_EQ(crc16_ccitt_false(bytes_of("123456789")), kCrc16CcittFalseCheck);
}

TEST(Crc16CcittFalse, ContinuesAcrossChunks) {
  Crc16CcittFalse crc;
  crc.update(bytes_of("1234"));
  crc.update(bytes_of(""));
  crc.update(bytes_of("56789"));
  EXPECT_EQ(crc.value(), 0x29B1);
}

TEST(Crc16CcittFalse, EmptyInputIsInitialValue) {
  EXPECT_EQ(crc16_ccitt_false({}), 0xFFFF);
}

}  // namespace
}  // namespace hilstation::protocol
