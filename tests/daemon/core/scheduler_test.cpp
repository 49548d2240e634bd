#include "daemon/core/scheduler.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <thread>
#include <utility>
#include <vector>

#include "timing/clock.hpp"

namespace hilstation::daemon {
namespace {

using namespace std::chrono_literals;

constexpr std::chrono::nanoseconds kPeriod = 10ms;

struct Seen {
  timing::TimePoint now;
  std::chrono::nanoseconds period;
  std::uint64_t index;
  friend bool operator==(const Seen&, const Seen&) = default;
};

TEST(Scheduler, ManualClockRunsExactlyNCyclesOnAbsoluteDeadlines) {
  timing::ManualClock clock(timing::TimePoint{1s});
  Scheduler scheduler(clock, LoopTiming{.period = kPeriod, .max_cycles = 100});
  std::vector<Seen> seen;
  seen.reserve(100);
  const auto stats =
      scheduler.run([&](timing::TimePoint now, std::chrono::nanoseconds period, std::uint64_t index) {
        seen.push_back({now, period, index});
        clock.advance(1ms);  // some work; must not shift later deadlines
        return CycleResult::Ok;
      });
  ASSERT_EQ(seen.size(), 100U);
  for (std::uint64_t k = 0; k < seen.size(); ++k) {
    EXPECT_EQ(seen[k].index, k);
    EXPECT_EQ(seen[k].now, timing::TimePoint{1s} + kPeriod * static_cast<std::int64_t>(k));
    EXPECT_EQ(seen[k].period, kPeriod);
  }
  EXPECT_EQ(stats.stop_reason, StopReason::MaxCycles);
  EXPECT_EQ(stats.cycles, 100U);
  EXPECT_EQ(stats.overruns, 0U);
  EXPECT_EQ(stats.slips, 0U);
  EXPECT_EQ(stats.last_index, 99U);
  EXPECT_DOUBLE_EQ(stats.drift_ms, 0.0);
  EXPECT_DOUBLE_EQ(stats.elapsed_s, 0.99);
  EXPECT_DOUBLE_EQ(stats.execution.max_us, 1000.0);
  EXPECT_DOUBLE_EQ(stats.execution.min_us, 1000.0);
}

TEST(Scheduler, WakeLatencyOnTheManualClockIsZero) {
  timing::ManualClock clock;
  Scheduler scheduler(clock, LoopTiming{.period = 1ms, .max_cycles = 500});
  const auto stats = scheduler.run(
      [](timing::TimePoint, std::chrono::nanoseconds, std::uint64_t) { return CycleResult::Ok; });
  EXPECT_EQ(stats.wake_latency.count, 500U);
  EXPECT_EQ(stats.wake_latency.p50_us, 0.0);
  EXPECT_EQ(stats.wake_latency.p99_us, 0.0);
  EXPECT_EQ(stats.wake_latency.max_us, 0.0);
  EXPECT_EQ(stats.execution.max_us, 0.0);
  EXPECT_EQ(stats.drift_ms, 0.0);
}

// A manual-clock run times its phases on a stopwatch (the session skeleton passes a SteadyClock):
// the phase times are the stopwatch's, the deadlines, the wake latency and the overruns the
// scheduling clock's, which the work does not move.
TEST(Scheduler, AStopwatchTimesThePhasesWhileDeadlinesStayOnTheClock) {
  struct Phases final : CyclePhases {
    explicit Phases(timing::ManualClock& watch) : watch_(watch) {}
    CycleResult read(const CycleTick&) noexcept override { return spend(100us); }
    CycleResult update(const CycleTick&) noexcept override { return spend(200us); }
    CycleResult write(const CycleTick&) noexcept override { return spend(300us); }
    CycleResult spend(std::chrono::nanoseconds d) noexcept {
      watch_.advance(d);
      return CycleResult::Ok;
    }
    timing::ManualClock& watch_;
  };
  timing::ManualClock clock;
  timing::ManualClock stopwatch;
  Scheduler scheduler(clock, LoopTiming{.period = 500us, .max_cycles = 10}, nullptr, &stopwatch);
  Phases phases(stopwatch);
  const auto stats = scheduler.run(phases);
  EXPECT_EQ(stats.cycles, 10U);
  EXPECT_DOUBLE_EQ(stats.read.max_us, 100.0);
  EXPECT_DOUBLE_EQ(stats.update.max_us, 200.0);
  EXPECT_DOUBLE_EQ(stats.write.p50_us, 300.0);
  EXPECT_DOUBLE_EQ(stats.execution.min_us, 600.0);
  EXPECT_EQ(stats.overruns, 0U);  // 600 us of work in a 500 us period, but on another clock
  EXPECT_EQ(stats.wake_latency.max_us, 0.0);
  EXPECT_EQ(clock.now(), timing::TimePoint{} + 500us * 9);
}

TEST(Scheduler, SkipsMissedCyclesAndCountsSlips) {
  timing::ManualClock clock;
  Scheduler scheduler(
      clock, LoopTiming{.period = kPeriod, .overrun = OverrunPolicy::SkipMissed, .max_cycles = 6});
  std::vector<Seen> seen;
  seen.reserve(8);
  const auto stats =
      scheduler.run([&](timing::TimePoint now, std::chrono::nanoseconds period, std::uint64_t index) {
        seen.push_back({now, period, index});
        if (index == 2) {
          clock.advance(kPeriod * 7 / 2);  // this cycle takes 3.5 periods
        }
        return CycleResult::Ok;
      });
  // Slot 2 ran from 20 ms to 55 ms, so slots 3, 4, 5 (30, 40, 50 ms) are dropped and the loop
  // resumes on slot 6 at 60 ms, on the original grid.
  ASSERT_EQ(seen.size(), 6U);
  const std::vector<std::uint64_t> expected_index{0, 1, 2, 6, 7, 8};
  for (std::size_t i = 0; i < seen.size(); ++i) {
    EXPECT_EQ(seen[i].index, expected_index[i]);
    EXPECT_EQ(seen[i].now, timing::TimePoint{} + kPeriod * static_cast<std::int64_t>(expected_index[i]));
  }
  EXPECT_EQ(seen[3].period, kPeriod * 4);  // the step after the gap covers the skipped time
  EXPECT_EQ(seen[4].period, kPeriod);
  EXPECT_EQ(stats.overruns, 1U);
  EXPECT_EQ(stats.slips, 3U);
  EXPECT_EQ(stats.max_consecutive_overruns, 1U);
  EXPECT_EQ(stats.cycles, 6U);
  EXPECT_EQ(stats.wake_latency.max_us, 0.0);  // resumed exactly on the grid
  EXPECT_DOUBLE_EQ(stats.execution.max_us, 35000.0);
  EXPECT_DOUBLE_EQ(stats.drift_ms, 0.0);
}

// simulate and the tests run on a manual clock: a spin margin there must change nothing (a wait
// that stopped at the margin would wake every cycle early; one that spun would never return).
TEST(Scheduler, ASpinMarginOnTheManualClockRunsExactlyAsWithout) {
  const auto run_with = [](std::chrono::nanoseconds margin) {
    timing::ManualClock clock;
    Scheduler scheduler(clock, LoopTiming{.period = 1ms, .max_cycles = 20, .spin_margin = margin});
    std::vector<Seen> seen;
    seen.reserve(20);
    const auto stats =
        scheduler.run([&](timing::TimePoint now, std::chrono::nanoseconds period, std::uint64_t index) {
          seen.push_back({now, period, index});
          clock.advance(index == 5 ? 2500us : 300us);  // one overrun, two slots skipped
          return CycleResult::Ok;
        });
    return std::pair{seen, stats};
  };
  const auto [plain_seen, plain] = run_with(0ns);
  const auto [hybrid_seen, hybrid] = run_with(900us);
  EXPECT_EQ(hybrid_seen, plain_seen);
  EXPECT_EQ(hybrid.cycles, plain.cycles);
  EXPECT_EQ(hybrid.overruns, 1U);
  EXPECT_EQ(hybrid.slips, plain.slips);
  EXPECT_EQ(hybrid.last_index, plain.last_index);
  EXPECT_EQ(hybrid.wake_latency, plain.wake_latency);
  EXPECT_EQ(hybrid.execution, plain.execution);
  EXPECT_EQ(hybrid.drift_ms, plain.drift_ms);
  EXPECT_EQ(hybrid.spin_margin, 900us);  // reported as configured
}

// On the steady clock the margin is spent spinning: a cycle may start on time, never before its
// deadline (the wake latency histogram clamps at 0, so the ticks are checked themselves).
TEST(Scheduler, HybridWaitOnTheSteadyClockNeverStartsACycleBeforeItsDeadline) {
  struct CountEarly final : CyclePhases {
    CycleResult update(const CycleTick& tick) noexcept override {
      if (tick.now < tick.deadline) ++early;
      return CycleResult::Ok;
    }
    int early = 0;
  } phases;
  timing::SteadyClock clock;
  Scheduler scheduler(clock,
                      LoopTiming{.period = 2ms, .max_duration = 40ms, .spin_margin = 1500us});
  const auto stats = scheduler.run(phases);
  EXPECT_GE(stats.cycles, 1U);
  EXPECT_EQ(phases.early, 0);
}

TEST(Scheduler, SkipMissedRunsASlotWhoseDeadlineIsExactlyNow) {
  timing::ManualClock clock;
  Scheduler scheduler(clock, LoopTiming{.period = kPeriod, .max_cycles = 3});
  std::vector<std::uint64_t> indices;
  scheduler.run([&](timing::TimePoint, std::chrono::nanoseconds, std::uint64_t index) {
    indices.push_back(index);
    if (index == 0) {
      clock.advance(kPeriod * 2);  // ends exactly on slot 2's deadline
    }
    return CycleResult::Ok;
  });
  EXPECT_EQ(indices, (std::vector<std::uint64_t>{0, 2, 3}));
}

TEST(Scheduler, CatchUpRunsMissedCyclesBackToBack) {
  timing::ManualClock clock;
  Scheduler scheduler(
      clock, LoopTiming{.period = kPeriod, .overrun = OverrunPolicy::CatchUp, .max_cycles = 6});
  std::vector<Seen> seen;
  seen.reserve(8);
  const auto stats =
      scheduler.run([&](timing::TimePoint now, std::chrono::nanoseconds period, std::uint64_t index) {
        seen.push_back({now, period, index});
        if (index == 0) {
          clock.advance(kPeriod * 7 / 2);  // 0 .. 35 ms
        }
        return CycleResult::Ok;
      });
  ASSERT_EQ(seen.size(), 6U);
  for (std::uint64_t k = 0; k < 6; ++k) {
    EXPECT_EQ(seen[k].index, k);  // no slot is skipped
    EXPECT_EQ(seen[k].period, kPeriod);
  }
  // Slots 1, 2, 3 run back to back at 35 ms; slot 4 is on time again at 40 ms.
  EXPECT_EQ(seen[1].now, timing::TimePoint{35ms});
  EXPECT_EQ(seen[2].now, timing::TimePoint{35ms});
  EXPECT_EQ(seen[3].now, timing::TimePoint{35ms});
  EXPECT_EQ(seen[4].now, timing::TimePoint{40ms});
  EXPECT_EQ(seen[5].now, timing::TimePoint{50ms});
  EXPECT_EQ(stats.slips, 0U);
  // Slots 0, 1 and 2 each ended after the next deadline; slot 3 ended (35 ms) before 40 ms.
  EXPECT_EQ(stats.overruns, 3U);
  EXPECT_EQ(stats.max_consecutive_overruns, 3U);
  EXPECT_DOUBLE_EQ(stats.wake_latency.max_us, 25000.0);  // slot 1 started 25 ms late
  EXPECT_DOUBLE_EQ(stats.drift_ms, 0.0);
}

TEST(Scheduler, StopFlagSetInsideACycleStopsBeforeTheNextOne) {
  timing::ManualClock clock;
  Scheduler scheduler(clock, LoopTiming{.period = kPeriod});  // no limits
  std::uint64_t runs = 0;
  const auto stats = scheduler.run([&](timing::TimePoint, std::chrono::nanoseconds, std::uint64_t index) {
    ++runs;
    if (index == 5) {
      scheduler.request_stop();
    }
    return CycleResult::Ok;
  });
  EXPECT_EQ(runs, 6U);
  EXPECT_EQ(stats.cycles, 6U);
  EXPECT_EQ(stats.stop_reason, StopReason::StopRequested);
  EXPECT_TRUE(scheduler.stop_requested());
}

TEST(Scheduler, StopRequestedBeforeRunRunsNothingUntilCleared) {
  timing::ManualClock clock;
  Scheduler scheduler(clock, LoopTiming{.period = kPeriod, .max_cycles = 3});
  scheduler.request_stop();
  const auto cycle = [](timing::TimePoint, std::chrono::nanoseconds, std::uint64_t) {
    return CycleResult::Ok;
  };
  EXPECT_EQ(scheduler.run(cycle).cycles, 0U);
  scheduler.clear_stop();
  const auto stats = scheduler.run(cycle);
  EXPECT_EQ(stats.cycles, 3U);
  EXPECT_EQ(stats.stop_reason, StopReason::MaxCycles);
}

std::atomic<bool> g_sigusr1_stop{false};
extern "C" void on_sigusr1(int) { g_sigusr1_stop.store(true, std::memory_order_relaxed); }

TEST(Scheduler, ExternalFlagSetBySignalHandlerStopsWithinOneCycle) {
  struct sigaction action {};
  action.sa_handler = on_sigusr1;
  struct sigaction previous {};
  ASSERT_EQ(sigaction(SIGUSR1, &action, &previous), 0);
  g_sigusr1_stop.store(false);

  timing::ManualClock clock;
  Scheduler scheduler(clock, LoopTiming{.period = kPeriod}, &g_sigusr1_stop);
  const auto stats = scheduler.run([&](timing::TimePoint, std::chrono::nanoseconds, std::uint64_t index) {
    if (index == 3) {
      std::raise(SIGUSR1);  // the handler runs synchronously on this thread
    }
    return CycleResult::Ok;
  });
  sigaction(SIGUSR1, &previous, nullptr);
  EXPECT_EQ(stats.cycles, 4U);
  EXPECT_EQ(stats.stop_reason, StopReason::StopRequested);
}

TEST(Scheduler, RealClockStopsWhenAnotherThreadRequestsIt) {
  // Real time: assert only on counts and invariants, never on latency (design.md §9).
  timing::SteadyClock clock;
  Scheduler scheduler(clock, LoopTiming{.period = 1ms, .max_duration = 30s});
  std::atomic<std::uint64_t> runs{0};
  std::thread stopper([&] {
    while (runs.load() < 5) {
      std::this_thread::sleep_for(1ms);
    }
    scheduler.request_stop();
  });
  const auto stats = scheduler.run([&](timing::TimePoint, std::chrono::nanoseconds, std::uint64_t) {
    runs.fetch_add(1);
    return CycleResult::Ok;
  });
  stopper.join();
  EXPECT_EQ(stats.stop_reason, StopReason::StopRequested);
  EXPECT_GE(stats.cycles, 5U);
  EXPECT_EQ(stats.cycles, runs.load());
  EXPECT_EQ(stats.wake_latency.count, stats.cycles);
  EXPECT_GE(stats.wake_latency.min_us, 0.0);                    // never woke before a deadline
  EXPECT_LE(stats.last_index + 1, stats.cycles + stats.slips);  // equal unless the last overran
}

TEST(Scheduler, RealClockRunsForMaxDurationOnTheGrid) {
  timing::SteadyClock clock;
  Scheduler scheduler(clock, LoopTiming{.period = 2ms, .max_duration = 40ms});
  timing::TimePoint first{};
  std::vector<std::int64_t> offsets_ns;
  offsets_ns.reserve(32);
  const auto stats =
      scheduler.run([&](timing::TimePoint now, std::chrono::nanoseconds, std::uint64_t index) {
        if (index == 0) {
          first = now;
        }
        offsets_ns.push_back((now - first).count());
        return CycleResult::Ok;
      });
  EXPECT_EQ(stats.stop_reason, StopReason::MaxDuration);
  // 20 slots fit in 40 ms; a busy machine may drop some (slips), never add any.
  EXPECT_GE(stats.cycles, 1U);
  EXPECT_LE(stats.cycles, 20U);
  EXPECT_LE(stats.last_index, 19U);
  EXPECT_GE(stats.cycles + stats.slips, 20U);
  for (std::size_t i = 1; i < offsets_ns.size(); ++i) {
    EXPECT_GT(offsets_ns[i], offsets_ns[i - 1]);
  }
}

TEST(Scheduler, ScaledClockRunsTheSameLoopFasterThanRealTime) {
  timing::ScaledClock clock(100.0);
  timing::SteadyClock wall;
  Scheduler scheduler(
      clock, LoopTiming{.period = 10ms, .overrun = OverrunPolicy::CatchUp, .max_cycles = 100});
  const auto wall_start = wall.now();
  const auto stats = scheduler.run(
      [](timing::TimePoint, std::chrono::nanoseconds, std::uint64_t) { return CycleResult::Ok; });
  EXPECT_EQ(stats.cycles, 100U);
  EXPECT_EQ(stats.slips, 0U);               // CatchUp never drops a step
  EXPECT_GE(stats.elapsed_s, 0.99);         // simulated seconds
  EXPECT_LT(wall.now() - wall_start, 60s);  // sanity only; 1 s of sim ~ 10 ms of wall time
}

class RecordingPhases final : public CyclePhases {
 public:
  explicit RecordingPhases(timing::ManualClock& clock) : clock_(clock) {}
  CycleResult read(const CycleTick&) noexcept override {
    order_.push_back('r');
    clock_.advance(100us);
    return CycleResult::Ok;
  }
  CycleResult update(const CycleTick& tick) noexcept override {
    order_.push_back('u');
    clock_.advance(300us);
    return tick.index == 2 ? CycleResult::Error : CycleResult::Ok;
  }
  CycleResult write(const CycleTick&) noexcept override {
    order_.push_back('w');
    clock_.advance(50us);
    return CycleResult::Ok;
  }
  std::string order_;

