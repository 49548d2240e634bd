// Tests for sim/valve_bank.hpp: opening and closing delays and the minimum on-time (spec G10).
#include "sim/valve_bank.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <vector>

namespace hilstation::sim {
namespace {

constexpr double kDt_s = 0.002;

// The open state of valve 0 at each step for a command that is on at the listed steps.
std::vector<bool> trace(ValveBank& bank, const std::vector<bool>& commanded) {
  std::vector<bool> open;
  for (bool on : commanded) {
    ValveMask mask;
    mask[0] = on;
    open.push_back(bank.step(mask, kDt_s)[0]);
  }
  return open;
}

std::vector<bool> pulse(int on_from, int on_to, int length) {
  std::vector<bool> v(static_cast<std::size_t>(length), false);
  for (int k = on_from; k < on_to; ++k) v[static_cast<std::size_t>(k)] = true;
  return v;
}

TEST(ValveBank, ZeroTimingPassesTheCommandThroughUnchanged) {
  ValveBank bank(ValveTiming{0.0, 0.0, 0.0});
  ValveMask command("10110010");
  EXPECT_EQ(bank.step(command, kDt_s), command);
  command = ValveMask("01001101");
  EXPECT_EQ(bank.step(command, kDt_s), command);
}

TEST(ValveBank, OpensAfterTheOpeningDelayAndClosesAfterTheClosingDelay) {
  ValveBank bank(ValveTiming{.open_delay_s = 0.010, .close_delay_s = 0.006, .min_on_time_s = 0.0});
  // Commanded on for steps 0..19 (40 ms): open from step 5 (10 ms), closed from step 23 (46 ms).
  const std::vector<bool> open = trace(bank, pulse(0, 20, 30));
  for (int k = 0; k < 30; ++k) EXPECT_EQ(open[static_cast<std::size_t>(k)], k >= 5 && k < 23) << k;
}

TEST(ValveBank, ShortPulseIsStretchedToTheMinimumOnTime) {
  ValveBank bank(
      ValveTiming{.open_delay_s = 0.004, .close_delay_s = 0.004, .min_on_time_s = 0.020});
  // 2 ms command: the coil stays on 20 ms (10 steps), the valve is open from 4 ms to 24 ms.
  const std::vector<bool> open = trace(bank, pulse(0, 1, 20));
  for (int k = 0; k < 20; ++k) EXPECT_EQ(open[static_cast<std::size_t>(k)], k >= 2 && k < 12) << k;
}

TEST(ValveBank, RecommandWhileClosingKeepsTheValveOpen) {
  ValveBank bank(ValveTiming{.open_delay_s = 0.004, .close_delay_s = 0.010, .min_on_time_s = 0.0});
  std::vector<bool> command = pulse(0, 10, 30);
  command[12] = command[13] = true;  // back on before the 10 ms closing delay ran out
  const std::vector<bool> open = trace(bank, command);
  for (int k = 2; k < 19; ++k) EXPECT_TRUE(open[static_cast<std::size_t>(k)]) << k;
  EXPECT_FALSE(open[19]);  // 10 ms after the coil dropped at step 14
}

TEST(ValveBank, ValvesAreIndependent) {
  ValveBank bank(ValveTiming{.open_delay_s = 0.004, .close_delay_s = 0.0, .min_on_time_s = 0.0});
  ValveMask a;
  a[2] = true;
  EXPECT_EQ(bank.step(a, kDt_s), ValveMask{});
  ValveMask b = a;
  b[5] = true;
  EXPECT_EQ(bank.step(b, kDt_s), ValveMask{});
  EXPECT_EQ(bank.step(b, kDt_s), a);  // valve 2 after 4 ms, valve 5 still opening
  EXPECT_EQ(bank.step(b, kDt_s), b);
  EXPECT_EQ(bank.coils_energised(), b);
  EXPECT_EQ(bank.valves_open(), b);
}

TEST(ValveBank, CheckTimingRejectsNegativeAndNonFiniteTimes) {
  EXPECT_EQ(check_timing(ValveTiming{}), ValveTimingStatus::Ok);
  EXPECT_EQ(check_timing(ValveTiming{-0.001, 0.0, 0.0}), ValveTimingStatus::NegativeOrNotFinite);
  EXPECT_EQ(check_timing(ValveTiming{0.0, std::numeric_limits<double>::infinity(), 0.0}),
            ValveTimingStatus::NegativeOrNotFinite);
}

}  // namespace
}  // namespace hilstation::sim
