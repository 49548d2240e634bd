#pragma once
// The one skeleton every session and offline study runs through (design.md §3-§4): the RWA and
// SAFE sessions (HIL or simulate), the chapter 4 numerical study and the formation studies.
//
//   stop signals -> open() -> real-time set-up -> prepare() -> Scheduler: read -> update -> write
//   per cycle until a limit, a stop request or a phase ends it -> safe_stop()
//
// A session supplies its three phases (CyclePhases) and the hooks below; the runner owns the
// order, so that every session installs SIGINT/SIGTERM before it arms a board, runs its cycle on
// the same scheduler with the same per-phase timing, and makes its outputs safe on every path
// out of the loop. What the session writes afterwards (summary.json, plots) is its own; the
// common blocks are in daemon/results/summary_json.hpp.

#include <atomic>
#include <optional>
#include <string>

#include <spdlog/logger.h>

#include "daemon/core/realtime.hpp"
#include "daemon/core/scheduler.hpp"
#include "daemon/telemetry/events_log.hpp"
#include "drivers/latest_value.hpp"
#include "timing/clock.hpp"

namespace hilstation::daemon {

class SessionBody : public CyclePhases {
 public:
  // Opens what the session talks to (board port, camera, emulator process); may throw. The stop
  // signals are installed by then, so a Ctrl-C from here on ends in safe_stop().
  virtual void open() {}
  // Between open() and the first cycle (the wheels' spin-up, the camera's first pose). False:
  // the loop does not start; prepare_failure() says why (unless a signal stopped it).
  virtual bool prepare() { return true; }
  [[nodiscard]] virtual std::string prepare_failure() const { return "not_prepared"; }
  // Called once, before the first cycle: the session's time origin (the first cycle's wake time)
  // and the scheduler's live statistics, readable without blocking from the cycle.
  virtual void on_start(timing::TimePoint /*start*/,
                        const drivers::LatestValue<TimingSnapshot>& /*loop*/) {}
  // Why the cycles ended the loop: "completed" when nothing went wrong.
  [[nodiscard]] virtual std::string stop_reason() const { return "completed"; }
  // After the loop, on every path: every output safe (0 V, valves closed). True when the board
  // acknowledged it (an offline study has nothing to stop: true).
  virtual bool safe_stop(const std::string& /*reason*/) { return true; }
  // The progress line's text and session time from the newest record; false while there is none.
  virtual bool progress(std::string& /*text*/, double& /*t_s*/) { return false; }
};

struct SessionSetup {
  timing::Clock& clock;
  LoopTiming timing;
  bool stop_on_signals = true;  // SIGINT/SIGTERM end the loop (and then the safe stop)
  int realtime_priority = 0;    // > 0: try SCHED_FIFO, mlockall and the timer slack
  bool progress = false;        // the progress line on stderr
  EventsLog* events = nullptr;  // the real-time set-up is logged here, if given
  spdlog::logger* logger = nullptr;
};

struct SessionOutcome {
  TimingSnapshot loop;      // empty (no cycles) when prepare() failed
  std::string stop_reason;  // the body's, prepare_failure(), or "signal"
  bool acknowledged = true;  // the safe stop, by the board
  int signal = 0;            // SIGINT, SIGTERM or 0
  RealtimeSetup realtime;
};

// Runs `body` as the skeleton above says. Exceptions from open() and prepare() propagate (the
// body's destructor makes a board it armed safe).
SessionOutcome run_session(SessionBody& body, const SessionSetup& setup);

// 0 completed or stopped by the operator's console command, 128 + signal for "signal", 2 for
// every other stop reason (a fault).
int session_exit_code(const std::string& stop_reason, int signal_number) noexcept;

}  // namespace hilstation::daemon