 private:
  timing::ManualClock& clock_;
};

TEST(Scheduler, PhasesRunInOrderAreTimedSeparatelyAndAnErrorEndsTheRun) {
  timing::ManualClock clock;
  Scheduler scheduler(clock, LoopTiming{.period = kPeriod});
  RecordingPhases phases(clock);
  phases.order_.reserve(16);
  const auto stats = scheduler.run(phases);
  EXPECT_EQ(phases.order_, "ruwruwru");  // cycle 2's update failed: no write
  EXPECT_EQ(stats.stop_reason, StopReason::CycleError);
  EXPECT_EQ(stats.cycles, 3U);
  EXPECT_DOUBLE_EQ(stats.read.max_us, 100.0);
  EXPECT_DOUBLE_EQ(stats.update.max_us, 300.0);
  EXPECT_DOUBLE_EQ(stats.write.max_us, 50.0);
  EXPECT_EQ(stats.write.count, 2U);
  EXPECT_DOUBLE_EQ(stats.execution.max_us, 450.0);
  EXPECT_DOUBLE_EQ(stats.execution.min_us, 400.0);
}

TEST(Scheduler, CycleStopEndsTheRunCleanly) {
  timing::ManualClock clock;
  Scheduler scheduler(clock, LoopTiming{.period = kPeriod, .max_cycles = 1000});
  const auto stats = scheduler.run([](timing::TimePoint, std::chrono::nanoseconds, std::uint64_t index) {
    return index == 9 ? CycleResult::Stop : CycleResult::Ok;
  });
  EXPECT_EQ(stats.cycles, 10U);
  EXPECT_EQ(stats.stop_reason, StopReason::CycleStop);
}

TEST(Scheduler, MaxDurationOnTheManualClockGivesExactlyDurationOverPeriodCycles) {
  timing::ManualClock clock;
  Scheduler scheduler(clock, LoopTiming{.period = 10ms, .max_duration = 60s});
  const auto stats = scheduler.run(
      [](timing::TimePoint, std::chrono::nanoseconds, std::uint64_t) { return CycleResult::Ok; });
  EXPECT_EQ(stats.cycles, 6000U);
  EXPECT_EQ(stats.stop_reason, StopReason::MaxDuration);
  EXPECT_EQ(clock.now(), timing::TimePoint{59990ms});  // simulated a minute without waiting for it
}

TEST(Scheduler, StopsAfterTooManyConsecutiveOverruns) {
  timing::ManualClock clock;
  Scheduler scheduler(clock, LoopTiming{.period = kPeriod, .max_consecutive_overruns = 3});
  const auto stats = scheduler.run([&](timing::TimePoint, std::chrono::nanoseconds, std::uint64_t) {
    clock.advance(kPeriod * 3 / 2);  // every cycle takes 1.5 periods
    return CycleResult::Ok;
  });
  EXPECT_EQ(stats.stop_reason, StopReason::TooManyOverruns);
  EXPECT_EQ(stats.cycles, 3U);
  EXPECT_EQ(stats.overruns, 3U);
  EXPECT_EQ(stats.slips, 3U);  // one slot dropped after each
}

TEST(Scheduler, PublishesLiveSnapshotsEveryNCyclesAndAtTheEnd) {
  timing::ManualClock clock;
  Scheduler scheduler(clock,
                      LoopTiming{.period = kPeriod, .max_cycles = 25, .publish_every_cycles = 10});
  EXPECT_FALSE(scheduler.live().try_get().has_value());
  std::vector<std::uint64_t> seen_cycles;
  seen_cycles.reserve(32);
  const auto stats = scheduler.run([&](timing::TimePoint, std::chrono::nanoseconds, std::uint64_t) {
    if (const auto live = scheduler.live().try_get()) {
      seen_cycles.push_back(live->value.cycles);
    }
    return CycleResult::Ok;
  });
  ASSERT_FALSE(seen_cycles.empty());
  EXPECT_EQ(seen_cycles.front(), 10U);
  EXPECT_EQ(seen_cycles.back(), 20U);
  const auto final_live = scheduler.live().try_get();
  ASSERT_TRUE(final_live.has_value());
  EXPECT_EQ(final_live->value.cycles, stats.cycles);
  EXPECT_EQ(final_live->value.stop_reason, StopReason::MaxCycles);
  EXPECT_EQ(final_live->generation, 3U);  // at 10, 20, and the final one
}

TEST(Scheduler, NamesPoliciesAndStopReasons) {
  EXPECT_EQ(to_string(OverrunPolicy::SkipMissed), "skip_missed");
  EXPECT_EQ(to_string(OverrunPolicy::CatchUp), "catch_up");
  EXPECT_EQ(to_string(StopReason::TooManyOverruns), "too_many_overruns");
  EXPECT_EQ(overrun_policy_from_string("catch_up"), OverrunPolicy::CatchUp);
  EXPECT_EQ(overrun_policy_from_string("skip_missed"), OverrunPolicy::SkipMissed);
  EXPECT_FALSE(overrun_policy_from_string("skip").has_value());
}

}  // namespace
}  // namespace hilstation::daemon
