#include "daemon/session/safe/safe_metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace hilstation::daemon {
namespace {

// One record per 0.1 s, error (e, 0) at each step, valves_applied as given.
std::vector<SafeTelemetry> run(const std::vector<double>& errors, std::uint32_t valves = 0) {
  std::vector<SafeTelemetry> r(errors.size());
  for (std::size_t i = 0; i < r.size(); ++i) {
    r[i].t_s = 0.1 * static_cast<double>(i);
    r[i].error_I_m = {errors[i], 0.0};
    r[i].valves_applied = valves;
    r[i].pose_age_ms = static_cast<double>(i);
  }
  return r;
}

TEST(SafeMetrics, SettlingIsTheLastEntryIntoTheBandAndTheTailIsTheLastWindow) {
  // 0.10 m, 0.03, 0.01 (in), 0.05 (out again), then in from t = 0.4 s to the end at 1.0 s.
  const auto records = run({0.10, 0.03, 0.01, 0.05, 0.015, 0.01, 0.005, -0.004, 0.003, 0.002, 0.001});
  const SafeRunMetrics m = compute_safe_metrics(records, 0.02, 0.35);
  ASSERT_TRUE(m.settling_time_s.has_value());
  EXPECT_DOUBLE_EQ(*m.settling_time_s, 0.4);
  EXPECT_DOUBLE_EQ(m.max_error_m_tail, 0.004);  // t = 0.7 .. 1.0
  EXPECT_DOUBLE_EQ(m.final_error_m, 0.001);
  EXPECT_DOUBLE_EQ(m.max_abs_error_m_tail[1], 0.0);
}

TEST(SafeMetrics, NeverSettledWhenTheRunEndsOutsideTheBand) {
  EXPECT_FALSE(compute_safe_metrics(run({0.0, 0.0, 0.5}), 0.02, 1.0).settling_time_s.has_value());
  EXPECT_FALSE(compute_safe_metrics(run({0.0, NAN}), 0.02, 1.0).settling_time_s.has_value());
}

TEST(SafeMetrics, ValveOpenTimeHoldsEachReportForItsPeriod) {
  auto records = run(std::vector<double>(11, 0.0), 0b0000'0011);  // Lt and Lb for 1.1 s of rows
  records[5].valves_applied = 0b1000'0000;
  const SafeRunMetrics m = compute_safe_metrics(records, 0.02, 1.0);
  EXPECT_NEAR(m.valve_open_time_s[0], 1.0, 1e-12);   // 10 of 11 rows, 0.1 s each
  EXPECT_NEAR(m.valve_open_time_s[7], 0.1, 1e-12);
  EXPECT_NEAR(m.valve_open_time_total_s, 2.1, 1e-12);
}

TEST(SafeMetrics, ValveOpeningsAreCountedPerValvePerSecondOfTheRun) {
  auto records = run(std::vector<double>(11, 0.0), 0);  // 1.0 s of rows
  for (const std::size_t i : {2U, 3U, 6U, 9U}) records[i].valves_applied = 0b0000'0001;
  records[3].valves_applied |= 0b0100'0000;
  const SafeRunMetrics m = compute_safe_metrics(records, 0.02, 1.0);
  EXPECT_DOUBLE_EQ(m.valve_openings_per_s[0], 3.0);  // opened at rows 2, 6 and 9 (held at 3)
  EXPECT_DOUBLE_EQ(m.valve_openings_per_s[6], 1.0);
  EXPECT_DOUBLE_EQ(m.valve_openings_per_s_total, 4.0);
}

TEST(SafeMetrics, PoseAgePercentilesAreNearestRankOverCyclesWithAPose) {
  auto records = run(std::vector<double>(100, 0.0));  // ages 0 .. 99 ms
  records[0].pose_age_ms = NAN;                         // before the first pose: not counted
  const SafeRunMetrics m = compute_safe_metrics(records, 0.02, 1.0);
  EXPECT_DOUBLE_EQ(m.pose_age_ms_p50, 50.0);  // 99 values 1..99: rank 50
  EXPECT_DOUBLE_EQ(m.pose_age_ms_p99, 99.0);
  EXPECT_DOUBLE_EQ(m.pose_age_ms_max, 99.0);
}

}  // namespace
}  // namespace hilstation::daemon
