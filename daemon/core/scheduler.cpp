#include "daemon/core/scheduler.hpp"

#include <algorithm>
#include <cassert>

namespace hilstation::daemon {

std::string_view to_string(OverrunPolicy policy) noexcept {
  switch (policy) {
    case OverrunPolicy::SkipMissed:
      return "skip_missed";
    case OverrunPolicy::CatchUp:
      return "catch_up";
  }
  return "unknown";
}

std::optional<OverrunPolicy> overrun_policy_from_string(std::string_view name) noexcept {
  for (const auto policy : {OverrunPolicy::SkipMissed, OverrunPolicy::CatchUp}) {
    if (name == to_string(policy)) {
      return policy;
    }
  }
  return std::nullopt;
}

std::string_view to_string(StopReason reason) noexcept {
  switch (reason) {
    case StopReason::NotStarted:
      return "not_started";
    case StopReason::Running:
      return "running";
    case StopReason::MaxCycles:
      return "max_cycles";
    case StopReason::MaxDuration:
      return "max_duration";
    case StopReason::StopRequested:
      return "stop_requested";
    case StopReason::CycleStop:
      return "cycle_stop";
    case StopReason::CycleError:
      return "cycle_error";
    case StopReason::TooManyOverruns:
      return "too_many_overruns";
  }
  return "unknown";
}

Scheduler::Scheduler(timing::Clock& clock, LoopTiming timing,
                     const std::atomic<bool>* external_stop, const timing::Clock* stopwatch) noexcept
    : clock_(clock),
      stopwatch_(stopwatch != nullptr ? *stopwatch : clock),
      timing_(timing),
      external_stop_(external_stop) {
  assert(timing_.period.count() > 0 && "LoopTiming::period must be positive");
  assert(timing_.spin_margin.count() >= 0 && timing_.spin_margin < timing_.period &&
         "LoopTiming::spin_margin must be in [0, period)");
}

bool Scheduler::stop_requested() const noexcept {
  return stop_.load(std::memory_order_relaxed) ||
         (external_stop_ != nullptr && external_stop_->load(std::memory_order_relaxed));
}

TimingSnapshot Scheduler::make_snapshot() const noexcept {
  const auto elapsed = last_wake_ - start_;
  const auto nominal = timing_.period * static_cast<std::int64_t>(last_index_);
  return TimingSnapshot{
      .period = timing_.period,
      .spin_margin = timing_.spin_margin,
      .overrun_policy = timing_.overrun,
      .stop_reason = stop_reason_,
      .cycles = cycles_,
      .overruns = overruns_,
      .slips = slips_,
      .max_consecutive_overruns = max_consecutive_overruns_,
      .last_index = last_index_,
      .wake_latency = wake_latency_.summary(),
      .execution = execution_.summary(),
      .read = read_.summary(),
      .update = update_.summary(),
      .write = write_.summary(),
      .elapsed_s = cycles_ == 0 ? 0.0 : timing::to_s(elapsed),
      .drift_ms = cycles_ == 0 ? 0.0 : timing::to_ms(elapsed - nominal),
  };
}

// read -> update -> write on the stopwatch; a phase that does not return Ok ends the cycle (and
// the run). Returns the result and when the work finished on the scheduling clock.
std::pair<CycleResult, timing::TimePoint> Scheduler::run_phases(CyclePhases& phases,
                                                                const CycleTick& tick) noexcept {
  const bool one_clock = &stopwatch_ == &clock_;
  if (!one_clock && tick.index % std::max<std::uint64_t>(timing_.stopwatch_every_cycles, 1) != 0) {
    CycleResult result = phases.read(tick);
    if (result == CycleResult::Ok) result = phases.update(tick);
    if (result == CycleResult::Ok) result = phases.write(tick);
    return {result, clock_.now()};
  }
  const timing::TimePoint began = one_clock ? tick.now : stopwatch_.now();
  CycleResult result = phases.read(tick);
  const timing::TimePoint after_read = stopwatch_.now();
  read_.record(after_read - began);
  timing::TimePoint finished = after_read;
  if (result == CycleResult::Ok) {
    result = phases.update(tick);
    const timing::TimePoint after_update = stopwatch_.now();
    update_.record(after_update - after_read);
    finished = after_update;
    if (result == CycleResult::Ok) {
      result = phases.write(tick);
      const timing::TimePoint after_write = stopwatch_.now();
      write_.record(after_write - after_update);
      finished = after_write;
    }
  }
  execution_.record(finished - began);
  return {result, one_clock ? finished : clock_.now()};
}

// Slots to advance after a cycle that ended at `end`: 1 on time; after an overrun, under
// SkipMissed the first slot still ahead (the dropped ones counted as slips), under CatchUp 1.
std::uint64_t Scheduler::slots_after(timing::TimePoint deadline, timing::TimePoint end) noexcept {
  const std::chrono::nanoseconds period = timing_.period;
  if (end <= deadline + period) {
    consecutive_overruns_ = 0;
    return 1;
  }
  ++overruns_;
  ++consecutive_overruns_;
  max_consecutive_overruns_ = std::max(max_consecutive_overruns_, consecutive_overruns_);
  if (timing_.overrun != OverrunPolicy::SkipMissed) return 1;
  // First slot whose deadline is not already behind `end`: ceil((end - deadline) / period).
  const std::chrono::nanoseconds late = end - deadline;
  const auto advance = static_cast<std::uint64_t>((late + period - std::chrono::nanoseconds{1}) / period);
  slips_ += advance - 1;
  return advance;
}

std::optional<StopReason> Scheduler::stop_after(CycleResult result) const noexcept {
  if (result == CycleResult::Stop) return StopReason::CycleStop;
  if (result == CycleResult::Error) return StopReason::CycleError;
  if (timing_.max_cycles != 0 && cycles_ >= timing_.max_cycles) return StopReason::MaxCycles;
  if (timing_.max_consecutive_overruns != 0 &&
      consecutive_overruns_ >= timing_.max_consecutive_overruns) {
    return StopReason::TooManyOverruns;
  }
  return std::nullopt;
}

TimingSnapshot Scheduler::run(CyclePhases& phases) noexcept {
  cycles_ = overruns_ = slips_ = 0;
  consecutive_overruns_ = max_consecutive_overruns_ = last_index_ = 0;
  for (auto* stats : {&wake_latency_, &execution_, &read_, &update_, &write_}) stats->reset();
  stop_reason_ = StopReason::Running;

  start_ = clock_.now();
  last_wake_ = start_;
  timing::TimePoint deadline = start_;
  timing::TimePoint previous_deadline = start_ - timing_.period;  // first cycle: one period
  std::uint64_t index = 0;

  for (;;) {
    if (timing_.max_duration.count() > 0 && deadline - start_ >= timing_.max_duration) {
      stop_reason_ = StopReason::MaxDuration;
      break;
    }
    if (stop_requested()) {
      stop_reason_ = StopReason::StopRequested;
      break;
    }
    clock_.wait_until(deadline, timing_.spin_margin);
    if (stop_requested()) {  // requested while we slept: do not start another cycle
      stop_reason_ = StopReason::StopRequested;
      break;
    }

    const timing::TimePoint woke = clock_.now();
    const CycleTick tick{
        .now = woke, .deadline = deadline, .period = deadline - previous_deadline, .index = index};
    const auto [result, end] = run_phases(phases, tick);
    wake_latency_.record(woke - deadline);
    ++cycles_;
    last_index_ = index;
    last_wake_ = woke;
    previous_deadline = deadline;

    // The next deadline counts from this one (never from `end`: no drift).
    const std::uint64_t advance = slots_after(deadline, end);
    index += advance;
    deadline += timing_.period * static_cast<std::int64_t>(advance);

    if (timing_.publish_every_cycles != 0 && cycles_ % timing_.publish_every_cycles == 0) {
      live_.set(make_snapshot());
    }
    if (const auto stop = stop_after(result)) {
      stop_reason_ = *stop;
      break;
    }
  }

  const TimingSnapshot final_snapshot = make_snapshot();
  live_.set(final_snapshot);
  return final_snapshot;
}

}  // namespace hilstation::daemon
