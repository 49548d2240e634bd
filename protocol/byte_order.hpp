#pragma once
// Explicit little-endian field packing. Floats travel as IEEE-754 binary32 bit patterns, so the
// wire never depends on the host's struct layout or byte order.

#include <bit>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>

namespace hilstation::protocol {

static_assert(std::numeric_limits<float>::is_iec559, "the wire format needs IEEE-754 binary32");

// Appends fields to a fixed buffer; the caller sizes the buffer for the largest packet.
class ByteWriter {
 public:
  explicit ByteWriter(std::span<std::byte> out) noexcept : out_(out) {}
  void u8(std::uint8_t v) noexcept { out_[size_++] = std::byte{v}; }
  void u16(std::uint16_t v) noexcept {
    u8(static_cast<std::uint8_t>(v & 0xFFu));
    u8(static_cast<std::uint8_t>(v >> 8));
  }
  void u32(std::uint32_t v) noexcept {
    u16(static_cast<std::uint16_t>(v & 0xFFFFu));
    u16(static_cast<std::uint16_t>(v >> 16));
  }
  void f32(float v) noexcept { u32(std::bit_cast<std::uint32_t>(v)); }
  [[nodiscard]] std::size_t size() const noexcept { return size_; }
  [[nodiscard]] std::span<const std::byte> written() const noexcept {
    return out_.first(size_);
  }

 private:
  std::span<std::byte> out_;
  std::size_t size_ = 0;
};

// Reads fields in order; reading past the end sets a sticky failure flag and yields zeros.
class ByteReader {
 public:
  explicit ByteReader(std::span<const std::byte> in) noexcept : in_(in) {}
  std::uint8_t u8() noexcept {
    if (pos_ >= in_.size()) {
      overrun_ = true;
      return 0;
    }
    return static_cast<std::uint8_t>(in_[pos_++]);
  }
  std::uint16_t u16() noexcept {
    const std::uint16_t lo = u8();
    return static_cast<std::uint16_t>(lo | (u8() << 8));
  }
  std::uint32_t u32() noexcept {
    const std::uint32_t lo = u16();
    return lo | (static_cast<std::uint32_t>(u16()) << 16);
  }
  float f32() noexcept { return std::bit_cast<float>(u32()); }
  [[nodiscard]] std::size_t remaining() const noexcept {
    return overrun_ ? 0 : in_.size() - pos_;
  }
  // True when every byte was read and no read ran past the end.
  [[nodiscard]] bool consumed_exactly() const noexcept {
    return !overrun_ && pos_ == in_.size();
  }

 private:
  std::span<const std::byte> in_;
  std::size_t pos_ = 0;
  bool overrun_ = false;
};

}  // namespace hilstation::protocol
