#pragma once
// Best-effort real-time setup for the control thread (design.md §4, style.md §1 ros2_control):
// SCHED_FIFO on the calling thread, mlockall(MCL_CURRENT | MCL_FUTURE), a 1 ns timer slack and,
// optionally, a CPU pin. Each step is attempted independently; what the OS refuses is reported
// with its errno text and never fails the program. The caller logs a warning for each refusal and
// copies summary() into the session summary (a laptop without an RT kernel still runs the loop).
//
// Call it on the control thread before the loop starts: SCHED_FIFO, the timer slack and the CPU
// pin apply to the calling thread only; mlockall applies to the whole process. Not for the hot
// path (it builds strings).

#include <string>

namespace hilstation::daemon {

struct RealtimeOptions {
  int priority = 80;            // SCHED_FIFO priority 1..99 (ros2_control's default is 50)
  bool lock_memory = true;      // mlockall(MCL_CURRENT | MCL_FUTURE)
  bool timer_slack_1ns = true;  // prctl(PR_SET_TIMERSLACK, 1): default slack is 50 us
  int cpu = -1;                 // pin the calling thread to this CPU; -1 = leave affinity alone
};

struct RealtimeSetup {
  bool sched_fifo = false;  // the calling thread now runs SCHED_FIFO at `priority`
  int priority = 0;
  std::string sched_fifo_error;  // empty when it succeeded
  bool memory_locked = false;
  std::string memory_lock_error;  // empty when it succeeded or was not requested
  bool timer_slack_1ns = false;
  std::string timer_slack_error;
  bool cpu_pinned = false;
  int cpu = -1;
  std::string cpu_pin_error;

  // True when every requested step succeeded.
  [[nodiscard]] bool fully_realtime() const noexcept;
  // One line for logs and the session summary, e.g.
  // "SCHED_FIFO 80: yes; mlockall: refused (Cannot allocate memory); timer slack 1 ns: yes".
  [[nodiscard]] std::string summary() const;

  bool requested_memory_lock = false;
  bool requested_timer_slack = false;
  bool requested_cpu_pin = false;
};

// Attempts the steps in `options` on the calling thread / process. Never throws for OS refusals.
[[nodiscard]] RealtimeSetup try_realtime(const RealtimeOptions& options);
// Shorthand: SCHED_FIFO at `priority`, mlockall, 1 ns timer slack, no CPU pin.
[[nodiscard]] RealtimeSetup try_realtime(int priority);

}  // namespace hilstation::daemon
