#pragma once
// What every emulated board does the same way (docs/emulator.md "Board rules"), shared by the
// wheel board (daemon/emulator/wheel_board_emulator.hpp) and the valve board
// (daemon/emulator/valve_board_emulator.hpp):
//   * id filter: frames for another board id are ignored; broadcast (255) is taken, and so is a
//     Hello addressed to 0 (the host's id: "who is there?");
//   * Hello and Heartbeat answers; Arm{true}/Arm{false}, each answered with a BoardStatus;
//   * the command watchdog (deadline, trip count, active flag): fed by Arm{true} and by every
//     command applied while armed, never by Heartbeat;
//   * talking: nothing is transmitted before a valid frame for this board arrived; then a
//     BoardStatus at status_rate_Hz and, with report_rate_Hz > 0, a report whenever none was
//     sent for 1/report_rate_Hz; board:silent suppresses every transmission;
//   * one tx sequence counter over all message types, the fault clock (session = first valid
//     command, start = power-on) and the decoder statistics.
//
// A board derives from BoardCore and supplies its physics (advance_to), its Hello, its own
// messages, its report and its fault flag. No I/O, no clock of its own: every call takes `now`.

#include <array>
#include <chrono>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "daemon/core/fault_spec.hpp"
#include "protocol/frame_decoder.hpp"
#include "protocol/messages.hpp"
#include "timing/clock.hpp"

namespace hilstation::daemon {

// What fault times (FaultSpec::start_s/end_s) count from.
enum class FaultClock {
  Session,  // the first valid command frame received (the daemon's session start)
  Start,    // the board's power-on (the emulator process start)
};

struct BoardStats {
  std::uint64_t frames_rx = 0;          // valid frames addressed to this board (or broadcast)
  std::uint64_t frames_ignored = 0;     // valid frames for another board id
  std::uint64_t frames_tx = 0;          // frames produced for transmission
  std::uint64_t frames_suppressed = 0;  // frames not sent because board:silent was active
  std::uint64_t commands_applied = 0;   // commands applied while armed
  std::uint64_t commands_disarmed = 0;  // commands received while disarmed (outputs held safe)
  std::uint64_t commands_refused = 0;   // commands the board cannot apply (not answered)
  std::uint64_t watchdog_trips = 0;
  protocol::DecoderStats decoder;  // receive() only
  bool operator==(const BoardStats&) const = default;
};

struct BoardCoreConfig {
  std::uint8_t board_id = 1;
  std::chrono::nanoseconds watchdog_timeout = std::chrono::milliseconds(250);
  double report_rate_Hz = 0.0;  // 0: answer commands only
  double status_rate_Hz = 1.0;  // 0: never
  std::vector<FaultSpec> faults;  // only board faults (board:silent) are used here
  FaultClock fault_clock = FaultClock::Session;
};

// The core's part of a board's config (WheelBoardConfig, ValveBoardConfig).
template <class BoardConfig>
[[nodiscard]] BoardCoreConfig core_config_of(const BoardConfig& c) {
  return BoardCoreConfig{.board_id = c.board_id,
                         .watchdog_timeout = c.watchdog_timeout,
                         .report_rate_Hz = c.report_rate_Hz,
                         .status_rate_Hz = c.status_rate_Hz,
                         .faults = c.faults,
                         .fault_clock = c.fault_clock};
}

// 1/rate_Hz rounded to whole nanoseconds (at least 1 ns); 0 for a rate <= 0.
[[nodiscard]] std::chrono::nanoseconds period_of(double rate_Hz) noexcept;

class BoardCore {
 public:
  BoardCore(const BoardCoreConfig& config, timing::TimePoint power_on);
  BoardCore(const BoardCore&) = delete;
  BoardCore& operator=(const BoardCore&) = delete;
  virtual ~BoardCore() = default;

  // Decodes wire bytes that arrived at `now`; each valid frame goes to on_frame(). Frames to
  // transmit are appended to `out`.
  void receive(std::span<const std::byte> bytes, timing::TimePoint now, std::vector<protocol::Frame>& out);
  // A frame that arrived whole at `now` (BoardRadio::Carriage::Frames): counted by the decoder
  // as receive() counts it, then handled as receive() handles it.
  void receive_whole(const protocol::Frame& frame, timing::TimePoint now, std::vector<protocol::Frame>& out);

  // One decoded frame that arrived at `now`.
  void on_frame(const protocol::Frame& frame, timing::TimePoint now, std::vector<protocol::Frame>& out);

