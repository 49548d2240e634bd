#pragma once
// Host side of the reaction-wheel board protocol (docs/protocol.md), with the lifecycle of
// drivers/board_client.hpp: in Active, command() sends voltage frames; deactivate()
// commands 0 V until a speed report acknowledges it, then disarms. Threads: lifecycle calls
// from the owning (session) thread; command() and latest_report() from the control
// thread, lock-free and allocation-free; frame handling on the I/O thread.

#include <array>
#include <atomic>
#include <cstdint>
#include <optional>

#include <spdlog/logger.h>

#include "drivers/board_client.hpp"
#include "drivers/framed_link.hpp"
#include "drivers/latest_value.hpp"
#include "drivers/wheel_command.hpp"
#include "protocol/messages.hpp"

namespace hilstation::drivers {

struct WheelReport {
  std::uint8_t wheel_count = 0;
  std::array<float, protocol::kMaxWheels> speed_rad_s{};
  std::array<std::uint8_t, protocol::kMaxWheels> status{};
  std::uint16_t ack_seq = 0;
  std::int64_t t_rx_ns = 0;  // the client's clock when the frame was decoded
};

// A decoded wheel_speed as the session reads it, stamped with its receive time.
[[nodiscard]] WheelReport report_of(const protocol::WheelSpeed& speed, std::int64_t t_rx_ns) noexcept;

class WheelBoardClient final : public BoardClient {
 public:
  using Command = WheelCommand;
  using Report = WheelReport;

  WheelBoardClient(FramedLink& link, timing::Clock& clock, std::uint8_t board_id, int wheel_count,
                   spdlog::logger& logger);

  // Control thread. Only in Active. The command was made safe by WheelCommand::make; its
  // replaced non-finite entries are counted here.
  SendStatus command(const WheelCommand& command) noexcept;
  // Control thread: the newest speed report with its generation (fresh vs stale).
  [[nodiscard]] std::optional<Versioned<WheelReport>> latest_report() const noexcept {
    return reports_.try_get();
  }
  [[nodiscard]] std::uint64_t non_finite_commands() const noexcept { return non_finite_.load(); }

 private:
  SendStatus send_safe_command() noexcept override;
  [[nodiscard]] bool safe_acknowledged(std::uint16_t first_safe_seq) const noexcept override;
  void on_board_frame(const protocol::Frame& frame, std::int64_t t_rx_ns) override;

  std::atomic<std::uint64_t> non_finite_{0};
  LatestValue<WheelReport> reports_;
};

}  // namespace hilstation::drivers
