#include "drivers/wheel_board_client.hpp"

namespace hilstation::drivers {

WheelBoardClient::WheelBoardClient(FramedLink& link, timing::Clock& clock, std::uint8_t board_id,
                                   int wheel_count, spdlog::logger& logger)
    : BoardClient(link, clock, board_id, protocol::BoardKind::WheelBoard, wheel_count, "wheels",
                  logger) {}

WheelReport report_of(const protocol::WheelSpeed& speed, std::int64_t t_rx_ns) noexcept {
  return WheelReport{.wheel_count = speed.wheel_count,
                     .speed_rad_s = speed.speed_rad_s,
                     .status = speed.status,
                     .ack_seq = speed.ack_seq,
                     .t_rx_ns = t_rx_ns};
}

SendStatus WheelBoardClient::command(const WheelCommand& command) noexcept {
  if (!active()) return SendStatus::Error;
  if (command.non_finite() > 0) {
    non_finite_.fetch_add(static_cast<std::uint64_t>(command.non_finite()),
                          std::memory_order_relaxed);
  }
  protocol::WheelVoltage message = command.message();
  message.wheel_count = static_cast<std::uint8_t>(channel_count());
  return send_command(message);
}

SendStatus WheelBoardClient::send_safe_command() noexcept {
  return command(WheelCommand::zero(channel_count()));
}

bool WheelBoardClient::safe_acknowledged(std::uint16_t first_safe_seq) const noexcept {
  const auto report = reports_.try_get();
  return report && static_cast<std::int16_t>(report->value.ack_seq - first_safe_seq) >= 0;
}

void WheelBoardClient::on_board_frame(const protocol::Frame& frame, std::int64_t t_rx_ns) {
  const auto* speed = std::get_if<protocol::WheelSpeed>(&frame.message);
  if (speed == nullptr) return;
  note_ack(speed->ack_seq, t_rx_ns);
  if (speed->wheel_count != channel_count()) return;
  reports_.set(report_of(*speed, t_rx_ns));
}

}  // namespace hilstation::drivers
