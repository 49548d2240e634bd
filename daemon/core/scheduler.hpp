#pragma once
// Fixed-rate cycle scheduler for the control thread (design.md §3-§4; the ros2_control loop shape,
// style.md §1, with F Prime's slip accounting, style.md §2).
//
// Every cycle has an absolute deadline `start + index * period`; the scheduler sleeps to it with
// the injected Clock (never a relative sleep after the work, which drifts: NASA 42, anchors §1.2),
// optionally as a hybrid wait (sleep to `spin_margin` before it, then spin: Clock::wait_until,
// which only SteadyClock spins), runs read -> update -> write, and measures:
//   * wake latency   = time the cycle started - its deadline (>= 0 on a real clock; 0 on a
//                      ManualClock, where sleep_until jumps to the deadline);
//   * execution time = time spent in read + update + write, and per phase (on the stopwatch);
//   * overruns       = cycles that ended after the next cycle's deadline (the loop fell behind);
//   * slips          = deadline slots dropped without running (OverrunPolicy::SkipMissed only);
//   * drift          = (last wake - start) - last index * period: how far the loop's time base
//                      has moved from the ideal schedule (stays at one wake latency here; a
//                      relative-sleep loop accumulates it).
// The same loop runs on SteadyClock (real time), ScaledClock (N x real time) and ManualClock
// (as fast as the CPU allows, deterministic): there is no separate simulation code path.
//
// Hot path: no allocation, no locks, no logging. The stop flag is a lock-free std::atomic<bool>,
// so request_stop() may be called from another thread or from a signal handler. Statistics come
// out as a TimingSnapshot (by value) at the end of run(), and optionally every N cycles through a
// LatestValue mailbox for the operator console / telemetry.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <optional>
#include <string_view>
#include <type_traits>
#include <utility>

#include "drivers/latest_value.hpp"
#include "timing/clock.hpp"
#include "timing/duration_histogram.hpp"

namespace hilstation::daemon {

enum class OverrunPolicy {
  // After an overrun, drop the deadlines that already passed and resume on the next slot that is
  // still ahead (ros2_control's default). Dropped slots are counted as slips; cycle indices and
  // the `period` handed to the callback account for them.
  SkipMissed,
  // Run every slot: late cycles execute back to back until the loop is on schedule again
  // (Orocos ORO_WAIT_ABS). Suited to lock-step simulation where every step must happen.
  CatchUp,
};

[[nodiscard]] std::string_view to_string(OverrunPolicy policy) noexcept;
// Inverse of to_string ("skip_missed", "catch_up"), for the session config reader.
[[nodiscard]] std::optional<OverrunPolicy> overrun_policy_from_string(
    std::string_view name) noexcept;

// Options of one loop (style.md: a small aggregate, designated initializers).
struct LoopTiming {
  std::chrono::nanoseconds period{std::chrono::milliseconds{10}};  // must be > 0
  OverrunPolicy overrun = OverrunPolicy::SkipMissed;
  std::uint64_t max_cycles = 0;              // stop after this many executed cycles; 0 = no limit
  std::chrono::nanoseconds max_duration{0};  // no cycle whose deadline is >= start + this; 0 = none
  std::uint64_t max_consecutive_overruns = 0;  // stop (TooManyOverruns) after this many; 0 = never
  std::uint64_t publish_every_cycles = 0;  // publish a live TimingSnapshot every N cycles; 0 = off
  // Hybrid wait: sleep to this before each deadline, then spin to it (Clock::wait_until); 0 = sleep
  // to the deadline. Must be below the period: on a SteadyClock it is CPU the thread burns.
  std::chrono::nanoseconds spin_margin{0};
  // With a separate stopwatch (a manual-clock run): time the phases of every Nth cycle only (the
  // first included). A steady-clock read costs 0.1-0.2 us in a VM (kvm-clock), four a cycle as
  // much as the whole write phase of `simulate`; the sample still says what a phase costs.
  std::uint64_t stopwatch_every_cycles = 1;

  friend bool operator==(const LoopTiming&, const LoopTiming&) = default;
};

enum class CycleResult {
  Ok,     // keep going
  Stop,   // finish cleanly after this cycle (e.g. scenario complete)
  Error,  // finish after this cycle and report StopReason::CycleError
};

enum class StopReason {
  NotStarted,
  Running,
  MaxCycles,
  MaxDuration,
  StopRequested,    // request_stop() or the external stop flag
  CycleStop,        // a phase returned CycleResult::Stop
  CycleError,       // a phase returned CycleResult::Error
  TooManyOverruns,  // max_consecutive_overruns reached
};

[[nodiscard]] std::string_view to_string(StopReason reason) noexcept;

// What one cycle is told about itself.
struct CycleTick {
  timing::TimePoint now;                    // clock time when the cycle woke
  timing::TimePoint deadline;               // start + index * period
  std::chrono::nanoseconds period;  // scheduled time since the previous executed cycle's deadline:
                                    // the nominal period, k * period after k - 1 slips, and the
                                    // nominal period on the first cycle. Use it as the step dt.
  std::uint64_t index = 0;          // deadline slot; skipped slots are not reused
};

// The three phases of a cycle (ros2_control read -> update -> write). Each is timed separately.
// A phase returning Stop or Error ends the cycle there (later phases do not run) and ends the run.
// Phases must not throw (they are called from noexcept code).
class CyclePhases {
 public:
  CyclePhases() = default;
  CyclePhases(const CyclePhases&) = delete;
  CyclePhases& operator=(const CyclePhases&) = delete;
  virtual ~CyclePhases() = default;