  // Catches up physics, watchdog and periodic transmissions to `now`.
  void tick(timing::TimePoint now, std::vector<protocol::Frame>& out);

  // Earliest time tick() has something to do (watchdog expiry, periodic report or status), or
  // nullopt when only input can change anything.
  [[nodiscard]] std::optional<timing::TimePoint> next_deadline() const noexcept;

  // The host went away (pty hang-up): catch up to `now`, disarm (outputs safe), stop
  // transmitting until a frame arrives, and forget the session start (a new session's fault
  // times count from its own first command).
  void host_lost(timing::TimePoint now);

  // Time zero of the fault clock: power-on (FaultClock::Start) or the session start (nullopt
  // until the first valid command).
  [[nodiscard]] std::optional<timing::TimePoint> fault_origin() const noexcept;
  [[nodiscard]] std::optional<timing::TimePoint> session_start() const noexcept { return session_start_; }
  [[nodiscard]] bool armed() const noexcept { return armed_; }
  [[nodiscard]] bool watchdog_active() const noexcept { return watchdog_active_; }

 protected:
  // Outputs follow the host's command: armed and the watchdog not tripped.
  [[nodiscard]] bool following_commands() const noexcept { return armed_ && !watchdog_active_; }
  [[nodiscard]] timing::TimePoint power_on() const noexcept { return power_on_; }
  [[nodiscard]] std::uint16_t ack_seq() const noexcept { return ack_seq_; }
  // Seconds on the fault clock at t (nullopt before the session started).
  [[nodiscard]] std::optional<double> fault_time_s(timing::TimePoint t) const noexcept;
  // Trips the watchdog if its deadline is at or before t (call at every physics step).
  void check_watchdog(timing::TimePoint t) noexcept;
  // A valid command frame: starts the session clock, is acknowledged, and while armed feeds
  // the watchdog (counted applied); while disarmed it is counted and not applied. Returns
  // whether the board applies it.
  bool accept_command(const protocol::Frame& frame, timing::TimePoint now) noexcept;
  void count_refused() noexcept { ++stats_storage().commands_refused; }
  // Transmits unless board:silent; a report also restarts the periodic report timer.
  void send(protocol::Message message, timing::TimePoint now, std::vector<protocol::Frame>& out);
  void send_report_message(protocol::Message report, timing::TimePoint now,
                           std::vector<protocol::Frame>& out);

 private:
  // --- what a board supplies ---
  // Physics (and the watchdog through check_watchdog) caught up to `now`.
  virtual void advance_to(timing::TimePoint now) = 0;
  [[nodiscard]] virtual protocol::Hello hello() const noexcept = 0;
  // Arm or disarm, or the host lost: the stored command is forgotten.
  virtual void forget_command(timing::TimePoint now) = 0;
  // A message that is not Hello, Heartbeat or Arm.
  virtual void on_board_message(const protocol::Frame& frame, timing::TimePoint now,
                                std::vector<protocol::Frame>& out) = 0;
  // The board's report (WheelSpeed, ValveReport), sent through send_report_message().
  virtual void send_report(timing::TimePoint now, std::vector<protocol::Frame>& out) = 0;
  // A board-side fault is present (BoardStatus kFault).
  [[nodiscard]] virtual bool fault_present() const noexcept = 0;
  // The board's statistics, which start with the common ones.
  [[nodiscard]] virtual BoardStats& stats_storage() noexcept = 0;

  [[nodiscard]] bool accepts(const protocol::Frame& frame) const noexcept;
  [[nodiscard]] bool silent_at(timing::TimePoint t) const noexcept;
  void on_arm(bool armed, timing::TimePoint now);
  void send_board_status(timing::TimePoint now, std::vector<protocol::Frame>& out);

  BoardCoreConfig config_;
  timing::TimePoint power_on_;
  std::chrono::nanoseconds status_period_;
  std::chrono::nanoseconds report_period_;
  bool armed_ = false;
  bool watchdog_active_ = false;
  std::optional<timing::TimePoint> watchdog_deadline_;
  std::uint16_t ack_seq_ = 0;
  std::uint16_t tx_seq_ = 0;
  bool talking_ = false;  // a valid frame for this board has been received
  std::optional<timing::TimePoint> session_start_;
  std::optional<timing::TimePoint> next_status_;
  std::optional<timing::TimePoint> next_report_;
  protocol::FrameDecoder decoder_;
};

}  // namespace hilstation::daemon
