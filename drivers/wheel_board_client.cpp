#include "drivers/wheel_board_client.hpp"

#include <cmath>

namespace hilstation::drivers {

WheelBoardClient::WheelBoardClient(FramedLink& link, std::uint8_t board_id, int wheel_count,
                                   spdlog::logger& logger)
    : BoardClient(link, board_id, protocol::BoardKind::WheelBoard, wheel_count, "wheels",
                  logger) {}

SendStatus WheelBoardClient::command_voltages(std::span<const double> voltage_V) noexcept {
  if (!active()) return SendStatus::Error;
  protocol::WheelVoltage command;
  command.wheel_count = static_cast<std::uint8_t>(channel_count());
  for (int i = 0; i < channel_count(); ++i) {
    const double v = i < static_cast<int>(voltage_V.size()) ? voltage_V[i] : 0.0;
    if (std::isfinite(v)) {
      command.voltage_V[i] = static_cast<float>(v);
    } else {
      non_finite_.fetch_add(1, std::memory_order_relaxed);
    }
  }
  return send_command(command);
}

SendStatus WheelBoardClient::send_safe_command() noexcept {
  const std::array<double, protocol::kMaxWheels> zero{};
  return command_voltages(zero);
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
  reports_.set(WheelReport{.wheel_count = speed->wheel_count,
                           .speed_rad_s = speed->speed_rad_s,
                           .status = speed->status,
                           .ack_seq = speed->ack_seq,
                           .t_rx_ns = t_rx_ns});
}

}  // namespace hilstation::drivers
