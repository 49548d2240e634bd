#pragma once
// Host side of the reaction-wheel board protocol (docs/protocol.md), with the lifecycle of
// drivers/board_client.hpp: in Active, command_voltages() sends voltage frames; deactivate()
// commands 0 V until a speed report acknowledges it, then disarms. Threads: lifecycle calls
// from the owning (session) thread; command_voltages() and latest_report() from the control
// thread, lock-free and allocation-free; frame handling on the I/O thread.

#include <array>
#include <atomic>
#include <cstdint>
#include <optional>
#include <span>

#include <spdlog/logger.h>

#include "drivers/board_client.hpp"
#include "drivers/framed_link.hpp"
#include "drivers/latest_value.hpp"
#include "protocol/messages.hpp"

namespace hilstation::drivers {

struct WheelReport {
  std::uint8_t wheel_count = 0;
  std::array<float, protocol::kMaxWheels> speed_rad_s{};
  std::array<std::uint8_t, protocol::kMaxWheels> status{};
  std::uint16_t ack_seq = 0;
  std::int64_t t_rx_ns = 0;  // CLOCK_MONOTONIC when the frame was decoded
};

class WheelBoardClient final : public BoardClient {
 public:
  WheelBoardClient(FramedLink& link, std::uint8_t board_id, int wheel_count,
                   spdlog::logger& logger);

  // Control thread. NaN or Inf entries are sent as 0 V and counted. Only in Active.
  SendStatus command_voltages(std::span<const double> voltage_V) noexcept;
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
