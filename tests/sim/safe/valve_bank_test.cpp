// Tests for sim/safe/valve_bank.hpp: opening and closing delays and the minimum on-time (spec G10),
// and the opposing-side interlock (spec G11).
#include "sim/safe/valve_bank.hpp"

#include <gtest/gtest.h>

#include <cmath>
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

TEST(ValveBank, ZeroTimingPassesACommandWithoutOpposingSidesThroughUnchanged) {
  ValveBank bank(ValveTiming{0.0, 0.0, 0.0});
  ValveMask command("00110010");  // Lb, Bl, Br
  EXPECT_EQ(bank.step(command, kDt_s), command);
  command = ValveMask("11001100");  // Rt, Rb, Tl, Tr: both axes flip within one step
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

// Valves open or energised on both sides of an axis: the overlap the interlock forbids.
bool opposing_overlap(const ValveMask& active) {
  const auto both = [&](SafeSide a) {
    return (active & side_valves(a)).any() && (active & side_valves(opposing_side(a))).any();
  };
  return both(SafeSide::L) || both(SafeSide::B);
}

// First step (from 0) at which valve `valve` is open, for `first` held `flip_step` steps then
// `second`; -1 if it never opens within `steps`.
int first_open_step(const ValveTiming& timing, const ValveMask& first, const ValveMask& second,
                    int flip_step, int steps, SafeThruster valve) {
  ValveBank bank(timing);
  for (int k = 0; k < steps; ++k) {
    if (bank.step(k < flip_step ? first : second, kDt_s)[index(valve)]) return k;
  }
  return -1;
}

TEST(ValveBank, SidesPairTheFiringTableAcrossEachAxis) {
  EXPECT_EQ(side_valves(SafeSide::L), ValveMask("00000011"));  // Lt, Lb
  EXPECT_EQ(side_valves(SafeSide::R), ValveMask("00001100"));  // Rt, Rb
  EXPECT_EQ(side_valves(SafeSide::B), ValveMask("00110000"));  // Bl, Br
  EXPECT_EQ(side_valves(SafeSide::T), ValveMask("11000000"));  // Tl, Tr
  EXPECT_EQ(opposing_side(SafeSide::L), SafeSide::R);
  EXPECT_EQ(opposing_side(SafeSide::T), SafeSide::B);
  EXPECT_EQ(side_of(index(SafeThruster::Rb)), SafeSide::R);
  EXPECT_EQ(side_of(index(SafeThruster::Tl)), SafeSide::T);
}

TEST(ValveBank, NoFlipBetweenAnyTwoMasksEverOverlapsOpposingValves) {
  const ValveTiming timing{};  // 10 ms open, 10 ms close, 20 ms minimum on-time
  for (const int flip_step : {2, 9}) {  // still opening; open, at the end of the min-on
    for (unsigned a = 0; a < 256; ++a) {
      for (unsigned b = 0; b < 256; ++b) {
        ValveBank bank(timing);
        for (int k = 0; k < 22; ++k) {  // the new side is open by step 20 at the latest
          const ValveMask open = bank.step(ValveMask{k < flip_step ? a : b}, kDt_s);
          ASSERT_FALSE(opposing_overlap(open | bank.coils_energised()))
              << "masks " << a << " -> " << b << " flip " << flip_step << " step " << k;
        }
      }
    }
  }
}

TEST(ValveBank, FlipDelaysTheNewSideByRemainingMinOnPlusCloseDelay) {
  const ValveMask left = side_valves(SafeSide::L);
  const ValveMask right = side_valves(SafeSide::R);
  const ValveMask bottom = side_valves(SafeSide::B);  // another axis: no interlock
  for (const ValveTiming timing : {ValveTiming{0.010, 0.010, 0.020}, ValveTiming{0.004, 0.006, 0.030},
                                   ValveTiming{0.0, 0.0, 0.012}}) {
    for (const int flip_step : {1, 3, 6}) {
      const int free = first_open_step(timing, left, bottom, flip_step, 60, SafeThruster::Bl);
      const int flipped = first_open_step(timing, left, right, flip_step, 60, SafeThruster::Rt);
      const double remaining_min_on_s = timing.min_on_time_s - flip_step * kDt_s;
      const int expected_delay =
          static_cast<int>(std::lround((remaining_min_on_s + timing.close_delay_s) / kDt_s));
      EXPECT_EQ(free, flip_step + static_cast<int>(std::lround(timing.open_delay_s / kDt_s)));
      EXPECT_EQ(flipped - free, expected_delay) << "flip at step " << flip_step;
    }
  }
}

TEST(ValveBank, BothSidesCommandedFromRestOpenNeitherUntilOneIsDropped) {
  ValveBank bank(ValveTiming{.open_delay_s = 0.0, .close_delay_s = 0.0, .min_on_time_s = 0.0});
  const ValveMask both = side_valves(SafeSide::B) | side_valves(SafeSide::T);
  const ValveMask left = side_valves(SafeSide::L);
  EXPECT_EQ(bank.step(both | left, kDt_s), left);  // the other axis is not affected
  EXPECT_EQ(bank.coils_energised(), left);
  EXPECT_EQ(bank.step(side_valves(SafeSide::T), kDt_s), side_valves(SafeSide::T));
}

TEST(ValveBank, AnEnergisedSideBlocksTheOtherForAsLongAsItIsCommanded) {
  ValveBank bank(ValveTiming{.open_delay_s = 0.0, .close_delay_s = 0.0, .min_on_time_s = 0.0});
  const ValveMask left = side_valves(SafeSide::L);
  const ValveMask right = side_valves(SafeSide::R);
  EXPECT_EQ(bank.step(left, kDt_s), left);
  for (int k = 0; k < 10; ++k) EXPECT_EQ(bank.step(left | right, kDt_s), left) << k;
  EXPECT_EQ(bank.step(right, kDt_s), right);  // zero delays: released and taken in one step
}

}  // namespace
}  // namespace hilstation::sim
