#include "timing/clock.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <initializer_list>
#include <thread>

namespace hilstation::timing {
namespace {

using namespace std::chrono_literals;

TEST(ManualClock, StartsAtGivenTimeAndOnlyMovesForward) {
  ManualClock clock(TimePoint{5s});
  EXPECT_EQ(clock.now(), TimePoint{5s});
  clock.advance(250ms);
  EXPECT_EQ(clock.now(), TimePoint{5250ms});
  clock.advance(-1s);               // ignored
  clock.advance_to(TimePoint{1s});  // in the past: ignored
  EXPECT_EQ(clock.now(), TimePoint{5250ms});
  EXPECT_FALSE(clock.is_wall_clock());
}

TEST(ManualClock, SleepUntilJumpsToTheDeadlineAtOnce) {
  ManualClock clock;
  SteadyClock wall;
  const auto wall_start = wall.now();
  clock.sleep_until(TimePoint{3600s});  // an hour of simulated time
  EXPECT_EQ(clock.now(), TimePoint{3600s});
  EXPECT_LT(wall.now() - wall_start, 1s);  // generous: only proves it did not really sleep
  clock.sleep_until(TimePoint{10s});       // deadline already passed: no change
  EXPECT_EQ(clock.now(), TimePoint{3600s});
}

TEST(SteadyClock, IsMonotonicAndSleepUntilReachesTheDeadline) {
  SteadyClock clock;
  EXPECT_TRUE(clock.is_wall_clock());
  TimePoint previous = clock.now();
  for (int i = 0; i < 1000; ++i) {
    const TimePoint t = clock.now();
    ASSERT_GE(t, previous);
    previous = t;
  }
  const TimePoint deadline = clock.now() + 2ms;
  clock.sleep_until(deadline);
  EXPECT_GE(clock.now(), deadline);  // never early; how late is a benchmark question
  const TimePoint before = clock.now();
  clock.sleep_until(before - 1s);  // past deadline returns at once
  EXPECT_GE(clock.now(), before);
}

TEST(ScaledClock, RunsFasterThanRealTimeAndNeverWakesEarly) {
  ScaledClock clock(50.0, TimePoint{100s});
  EXPECT_DOUBLE_EQ(clock.scale(), 50.0);
  const TimePoint start = clock.now();
  EXPECT_GE(start, TimePoint{100s});
  const TimePoint deadline = start + 250ms;  // 5 ms of real time
  clock.sleep_until(deadline);
  EXPECT_GE(clock.now(), deadline);
}

// The hybrid wait sleeps to the margin and spins the rest: it may cost CPU, never an early wake.
TEST(SteadyClock, WaitUntilWithASpinMarginNeverReturnsBeforeTheDeadline) {
  SteadyClock clock;
  using Durations = std::initializer_list<Clock::duration>;
  for (const auto margin : Durations{0ns, 50us, 900us, 3ms}) {
    for (const auto ahead : Durations{-1ms, 0ns, 200us, 2ms}) {
      const TimePoint deadline = clock.now() + ahead;
      clock.wait_until(deadline, margin);
      EXPECT_GE(clock.now(), deadline)
          << "margin " << margin.count() << " ns, ahead " << ahead.count() << " ns";
    }
  }
}

// Simulated clocks take the margin as a plain sleep: a manual clock lands on the deadline itself
// (a wait that stopped at the margin would leave it short), a scaled one never wakes early.
TEST(ManualClock, WaitUntilIgnoresTheSpinMargin) {
  ManualClock clock(TimePoint{1s});
  clock.wait_until(TimePoint{2s}, 900us);
  EXPECT_EQ(clock.now(), TimePoint{2s});
}

TEST(ScaledClock, WaitUntilIgnoresTheSpinMargin) {
  ScaledClock clock(50.0);
  const TimePoint deadline = clock.now() + 250ms;
  clock.wait_until(deadline, 200ms);
  EXPECT_GE(clock.now(), deadline);
}

TEST(ClockHelpers, ConvertDurationsForReports) {
  EXPECT_DOUBLE_EQ(to_us(1500ns), 1.5);
  EXPECT_DOUBLE_EQ(to_ms(2500us), 2.5);
  EXPECT_DOUBLE_EQ(to_s(1500ms), 1.5);
}

}  // namespace
}  // namespace hilstation::timing
