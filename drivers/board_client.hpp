#pragma once
// Host side of a board (docs/protocol.md) with the ros2_control hardware lifecycle, shared by
// the wheel board client (drivers/wheel_board_client.hpp) and the valve board client
// (drivers/valve_board_client.hpp). What each state means for the hardware:
//
//   Unconfigured  no communication.
//   Inactive      link up, hello exchanged, board disarmed: outputs held safe by the board
//                 (0 V, all valves closed); reports may flow; the client sends no command.
//   Active        board armed; the board's command function sends command frames.
//   Failed        the link died or the handshake was refused; nothing is sent.
//
// configure() opens the handshake (board kind and channel count checked), activate() arms,
// deactivate() sends the safe command until the board acknowledges it (or the timeout passes,
// and the board's own watchdog takes over), then disarms. Threads: lifecycle calls from the
// owning (session) thread; commands and reports from the control thread, lock-free and
// allocation-free; frame handling on the I/O thread. Time (report stamps, round trips, the
// lifecycle's timeouts and retries) comes from the injected timing::Clock, so a link test can run
// the lifecycle on a ManualClock.

#include <array>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include <spdlog/logger.h>

#include "drivers/framed_link.hpp"
#include "drivers/latest_value.hpp"
#include "protocol/messages.hpp"
#include "timing/clock.hpp"

namespace hilstation::drivers {

enum class BoardState : std::uint8_t { Unconfigured, Inactive, Active, Failed };

struct BoardInfo {
  std::uint8_t channel_count = 0;
  std::array<std::uint8_t, 3> firmware_version{};
};

struct DeactivateResult {
  bool acknowledged = false;  // the board reported that it applied the safe command
  std::chrono::milliseconds waited{0};
};

// The client installs its handlers on a FramedLink it does not own: the link's I/O must be
// stopped before the client is destroyed, or a frame in flight reaches a dead client.
class BoardClient {
 public:
  BoardClient(const BoardClient&) = delete;
  BoardClient& operator=(const BoardClient&) = delete;
  virtual ~BoardClient() = default;

  // Starts the link and exchanges hello frames. Throws std::runtime_error naming the cause:
  // no answer, wrong board kind, wrong channel count, other protocol version.
  BoardInfo configure(std::chrono::milliseconds timeout);
  // Arms the board and waits for a board_status that says so (re-sending the arm frame);
  // throws std::runtime_error if none comes within `timeout`.
  void activate(std::chrono::milliseconds timeout);
  // Sends the safe command every 20 ms until a report acknowledges it (or `timeout`), then
  // disarms.
  DeactivateResult deactivate(std::chrono::milliseconds timeout);

  [[nodiscard]] std::optional<protocol::BoardStatus> latest_board_status() const noexcept;
  [[nodiscard]] BoardState state() const noexcept { return state_.load(); }
  [[nodiscard]] std::uint16_t last_command_seq() const noexcept { return last_cmd_seq_.load(); }
  // Set by the I/O thread when the transport reports the device gone or a read error.
  [[nodiscard]] bool link_failed() const noexcept { return link_failed_.load(); }
  [[nodiscard]] std::string link_error() const;

 protected:
  // `kind` and `channel_count` are what the board's hello must say; `channel_noun` names the
  // channels in messages ("wheels", "valves").
  // `clock` must outlive the client.
  BoardClient(FramedLink& link, timing::Clock& clock, std::uint8_t board_id,
              protocol::BoardKind kind, int channel_count, const char* channel_noun,
              spdlog::logger& logger);

  [[nodiscard]] bool active() const noexcept {
    return state_.load(std::memory_order_relaxed) == BoardState::Active;
  }
  [[nodiscard]] int channel_count() const noexcept { return channel_count_; }
  [[nodiscard]] std::uint8_t board_id() const noexcept { return board_id_; }
  // A command frame: numbered, remembered for the round-trip time, sent. Control thread.
  SendStatus send_command(protocol::Message command) noexcept;
  // A report acknowledging `ack_seq` arrived at t_rx_ns: records the round-trip time once.
  void note_ack(std::uint16_t ack_seq, std::int64_t t_rx_ns) noexcept;

 private:
  // The safe command (0 V, all valves closed), and whether a report proves that the board
  // applied a command at or after `first_safe_seq` (sequence arithmetic modulo 2^16).
  virtual SendStatus send_safe_command() noexcept = 0;
  [[nodiscard]] virtual bool safe_acknowledged(std::uint16_t first_safe_seq) const noexcept = 0;
  // A frame from this board that is not a hello or board_status (I/O thread).
  virtual void on_board_frame(const protocol::Frame& frame, std::int64_t t_rx_ns) = 0;

  void on_frame(const protocol::Frame& frame);
  SendStatus send(protocol::Message message) noexcept;
  [[nodiscard]] std::string kind_name() const;
  void check_hello(const protocol::Hello& hello) const;
  [[nodiscard]] std::int64_t now_ns() const noexcept;
  // Sleeps `step` on the client's clock (a ManualClock jumps: the wait loops then run at once).
  void pause(std::chrono::milliseconds step) const noexcept;

  FramedLink& link_;
  timing::Clock& clock_;
  std::uint8_t board_id_;
  protocol::BoardKind kind_;
  int channel_count_;
  const char* channel_noun_;
  spdlog::logger& logger_;
  std::atomic<BoardState> state_{BoardState::Unconfigured};
  std::atomic<std::uint16_t> next_seq_{0};
  std::atomic<std::uint16_t> last_cmd_seq_{0};
  std::atomic<bool> link_failed_{false};
  std::string link_error_;  // written once by the I/O thread before link_failed_ is set
  LatestValue<protocol::BoardStatus> board_status_;
  LatestValue<protocol::Hello> hello_;
  // Send time of each command by seq modulo the ring size, for the round-trip histogram.
  static constexpr std::size_t kRttSlots = 256;
  std::array<std::atomic<std::int64_t>, kRttSlots> sent_ns_{};
  std::array<std::atomic<std::uint16_t>, kRttSlots> sent_seq_{};
};

}  // namespace hilstation::drivers
