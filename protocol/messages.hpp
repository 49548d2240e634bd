#pragma once
// Board link message set, protocol version 1. Byte layouts are in docs/protocol.md.
//
// Packet (before COBS stuffing; all multi-byte fields little-endian):
//   off size type  field
//   0   1    u8    protocol_version   kProtocolVersion; stays at offset 0 in every version
//   1   1    u8    message type       MessageType
//   2   1    u8    board_id           0 = host, 1..254 boards, 255 = broadcast
//   3   2    u16   seq                per-sender, per-type-independent, wraps at 65535
//   5   n    ...   payload            per message, below
//   5+n 2    u16   crc                CRC-16/CCITT-FALSE over bytes [0, 5+n)
// Wire frame: 0x00, COBS(packet), 0x00. The leading delimiter ends any garbage before the
// frame, so no garbage can ever swallow a valid frame.

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <variant>

namespace hilstation::protocol {

inline constexpr std::uint8_t kProtocolVersion = 1;
inline constexpr std::size_t kMaxWheels = 4;
inline constexpr std::size_t kValveCount = 8;
inline constexpr std::uint8_t kHostBoardId = 0;
inline constexpr std::uint8_t kBroadcastBoardId = 255;

enum class MessageType : std::uint8_t {
  Hello = 0x01,
  Heartbeat = 0x02,
  Arm = 0x03,
  BoardStatus = 0x04,
  WheelVoltage = 0x10,
  WheelSpeed = 0x11,
  ValveCommand = 0x20,
  ValveReport = 0x21,
};

enum class BoardKind : std::uint8_t { Host = 0, WheelBoard = 1, ValveBoard = 2 };

// Payload: board_kind u8, channel_count u8 (wheels or valves; 0 for the host),
// firmware major u8, minor u8, patch u8. Sent by both sides at link start.
struct Hello {
  BoardKind board_kind = BoardKind::Host;
  std::uint8_t channel_count = 0;
  std::array<std::uint8_t, 3> firmware_version{};  // major, minor, patch
  bool operator==(const Hello&) const = default;
};

// Payload: uptime_ms u32. Either side; proves the link is alive when nothing else flows.
struct Heartbeat {
  std::uint32_t uptime_ms = 0;
  bool operator==(const Heartbeat&) const = default;
};

// Payload: armed u8 (1 arm, 0 disarm; any other value is a format error).
// A disarmed board holds 0 V on every wheel / every valve closed.
struct Arm {
  bool armed = false;
  bool operator==(const Arm&) const = default;
};

// Board status flag bits (BoardStatus.flags).
namespace board_flag {
inline constexpr std::uint8_t kArmed = 1u << 0;
inline constexpr std::uint8_t kWatchdogActive = 1u << 1;  // outputs held safe by the watchdog
inline constexpr std::uint8_t kFault = 1u << 2;           // a board-side fault is present
}  // namespace board_flag

// Payload: flags u8, watchdog_trips u16, crc_errors u16, frames_rx u32. Board to host.
struct BoardStatus {
  std::uint8_t flags = 0;
  std::uint16_t watchdog_trips = 0;
  std::uint16_t crc_errors = 0;
  std::uint32_t frames_rx = 0;
  bool operator==(const BoardStatus&) const = default;
};

// Payload: wheel_count u8 (1..4), then wheel_count × f32 armature voltage [V]. Host to board.
struct WheelVoltage {
  std::uint8_t wheel_count = 0;
  std::array<float, kMaxWheels> voltage_V{};  // entries past wheel_count are zero
  bool operator==(const WheelVoltage&) const = default;
};

// Per-wheel status bits (WheelSpeed.status).
namespace wheel_flag {
inline constexpr std::uint8_t kWatchdogZeroed = 1u << 0;  // command timed out, 0 V applied
inline constexpr std::uint8_t kVoltageLimited = 1u << 1;  // command clipped to the supply
inline constexpr std::uint8_t kSpeedLimited = 1u << 2;    // wheel at its speed limit
inline constexpr std::uint8_t kFailed = 1u << 3;          // driver reports a failed wheel
}  // namespace wheel_flag

// Payload: ack_seq u16 (seq of the last WheelVoltage applied), wheel_count u8 (1..4), then
// wheel_count × f32 tachometer speed [rad/s], then wheel_count × u8 status. Board to host.
struct WheelSpeed {
  std::uint16_t ack_seq = 0;
  std::uint8_t wheel_count = 0;
  std::array<float, kMaxWheels> speed_rad_s{};
  std::array<std::uint8_t, kMaxWheels> status{};
  bool operator==(const WheelSpeed&) const = default;
};

// Payload: open_mask u8, bit i = valve i+1 open. Host to board.
struct ValveCommand {
  std::uint8_t open_mask = 0;
  bool operator==(const ValveCommand&) const = default;
};

// Valve report status bits (ValveReport.status).
namespace valve_flag {
inline constexpr std::uint8_t kWatchdogClosed = 1u << 0;  // command timed out, all closed
inline constexpr std::uint8_t kInterlock = 1u << 1;       // an opposing pair was refused
inline constexpr std::uint8_t kFault = 1u << 2;           // a valve does not follow its command
}  // namespace valve_flag

// Payload: ack_seq u16, applied_mask u8 (valves actually open), status u8. Board to host.
struct ValveReport {
  std::uint16_t ack_seq = 0;
  std::uint8_t applied_mask = 0;
  std::uint8_t status = 0;
  bool operator==(const ValveReport&) const = default;
};

using Message = std::variant<Hello, Heartbeat, Arm, BoardStatus, WheelVoltage, WheelSpeed,
                             ValveCommand, ValveReport>;

struct Frame {
  std::uint8_t board_id = 0;
  std::uint16_t seq = 0;
  Message message;
  bool operator==(const Frame&) const = default;
};

[[nodiscard]] MessageType message_type(const Message& message) noexcept;
// Lower-case snake_case name ("wheel_voltage"), as the frame tool and logs spell it.
[[nodiscard]] std::string_view message_name(MessageType type) noexcept;
[[nodiscard]] std::string_view board_kind_name(BoardKind kind) noexcept;

// Largest packet (WheelSpeed with 4 wheels) and its wire size with stuffing and delimiters.
inline constexpr std::size_t kHeaderBytes = 5;
inline constexpr std::size_t kCrcBytes = 2;
inline constexpr std::size_t kMaxPayloadBytes = 2 + 1 + kMaxWheels * 5;
inline constexpr std::size_t kMaxPacketBytes = kHeaderBytes + kMaxPayloadBytes + kCrcBytes;
inline constexpr std::size_t kMaxWireBytes = kMaxPacketBytes + 1 + 2;

}  // namespace hilstation::protocol
