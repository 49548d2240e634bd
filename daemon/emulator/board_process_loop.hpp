#pragma once
// The process half of every `hilstation emulate <board>` (design.md §6-7, docs/emulator.md):
// the pty, the two radio directions (LinkImpairment), one ppoll loop that sleeps to the next
// event (a byte due in either direction, the board's next deadline, the end of --duration-s,
// host input or a signal), the host's hang-up and --stay. The board itself is an EmulatedBoard;
// the options every board shares are ProcessOptions (the command line that fills them is
// daemon/cli/emulate_process).

#include <signal.h>
#include <time.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <span>
#include <string>
#include <vector>

#include <spdlog/logger.h>

#include "daemon/core/fault_spec.hpp"
#include "daemon/emulator/board_core.hpp"  // FaultClock
#include "daemon/emulator/board_radio.hpp"
#include "daemon/emulator/pty_endpoint.hpp"
#include "daemon/emulator/radio_options.hpp"
#include "protocol/messages.hpp"
#include "timing/clock.hpp"

namespace hilstation::daemon {

// The options of the radio, the process and the board's watchdog, common to every board.
struct ProcessOptions {
  double baud_Bd = 57600.0;
  EmulatorOptions board;  // latency, jitter, loss, corrupt, watchdog, seed (+ the rwa tachometer)
  std::vector<std::string> faults;
  std::string fault_clock = "session";
  double time_scale = 1.0;
  double chunk_ms = 1.0;
  double duration_s = 0.0;
  // SCHED_FIFO priority of the loop's thread, below the daemon's 80: a board's microcontroller
  // never stalls, and an emulator that the kernel preempts under load delays commands and
  // reports by tens of ms (a 76 ms round trip on a loaded CI machine), which no real board does.
  // 0: normal scheduling. Refused (no rights): logged, the emulator runs on.
  int realtime_priority = 70;
  bool stay = false;
  std::string log_file;
  std::string log_level = "info";
};

[[nodiscard]] FaultClock fault_clock(const ProcessOptions& o);
[[nodiscard]] std::unique_ptr<timing::Clock> make_emulator_clock(double time_scale);

// What the process loop drives. The loop is single-threaded; a board shared with another thread
// locks inside these calls.
class EmulatedBoard {
 public:
  virtual ~EmulatedBoard() = default;
  virtual void receive(std::span<const std::byte> bytes, timing::TimePoint at,
                       std::vector<protocol::Frame>& out) = 0;
  virtual void tick(timing::TimePoint now, std::vector<protocol::Frame>& out) = 0;
  [[nodiscard]] virtual std::optional<timing::TimePoint> next_deadline() const = 0;
  [[nodiscard]] virtual std::optional<timing::TimePoint> fault_origin() const = 0;
  // The host closed the pty: the board's safe state. Returns what was done, for the log
  // ("0 V on every wheel, [..] rad/s").
  virtual std::string host_lost(timing::TimePoint now) = 0;
  // Logs what changed in the board since the last call (boards themselves do not log).
  virtual void log_events() = 0;
};

class BoardProcessLoop {
 public:
  // Creates the pty and the radio (BoardRadio) and blocks SIGINT
  // and SIGTERM outside ppoll, so that a signal arriving from now on ends run(). Throws
  // std::runtime_error if the pty cannot be created.
  BoardProcessLoop(const ProcessOptions& o, const std::vector<FaultSpec>& faults, timing::Clock& clock,
                   spdlog::logger& log);
  BoardProcessLoop(const BoardProcessLoop&) = delete;
  BoardProcessLoop& operator=(const BoardProcessLoop&) = delete;

  [[nodiscard]] const std::string& pty_path() const noexcept { return pty_.slave_path(); }

  // Runs until a signal, the end of --duration-s, or the host's hang-up without --stay; returns
  // the reason ("SIGINT", "SIGTERM", "duration reached", "host closed the pty"). The calling
  // thread gets SCHED_FIFO at ProcessOptions::realtime_priority first.
  std::string run(EmulatedBoard& board);

  // "host->board lost .. frames .. outage bytes .. corrupted, board->host ..., radio overflow
  // ../.. bytes, tx dropped .. bytes" for the exit summary.
  [[nodiscard]] std::string radio_summary() const;

 private:
  void install_signals();
  void write_to_host(const std::vector<TimedByte>& due);
  bool read_from_host();
  [[nodiscard]] std::optional<timing::TimePoint> next_wake(const EmulatedBoard& board,
                                                   timing::TimePoint woke) const;
  [[nodiscard]] timespec poll_timeout(timing::TimePoint wake) const;
  void serve(EmulatedBoard& board, timing::TimePoint now);

  const ProcessOptions& o_;
  timing::Clock& clock_;
  spdlog::logger& log_;
  PtyEndpoint pty_;
  BoardRadio radio_;
  std::optional<timing::TimePoint> end_;
  sigset_t poll_mask_{};
  std::vector<std::byte> tx_buffer_;
  std::uint64_t tx_dropped_ = 0;
};

}  // namespace hilstation::daemon
