#pragma once
// Host side of the reaction-wheel board protocol (docs/protocol.md), with the ros2_control
// hardware lifecycle. What each state means for the hardware:
//
//   Unconfigured  no communication.
//   Inactive      link up, hello exchanged, board disarmed: wheels held at 0 V by the board;
//                 speed reports may flow; this client sends no voltage frame.
//   Active        board armed; command_voltages() sends voltage frames.
//   Failed        the link died or the handshake was refused; nothing is sent.
//
// configure() opens the handshake, activate() arms, deactivate() commands 0 V until the board
// acknowledges it (or the timeout passes, and the board's own watchdog takes over), then
// disarms. Threads: lifecycle calls from the owning (session) thread; command_voltages() and
// latest_report() from the control thread, lock-free and allocation-free; frame handling on the
// I/O thread.

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include <spdlog/logger.h>

#include "drivers/framed_link.hpp"
#include "drivers/latest_value.hpp"
#include "protocol/messages.hpp"

namespace hilstation::drivers {

enum class BoardState : std::uint8_t { Unconfigured, Inactive, Active, Failed };

struct WheelReport {
  std::uint8_t wheel_count = 0;
  std::array<float, protocol::kMaxWheels> speed_rad_s{};
  std::array<std::uint8_t, protocol::kMaxWheels> status{};
  std::uint16_t ack_seq = 0;
  std::int64_t t_rx_ns = 0;  // CLOCK_MONOTONIC when the frame was decoded
};

struct BoardInfo {
  std::uint8_t channel_count = 0;
  std::array<std::uint8_t, 3> firmware_version{};
};

struct DeactivateResult {
  bool acknowledged = false;  // the board reported a speed frame answering the 0 V command
  std::chrono::milliseconds waited{0};
};

class WheelBoardClient {
 public:
  WheelBoardClient(FramedLink& link, std::uint8_t board_id, int wheel_count,
                   spdlog::logger& logger);
  WheelBoardClient(const WheelBoardClient&) = delete;
  WheelBoardClient& operator=(const WheelBoardClient&) = delete;

  // Starts the link and exchanges hello frames. Throws std::runtime_error naming the cause:
  // no answer, wrong board kind, wrong wheel count, other protocol version.
  BoardInfo configure(std::chrono::milliseconds timeout);
  // Arms the board and waits for a board_status that says so (re-sending the arm frame);
  // throws std::runtime_error if none comes within `timeout`.
  void activate(std::chrono::milliseconds timeout);
  DeactivateResult deactivate(std::chrono::milliseconds timeout);

  // Control thread. NaN or Inf entries are sent as 0 V and counted. Only in Active.
  SendStatus command_voltages(std::span<const double> voltage_V) noexcept;
  // Control thread: the newest speed report with its generation (fresh vs stale).
  [[nodiscard]] std::optional<Versioned<WheelReport>> latest_report() const noexcept {
    return reports_.try_get();
  }
  [[nodiscard]] std::optional<protocol::BoardStatus> latest_board_status() const noexcept;

  [[nodiscard]] BoardState state() const noexcept { return state_.load(); }
  [[nodiscard]] std::uint64_t non_finite_commands() const noexcept { return non_finite_.load(); }
  [[nodiscard]] std::uint16_t last_command_seq() const noexcept { return last_cmd_seq_.load(); }
  // Set by the I/O thread when the transport reports the device gone or a read error.
  [[nodiscard]] bool link_failed() const noexcept { return link_failed_.load(); }
  [[nodiscard]] std::string link_error() const;

 private:
  void on_frame(const protocol::Frame& frame);
  SendStatus send(protocol::Message message) noexcept;

  FramedLink& link_;
  std::uint8_t board_id_;
  int wheel_count_;
  spdlog::logger& logger_;
  std::atomic<BoardState> state_{BoardState::Unconfigured};
  std::atomic<std::uint16_t> next_seq_{0};
  std::atomic<std::uint16_t> last_cmd_seq_{0};
  std::atomic<std::uint64_t> non_finite_{0};
  std::atomic<bool> link_failed_{false};
  std::string link_error_;  // written once by the I/O thread before link_failed_ is set
  LatestValue<WheelReport> reports_;
  LatestValue<protocol::BoardStatus> board_status_;
  LatestValue<protocol::Hello> hello_;
  // Send time of each command by seq modulo the ring size, for the round-trip histogram.
  static constexpr std::size_t kRttSlots = 256;
  std::array<std::atomic<std::int64_t>, kRttSlots> sent_ns_{};
  std::array<std::atomic<std::uint16_t>, kRttSlots> sent_seq_{};
};

}  // namespace hilstation::drivers
