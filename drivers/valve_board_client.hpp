#pragma once
// Host side of the SAFE valve board protocol (docs/protocol.md: valve_command, valve_report),
// with the lifecycle of drivers/board_client.hpp: configure() checks that the board is a valve
// board with eight valves, activate() arms it, command() sends the open mask in Active,
// deactivate() commands every valve closed until a report acknowledges that command with all
// valves closed (or the timeout passes, and the board's watchdog closes them), then disarms.
// Threads: lifecycle calls from the owning (session) thread; command() and
// latest_report() from the control thread, lock-free and allocation-free; frame handling on
// the I/O thread.

#include <cstdint>
#include <optional>

#include <spdlog/logger.h>

#include "drivers/board_client.hpp"
#include "drivers/framed_link.hpp"
#include "drivers/latest_value.hpp"
#include "protocol/messages.hpp"

namespace hilstation::drivers {

struct ValveReportSample {
  std::uint16_t ack_seq = 0;      // seq of the last valve_command the board took
  std::uint8_t applied_mask = 0;  // valves actually open, bit i = valve i+1
  std::uint8_t status = 0;        // protocol::valve_flag bits
  std::int64_t t_rx_ns = 0;       // the client's clock when the frame was decoded
};

// A decoded valve_report as the session reads it, stamped with its receive time.
[[nodiscard]] ValveReportSample report_of(const protocol::ValveReport& report,
                                          std::int64_t t_rx_ns) noexcept;

class ValveBoardClient final : public BoardClient {
 public:
  using Command = std::uint8_t;  // the open mask: bit i opens valve i+1
  using Report = ValveReportSample;

  ValveBoardClient(FramedLink& link, timing::Clock& clock, std::uint8_t board_id,
                   spdlog::logger& logger);

  // Control thread: bit i of open_mask opens valve i+1. Only in Active (Error otherwise).
  SendStatus command(Command open_mask) noexcept;
  // Control thread: the newest valve report with its generation (fresh vs stale).
  [[nodiscard]] std::optional<Versioned<ValveReportSample>> latest_report() const noexcept {
    return reports_.try_get();
  }

 private:
  SendStatus send_safe_command() noexcept override;
  [[nodiscard]] bool safe_acknowledged(std::uint16_t first_safe_seq) const noexcept override;
  void on_board_frame(const protocol::Frame& frame, std::int64_t t_rx_ns) override;

  LatestValue<ValveReportSample> reports_;
};

}  // namespace hilstation::drivers
