#pragma once
// One link spec string selects the transport (ArduPilot SITL style):
//
//   serial:DEVICE:BAUD[:FLOW]   a real serial port through libserialport, 8N1
//                               e.g. serial:/dev/ttyUSB0:115200, serial:/dev/ttyACM0:57600:rtscts
//   pty:PATH[:BAUD[:FLOW]]      any tty path opened raw through termios (the emulator's pty;
//                               a pty ignores the baud rate), e.g. pty:/dev/pts/7
//   tcp:HOST:PORT               a remote emulator (TcpTransport)
//   loop:                       in-process loopback (tests; see LoopbackTransport::make_pair)
//
// FLOW is none | rtscts | xonxoff (default none). Parsing never throws; a bad spec yields a
// message that quotes the spec and says what is wrong.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>

#include "protocol/result.hpp"

namespace hilstation::drivers {

enum class FlowControl : std::uint8_t { None, RtsCts, XonXoff };

[[nodiscard]] std::string_view flow_control_name(FlowControl flow) noexcept;
// Accepts "none", "rtscts", "xonxoff" (case-sensitive, as written in config files).
[[nodiscard]] std::optional<FlowControl> parse_flow_control(std::string_view text) noexcept;

struct SerialLink {
  std::string device{};  // e.g. /dev/ttyUSB0
  std::uint32_t baud_rate_Bd = 115200;
  FlowControl flow_control = FlowControl::None;
  bool operator==(const SerialLink&) const = default;
};

struct PtyLink {
  std::string path{};                           // e.g. /dev/pts/7, or any other tty path
  std::optional<std::uint32_t> baud_rate_Bd{};  // applied when given; a pty ignores it
  FlowControl flow_control = FlowControl::None;
  bool operator==(const PtyLink&) const = default;
};

struct TcpLink {
  std::string host{};
  std::uint16_t port = 0;
  bool operator==(const TcpLink&) const = default;
};

struct LoopLink {
  bool operator==(const LoopLink&) const = default;
};

using LinkConfig = std::variant<SerialLink, PtyLink, TcpLink, LoopLink>;

[[nodiscard]] protocol::Result<LinkConfig, std::string> parse_link_spec(std::string_view spec);

// The canonical spec string (parse_link_spec(to_spec(c)) == c).
[[nodiscard]] std::string to_spec(const LinkConfig& config);

}  // namespace hilstation::drivers
