#include "protocol/frame_decoder.hpp"

#include <cmath>

#include "protocol/byte_order.hpp"
#include "protocol/cobs.hpp"
#include "protocol/crc.hpp"

namespace hilstation::protocol {

namespace {

using Parsed = Result<Message, DecodeStatus>;

bool valid_count(std::uint8_t count) noexcept { return count >= 1 && count <= kMaxWheels; }

Parsed finish(ByteReader& r, Message message) noexcept {
  if (!r.consumed_exactly()) return unexpected(DecodeStatus::BadFormat);
  return message;
}

Parsed parse_payload(MessageType type, ByteReader& r) noexcept {
  switch (type) {
    case MessageType::Hello: {
      Hello m;
      const std::uint8_t kind = r.u8();
      if (kind > static_cast<std::uint8_t>(BoardKind::ValveBoard)) {
        return unexpected(DecodeStatus::BadFormat);
      }
      m.board_kind = static_cast<BoardKind>(kind);
      m.channel_count = r.u8();
      for (auto& part : m.firmware_version) part = r.u8();
      return finish(r, m);
    }
    case MessageType::Heartbeat:
      return finish(r, Heartbeat{.uptime_ms = r.u32()});
    case MessageType::Arm: {
      const std::uint8_t armed = r.u8();
      if (armed > 1) return unexpected(DecodeStatus::BadFormat);
      return finish(r, Arm{.armed = armed == 1});
    }
    case MessageType::BoardStatus: {
      BoardStatus m;
      m.flags = r.u8();
      m.watchdog_trips = r.u16();
      m.crc_errors = r.u16();
      m.frames_rx = r.u32();
      return finish(r, m);
    }
    case MessageType::WheelVoltage: {
      WheelVoltage m;
      m.wheel_count = r.u8();
      if (!valid_count(m.wheel_count)) return unexpected(DecodeStatus::BadFormat);
      for (std::size_t i = 0; i < m.wheel_count; ++i) m.voltage_V[i] = r.f32();
      if (!r.consumed_exactly()) return unexpected(DecodeStatus::BadFormat);
      for (std::size_t i = 0; i < m.wheel_count; ++i) {
        if (!std::isfinite(m.voltage_V[i])) return unexpected(DecodeStatus::NonFinite);
      }
      return Message{m};
    }
    case MessageType::WheelSpeed: {
      WheelSpeed m;
      m.ack_seq = r.u16();
      m.wheel_count = r.u8();
      if (!valid_count(m.wheel_count)) return unexpected(DecodeStatus::BadFormat);
      for (std::size_t i = 0; i < m.wheel_count; ++i) m.speed_rad_s[i] = r.f32();
      for (std::size_t i = 0; i < m.wheel_count; ++i) m.status[i] = r.u8();
      if (!r.consumed_exactly()) return unexpected(DecodeStatus::BadFormat);
      for (std::size_t i = 0; i < m.wheel_count; ++i) {
        if (!std::isfinite(m.speed_rad_s[i])) return unexpected(DecodeStatus::NonFinite);
      }
      return Message{m};
    }
    case MessageType::ValveCommand:
      return finish(r, ValveCommand{.open_mask = r.u8()});
    case MessageType::ValveReport: {
      ValveReport m;
      m.ack_seq = r.u16();
      m.applied_mask = r.u8();
      m.status = r.u8();
      return finish(r, m);
    }
  }
  return unexpected(DecodeStatus::BadFormat);  // unknown message type
}

}  // namespace

Result<Frame, DecodeStatus> decode_stuffed(std::span<const std::byte> stuffed,
                                           std::uint8_t& version_seen) noexcept {
  std::array<std::byte, kMaxPacketBytes> packet{};
  const auto size = cobs_decode(stuffed, packet);
  if (!size || *size < kHeaderBytes + kCrcBytes) return unexpected(DecodeStatus::BadFormat);
  const auto body = std::span<const std::byte>(packet).first(*size - kCrcBytes);
  ByteReader crc_reader(std::span<const std::byte>(packet).subspan(*size - kCrcBytes, kCrcBytes));
  if (crc_reader.u16() != crc16_ccitt_false(body)) return unexpected(DecodeStatus::BadCrc);

  ByteReader r(body);
  version_seen = r.u8();
  if (version_seen != kProtocolVersion) return unexpected(DecodeStatus::VersionMismatch);
  const auto type = static_cast<MessageType>(r.u8());
  Frame frame;
  frame.board_id = r.u8();
  frame.seq = r.u16();
  auto message = parse_payload(type, r);
  if (!message) return unexpected(message.error());
  frame.message = std::move(message).value();
  return frame;
}

DecodeStatus FrameDecoder::push(std::byte byte, Frame& out) noexcept {
  if (byte != std::byte{0}) {
    if (size_ < buffer_.size()) {
      buffer_[size_++] = byte;
    } else {
      ++overflow_bytes_;
    }
    return DecodeStatus::NeedMore;
  }
  // Delimiter: an empty body is the gap between two frames, not an error.
  if (size_ == 0) return DecodeStatus::NeedMore;
  const std::size_t body_bytes = size_;
  size_ = 0;
  if (overflow_bytes_ > 0) {
    stats_.bytes_discarded += body_bytes + overflow_bytes_;
    overflow_bytes_ = 0;
    ++stats_.oversize_frames;
    return DecodeStatus::BadLength;
  }
  std::uint8_t version_seen = 0;
  auto decoded = decode_stuffed(std::span<const std::byte>(buffer_).first(body_bytes), version_seen);
  if (decoded) {
    out = std::move(decoded).value();
    ++stats_.frames;
    return DecodeStatus::Frame;
  }
  stats_.bytes_discarded += body_bytes;
  switch (decoded.error()) {
    case DecodeStatus::BadCrc: ++stats_.crc_errors; break;
    case DecodeStatus::NonFinite: ++stats_.non_finite; break;
    case DecodeStatus::VersionMismatch:
      ++stats_.version_mismatches;
      peer_version_ = version_seen;
      break;
    default: ++stats_.framing_errors; break;
  }
  return decoded.error();
}

std::string_view decode_status_text(DecodeStatus status) noexcept {
  switch (status) {
    case DecodeStatus::Frame: return "frame";
    case DecodeStatus::NeedMore: return "need more bytes";
    case DecodeStatus::BadLength: return "oversize frame";
    case DecodeStatus::BadCrc: return "CRC mismatch";
    case DecodeStatus::BadFormat: return "malformed frame";
    case DecodeStatus::NonFinite: return "non-finite value";
    case DecodeStatus::VersionMismatch: return "protocol version mismatch";
  }
  return "unknown";
}

}  // namespace hilstation::protocol
