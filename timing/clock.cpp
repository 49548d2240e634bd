#include "timing/clock.hpp"

#include <time.h>

#include <cassert>
#include <cerrno>
#include <cmath>

namespace hilstation::timing {
namespace {

constexpr Clock::rep kNsPerSecond = 1'000'000'000;

Clock::rep monotonic_now_ns() noexcept {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<Clock::rep>(ts.tv_sec) * kNsPerSecond + ts.tv_nsec;
}

// Sleeps until CLOCK_MONOTONIC reaches `deadline_ns`, absolute, retrying on EINTR.
void monotonic_sleep_until_ns(Clock::rep deadline_ns) noexcept {
  if (deadline_ns <= 0) {
    return;  // before boot: already passed
  }
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline_ns / kNsPerSecond);
  ts.tv_nsec = static_cast<long>(deadline_ns % kNsPerSecond);
  // clock_nanosleep returns the error number (it does not set errno). With TIMER_ABSTIME a retry
  // after EINTR sleeps to the same deadline, so signals cannot stretch or shorten the period.
  int rc = 0;
  do {
    rc = ::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
  } while (rc == EINTR);
}

// Tells the core it is in a spin loop (x86 PAUSE), so that the spin takes less power and less of
// the pipeline from a sibling hyperthread; elsewhere the spin only reads the clock.
void cpu_relax() noexcept {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

}  // namespace

Clock::time_point SteadyClock::now() const noexcept {
  return time_point{duration{monotonic_now_ns()}};
}

void SteadyClock::sleep_until(time_point deadline) noexcept {
  monotonic_sleep_until_ns(deadline.time_since_epoch().count());
}

void SteadyClock::wait_until(time_point deadline, duration spin_margin) noexcept {
  sleep_until(deadline - spin_margin);
  while (now() < deadline) cpu_relax();
}

void ManualClock::advance(duration d) noexcept {
  if (d.count() > 0) {
    now_ns_.fetch_add(d.count(), std::memory_order_acq_rel);
  }
}

void ManualClock::advance_to(time_point t) noexcept {
  const rep target = ns(t);
  rep current = now_ns_.load(std::memory_order_acquire);
  while (current < target &&
         !now_ns_.compare_exchange_weak(current, target, std::memory_order_acq_rel)) {
  }
}

ScaledClock::ScaledClock(double scale, time_point start) noexcept
    : scale_(scale),
      real_origin_ns_(monotonic_now_ns()),
      sim_origin_ns_(start.time_since_epoch().count()) {
  assert(scale > 0.0 && std::isfinite(scale));
}

Clock::time_point ScaledClock::now() const noexcept {
  const auto real_elapsed = static_cast<double>(monotonic_now_ns() - real_origin_ns_);
  const auto sim_elapsed = static_cast<rep>(std::llround(real_elapsed * scale_));
  return time_point{duration{sim_origin_ns_ + sim_elapsed}};
}

void ScaledClock::sleep_until(time_point deadline) noexcept {
  const auto sim_elapsed =
      static_cast<double>(deadline.time_since_epoch().count() - sim_origin_ns_);
  // Round the real deadline up so that now() >= deadline holds on return.
  const auto real_elapsed = static_cast<rep>(std::ceil(sim_elapsed / scale_));
  monotonic_sleep_until_ns(real_origin_ns_ + real_elapsed);
  // Rounding in now() can still leave it 1 ns short of the deadline at a high scale: spin it out.
  while (now() < deadline) {
    monotonic_sleep_until_ns(monotonic_now_ns() + 1);
  }
}

}  // namespace hilstation::timing
