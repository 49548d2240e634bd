#pragma once
// Time source injected into everything that waits or timestamps (design.md §4, style.md "No global
// state"). Production uses SteadyClock (CLOCK_MONOTONIC, absolute-deadline sleeps); tests and
// lock-step / offline runs use ManualClock, whose sleep_until() jumps to the deadline at once, so a
// simulation runs faster than real time through the same Scheduler. ScaledClock runs N times faster
// (or slower) than the monotonic clock, for emulator-backed tests.
//
// All times are nanoseconds on one monotonic axis. A TimePoint from one Clock instance means
// nothing to another.

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>

namespace hilstation::timing {

class Clock {
 public:
  using duration = std::chrono::nanoseconds;
  using rep = duration::rep;
  using period = duration::period;
  using time_point = std::chrono::time_point<Clock, std::chrono::nanoseconds>;

  Clock() = default;
  Clock(const Clock&) = delete;
  Clock& operator=(const Clock&) = delete;
  virtual ~Clock() = default;

  // Current time. Thread-safe, lock-free, allocation-free.
  [[nodiscard]] virtual time_point now() const noexcept = 0;

  // Blocks until now() >= deadline (returns at once if it already is). Absolute, never relative:
  // a loop that sleeps to `next += period` does not drift. Retries on EINTR, so a signal does not
  // cut the sleep short (callers check their stop flag after it returns).
  virtual void sleep_until(time_point deadline) noexcept = 0;

  // sleep_until for the control thread's hybrid wait (LoopTiming::spin_margin): a clock on real
  // time may sleep to `deadline - spin_margin` and spin on now() from there, so that the wake-up
  // latency of the sleep falls inside the margin instead of after the deadline. Only SteadyClock
  // spins: ManualClock time never passes by itself, and a ScaledClock runs tests and sessions
  // faster than real time, where a spin only takes a core from the emulator.
  virtual void wait_until(time_point deadline, duration /*spin_margin*/) noexcept {
    sleep_until(deadline);
  }

  // True when time passes on its own (SteadyClock, ScaledClock); false for ManualClock.
  [[nodiscard]] virtual bool is_wall_clock() const noexcept = 0;
};

using TimePoint = Clock::time_point;

// CLOCK_MONOTONIC; sleep_until() is clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME), EINTR-safe.
// Never system_clock: wall-clock steps (NTP, DST) must not move deadlines. wait_until() sleeps to
// the margin before the deadline, then spins with a CPU pause between reads of the clock.
class SteadyClock final : public Clock {
 public:
  [[nodiscard]] time_point now() const noexcept override;
  void sleep_until(time_point deadline) noexcept override;
  void wait_until(time_point deadline, duration spin_margin) noexcept override;
  [[nodiscard]] bool is_wall_clock() const noexcept override { return true; }
};

// Simulated time. now() returns the stored time; sleep_until() advances it to the deadline (never
// backwards) and returns immediately; advance() lets a test "spend" time inside a cycle.
// Thread-safe: now() may be read from other threads while one thread drives the clock.
class ManualClock final : public Clock {
 public:
  explicit ManualClock(time_point start = time_point{}) noexcept : now_ns_(ns(start)) {}

  [[nodiscard]] time_point now() const noexcept override {
    return time_point{duration{now_ns_.load(std::memory_order_acquire)}};
  }
  void sleep_until(time_point deadline) noexcept override { advance_to(deadline); }
  [[nodiscard]] bool is_wall_clock() const noexcept override { return false; }

  // Moves time forward by `d` (negative d is ignored: time never goes backwards).
  void advance(duration d) noexcept;
  // Moves time forward to `t` if t is later than now().
  void advance_to(time_point t) noexcept;

 private:
  static rep ns(time_point t) noexcept { return t.time_since_epoch().count(); }
  std::atomic<rep> now_ns_;
};

// Time that runs `scale` times as fast as CLOCK_MONOTONIC (scale 10 = ten simulated seconds per
// real second), starting at `start` when the clock is constructed. sleep_until() converts the
// simulated deadline to a real absolute deadline and uses clock_nanosleep(TIMER_ABSTIME).
class ScaledClock final : public Clock {
 public:
  // Precondition: scale > 0 (asserted).
  explicit ScaledClock(double scale, time_point start = time_point{}) noexcept;

  [[nodiscard]] time_point now() const noexcept override;
  void sleep_until(time_point deadline) noexcept override;
  [[nodiscard]] bool is_wall_clock() const noexcept override { return true; }
  [[nodiscard]] double scale() const noexcept { return scale_; }

 private:
  double scale_;
  rep real_origin_ns_;  // CLOCK_MONOTONIC at construction
  rep sim_origin_ns_;   // simulated time at construction
};

// Duration helpers at the edges (config values in seconds, reports); the hot path math stays in
// std::chrono. from_s / from_ms round to the nearest nanosecond.
[[nodiscard]] inline std::chrono::nanoseconds from_s(double s) noexcept {
  return std::chrono::nanoseconds(std::llround(s * 1e9));
}
[[nodiscard]] inline std::chrono::nanoseconds from_ms(double ms) noexcept {
  return std::chrono::nanoseconds(std::llround(ms * 1e6));
}
[[nodiscard]] constexpr double to_us(std::chrono::nanoseconds d) noexcept {
  return static_cast<double>(d.count()) / 1e3;
}
[[nodiscard]] constexpr double to_ms(std::chrono::nanoseconds d) noexcept {
  return static_cast<double>(d.count()) / 1e6;
}
[[nodiscard]] constexpr double to_s(std::chrono::nanoseconds d) noexcept {
  return static_cast<double>(d.count()) / 1e9;
}

}  // namespace hilstation::timing