  virtual CycleResult read(const CycleTick& /*tick*/) noexcept { return CycleResult::Ok; }
  virtual CycleResult update(const CycleTick& tick) noexcept = 0;
  virtual CycleResult write(const CycleTick& /*tick*/) noexcept { return CycleResult::Ok; }
};

// Statistics of a run so far. Trivially copyable (fits a LatestValue).
struct TimingSnapshot {
  std::chrono::nanoseconds period{0};
  std::chrono::nanoseconds spin_margin{0};
  OverrunPolicy overrun_policy = OverrunPolicy::SkipMissed;
  StopReason stop_reason = StopReason::NotStarted;
  std::uint64_t cycles = 0;                    // executed cycles
  std::uint64_t overruns = 0;                  // cycles that ended after the next deadline
  std::uint64_t slips = 0;                     // deadline slots skipped (SkipMissed)
  std::uint64_t max_consecutive_overruns = 0;  // longest run of back-to-back overruns
  std::uint64_t last_index = 0;                // deadline slot of the last executed cycle
  timing::TimingSummary wake_latency;                  // us
  timing::TimingSummary execution;                     // us, read + update + write
  timing::TimingSummary read;                          // us
  timing::TimingSummary update;                        // us
  timing::TimingSummary write;                         // us
  double elapsed_s = 0.0;                      // last wake - start
  double drift_ms = 0.0;                       // elapsed - last_index * period
};

class Scheduler {
 public:
  // `clock` must outlive the scheduler. `external_stop`, if given, is polled like request_stop()
  // (e.g. a flag a SIGINT handler sets); it must outlive run(). `stopwatch`, if given, times the
  // phases and the execution instead of `clock` (a manual-clock run passes a SteadyClock, so that
  // its summary says what each phase costs the CPU; deadlines, wake latency and overruns stay on
  // `clock`). Preconditions: timing.period > 0, 0 <= timing.spin_margin < timing.period.
  Scheduler(timing::Clock& clock, LoopTiming timing,
            const std::atomic<bool>* external_stop = nullptr,
            const timing::Clock* stopwatch = nullptr) noexcept;
  Scheduler(const Scheduler&) = delete;
  Scheduler& operator=(const Scheduler&) = delete;

  // Runs the loop on the calling thread until a limit, a stop request or a phase ends it.
  // The first cycle's deadline is clock.now() at the call. Returns the final statistics.
  // A stop requested before run() is honoured (run() returns with zero cycles); call
  // clear_stop() to run the same scheduler again after a stop request.
  TimingSnapshot run(CyclePhases& phases) noexcept;

  // Single-callback form: `cycle(TimePoint now, std::chrono::nanoseconds period,
  // std::uint64_t cycle_index) -> CycleResult`, timed as the update phase. No allocation: the
  // callable is referenced, not stored.
  template <class F>
  requires std::is_invocable_r_v<CycleResult, F&, timing::TimePoint, std::chrono::nanoseconds,
                                 std::uint64_t>
      TimingSnapshot run(F&& cycle)
  noexcept {
    struct Adapter final : CyclePhases {
      explicit Adapter(F& f) : f_(f) {}
      CycleResult update(const CycleTick& tick) noexcept override {
        return f_(tick.now, tick.period, tick.index);
      }
      F& f_;
    } adapter{cycle};
    return run(static_cast<CyclePhases&>(adapter));
  }

  // Async-signal-safe (one lock-free atomic store). The loop stops before the next cycle runs:
  // at most the cycle in progress completes.
  void request_stop() noexcept { stop_.store(true, std::memory_order_relaxed); }
  [[nodiscard]] bool stop_requested() const noexcept;
  void clear_stop() noexcept { stop_.store(false, std::memory_order_relaxed); }

  // Live statistics, published every `publish_every_cycles` cycles (and once at the end of run()),
  // readable from any thread without blocking the loop.
  [[nodiscard]] const drivers::LatestValue<TimingSnapshot>& live() const noexcept { return live_; }

  [[nodiscard]] const LoopTiming& timing() const noexcept { return timing_; }

 private:
  [[nodiscard]] TimingSnapshot make_snapshot() const noexcept;
  std::pair<CycleResult, timing::TimePoint> run_phases(CyclePhases& phases,
                                                      const CycleTick& tick) noexcept;
  std::uint64_t slots_after(timing::TimePoint deadline, timing::TimePoint end) noexcept;
  [[nodiscard]] std::optional<StopReason> stop_after(CycleResult result) const noexcept;

  timing::Clock& clock_;
  const timing::Clock& stopwatch_;
  const LoopTiming timing_;
  const std::atomic<bool>* external_stop_;
  std::atomic<bool> stop_{false};
  static_assert(std::atomic<bool>::is_always_lock_free, "request_stop() must be signal-safe");

  // Run state (touched only by the thread inside run()).
  timing::TimePoint start_{};
  timing::TimePoint last_wake_{};
  StopReason stop_reason_ = StopReason::NotStarted;
  std::uint64_t cycles_ = 0;
  std::uint64_t overruns_ = 0;
  std::uint64_t slips_ = 0;
  std::uint64_t consecutive_overruns_ = 0;
  std::uint64_t max_consecutive_overruns_ = 0;
  std::uint64_t last_index_ = 0;
  timing::DurationHistogram wake_latency_;
  timing::DurationHistogram execution_;
  timing::DurationHistogram read_;
  timing::DurationHistogram update_;
  timing::DurationHistogram write_;

  drivers::LatestValue<TimingSnapshot> live_;
};

}  // namespace hilstation::daemon
