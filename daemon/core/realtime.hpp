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

#include <cstdint>
#include <optional>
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
  std::string sched_fifo_error{};  // empty when it succeeded
  bool memory_locked = false;
  std::string memory_lock_error{};  // empty when it succeeded or was not requested
  bool timer_slack_1ns = false;
  std::string timer_slack_error{};
  bool cpu_pinned = false;
  int cpu = -1;
  std::string cpu_pin_error{};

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

// What decides whether try_realtime succeeds for this process (`hilstation doctor` reports it
// next to the probe): without CAP_SYS_NICE, SCHED_FIFO is allowed up to RLIMIT_RTPRIO; without
// CAP_IPC_LOCK, mlockall only while the locked pages fit RLIMIT_MEMLOCK.
struct RealtimeLimits {
  // Soft limits; absent: unlimited.
  std::optional<std::uint64_t> rtprio{};       // RLIMIT_RTPRIO: highest SCHED_FIFO priority
  std::optional<std::uint64_t> memlock_bytes{};  // RLIMIT_MEMLOCK
  bool cap_sys_nice = false;                   // effective capabilities of this process
  bool cap_ipc_lock = false;
  bool root = false;                           // effective uid 0
};
[[nodiscard]] RealtimeLimits realtime_limits();

// try_realtime(options) on a short-lived thread, then the memory unlocked again: what a session
// would get, measured by trying, leaving this process as it was (the scheduling policy and the
// timer slack die with the thread; mlockall is process-wide, so munlockall undoes it, and with
// it any lock the process held before: call it where none matters, as the doctor does).
[[nodiscard]] RealtimeSetup probe_realtime(const RealtimeOptions& options);

}  // namespace hilstation::daemon
