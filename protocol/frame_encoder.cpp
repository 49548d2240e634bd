#include "protocol/frame_encoder.hpp"

#include <cmath>

#include "protocol/byte_order.hpp"
#include "protocol/cobs.hpp"
#include "protocol/crc.hpp"

namespace hilstation::protocol {

namespace {

// Writer: ByteWriter, or ByteCounter to size a payload without writing it.
template <class Writer>
struct PayloadWriter {
  Writer& w;

  void operator()(const Hello& m) const noexcept {
    w.u8(static_cast<std::uint8_t>(m.board_kind));
    w.u8(m.channel_count);
    for (const std::uint8_t part : m.firmware_version) w.u8(part);
  }
  void operator()(const Heartbeat& m) const noexcept {
    w.u32(m.uptime_ms);
  }
  void operator()(const Arm& m) const noexcept {
    w.u8(m.armed ? 1 : 0);
  }
  void operator()(const BoardStatus& m) const noexcept {
    w.u8(m.flags);
    w.u16(m.watchdog_trips);
    w.u16(m.crc_errors);
    w.u32(m.frames_rx);
  }
  void operator()(const WheelVoltage& m) const noexcept {
    w.u8(m.wheel_count);
    for (std::size_t i = 0; i < m.wheel_count; ++i) w.f32(m.voltage_V[i]);
  }
  void operator()(const WheelSpeed& m) const noexcept {
    w.u16(m.ack_seq);
    w.u8(m.wheel_count);
    for (std::size_t i = 0; i < m.wheel_count; ++i) w.f32(m.speed_rad_s[i]);
    for (std::size_t i = 0; i < m.wheel_count; ++i) w.u8(m.status[i]);
  }
  void operator()(const ValveCommand& m) const noexcept {
    w.u8(m.open_mask);
  }
  void operator()(const ValveReport& m) const noexcept {
    w.u16(m.ack_seq);
    w.u8(m.applied_mask);
    w.u8(m.status);
  }
};

// Counts what a ByteWriter would write.
struct ByteCounter {
  std::size_t size = 0;
  void u8(std::uint8_t) noexcept { size += 1; }
  void u16(std::uint16_t) noexcept { size += 2; }
  void u32(std::uint32_t) noexcept { size += 4; }
  void f32(float) noexcept { size += 4; }
};

template <std::size_t N>
bool all_finite(const std::array<float, N>& values, std::size_t count) noexcept {
  for (std::size_t i = 0; i < count; ++i) {
    if (!std::isfinite(values[i])) return false;
  }
  return true;
}

// Channel counts and float values are checked before any byte is written.
std::optional<EncodeError> validate(const Message& message) noexcept {
  if (const auto* m = std::get_if<WheelVoltage>(&message)) {
    if (m->wheel_count < 1 || m->wheel_count > kMaxWheels) return EncodeError::BadChannelCount;
    if (!all_finite(m->voltage_V, m->wheel_count)) return EncodeError::NonFinite;
  }
  if (const auto* m = std::get_if<WheelSpeed>(&message)) {
    if (m->wheel_count < 1 || m->wheel_count > kMaxWheels) return EncodeError::BadChannelCount;
    if (!all_finite(m->speed_rad_s, m->wheel_count)) return EncodeError::NonFinite;
  }
  return std::nullopt;
}

}  // namespace

Result<std::size_t, EncodeError> encode_packet(const Frame& frame,
                                               std::span<std::byte, kMaxPacketBytes> out) noexcept {
  if (const auto error = validate(frame.message)) return unexpected(*error);
  ByteWriter w(out);
  w.u8(kProtocolVersion);
  w.u8(static_cast<std::uint8_t>(message_type(frame.message)));
  w.u8(frame.board_id);
  w.u16(frame.seq);
  std::visit(PayloadWriter<ByteWriter>{w}, frame.message);
  w.u16(crc16_ccitt_false(w.written()));
  return w.size();
}

Result<EncodedFrame, EncodeError> encode(const Frame& frame) noexcept {
  std::array<std::byte, kMaxPacketBytes> packet{};
  const auto packet_size = encode_packet(frame, packet);
  if (!packet_size) return unexpected(packet_size.error());
  EncodedFrame encoded;
  encoded.bytes[0] = std::byte{0};
  const std::size_t stuffed =
      cobs_encode(std::span<const std::byte>(packet).first(*packet_size),
                  std::span<std::byte>(encoded.bytes).subspan(1));
  encoded.bytes[1 + stuffed] = std::byte{0};
  encoded.size = stuffed + 2;
  return encoded;
}

Result<std::size_t, EncodeError> encoded_size(const Frame& frame) noexcept {
  if (const auto error = validate(frame.message)) return unexpected(*error);
  ByteCounter payload;
  std::visit(PayloadWriter<ByteCounter>{payload}, frame.message);
  // Two delimiters around the stuffed packet; COBS makes a packet under 254 bytes exactly one
  // byte longer.
  static_assert(kMaxPacketBytes < 254);
  return kHeaderBytes + payload.size + kCrcBytes + 1 + 2;
}

std::string_view encode_error_text(EncodeError error) noexcept {
  switch (error) {
    case EncodeError::BadChannelCount:
      return "wheel count must be 1 to 4";
    case EncodeError::NonFinite:
      return "non-finite value (NaN or Inf) cannot be sent";
  }
  return "unknown encode error";
}

}  // namespace hilstation::protocol
