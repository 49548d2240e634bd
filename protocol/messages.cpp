#include "protocol/messages.hpp"

namespace hilstation::protocol {

namespace {
template <class... Ts>
struct Overloaded : Ts... {
  using Ts::operator()...;
};
template <class... Ts>
Overloaded(Ts...) -> Overloaded<Ts...>;  // clang 14 lacks aggregate CTAD
}  // namespace

MessageType message_type(const Message& message) noexcept {
  return std::visit(
      Overloaded{
          [](const Hello&) { return MessageType::Hello; },
          [](const Heartbeat&) { return MessageType::Heartbeat; },
          [](const Arm&) { return MessageType::Arm; },
          [](const BoardStatus&) { return MessageType::BoardStatus; },
          [](const WheelVoltage&) { return MessageType::WheelVoltage; },
          [](const WheelSpeed&) { return MessageType::WheelSpeed; },
          [](const ValveCommand&) { return MessageType::ValveCommand; },
          [](const ValveReport&) { return MessageType::ValveReport; },
      },
      message);
}

std::string_view message_name(MessageType type) noexcept {
  switch (type) {
    case MessageType::Hello: return "hello";
    case MessageType::Heartbeat: return "heartbeat";
    case MessageType::Arm: return "arm";
    case MessageType::BoardStatus: return "board_status";
    case MessageType::WheelVoltage: return "wheel_voltage";
    case MessageType::WheelSpeed: return "wheel_speed";
    case MessageType::ValveCommand: return "valve_command";
    case MessageType::ValveReport: return "valve_report";
  }
  return "unknown";
}

std::string_view board_kind_name(BoardKind kind) noexcept {
  switch (kind) {
    case BoardKind::Host: return "host";
    case BoardKind::WheelBoard: return "wheel";
    case BoardKind::ValveBoard: return "valve";
  }
  return "unknown";
}

}  // namespace hilstation::protocol
