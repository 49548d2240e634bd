#include "drivers/valve_board_client.hpp"

namespace hilstation::drivers {

ValveBoardClient::ValveBoardClient(FramedLink& link, timing::Clock& clock, std::uint8_t board_id,
                                   spdlog::logger& logger)
    : BoardClient(link, clock, board_id, protocol::BoardKind::ValveBoard,
                  static_cast<int>(protocol::kValveCount), "valves", logger) {}

ValveReportSample report_of(const protocol::ValveReport& report, std::int64_t t_rx_ns) noexcept {
  return ValveReportSample{.ack_seq = report.ack_seq,
                           .applied_mask = report.applied_mask,
                           .status = report.status,
                           .t_rx_ns = t_rx_ns};
}

SendStatus ValveBoardClient::command(Command open_mask) noexcept {
  if (!active()) return SendStatus::Error;
  return send_command(protocol::ValveCommand{.open_mask = open_mask});
}

SendStatus ValveBoardClient::send_safe_command() noexcept { return command(0); }

// The board took a close-all command and reports every valve closed (they close after their
// closing delay, so the first acknowledgements may still show some open).
bool ValveBoardClient::safe_acknowledged(std::uint16_t first_safe_seq) const noexcept {
  const auto report = reports_.try_get();
  return report && static_cast<std::int16_t>(report->value.ack_seq - first_safe_seq) >= 0 &&
         report->value.applied_mask == 0;
}

void ValveBoardClient::on_board_frame(const protocol::Frame& frame, std::int64_t t_rx_ns) {
  const auto* report = std::get_if<protocol::ValveReport>(&frame.message);
  if (report == nullptr) return;
  note_ack(report->ack_seq, t_rx_ns);
  reports_.set(report_of(*report, t_rx_ns));
}

}  // namespace hilstation::drivers
