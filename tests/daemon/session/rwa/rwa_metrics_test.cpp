#include "daemon/session/rwa/rwa_metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include <nlohmann/json.hpp>

namespace hilstation::daemon {
namespace {

// Records at t = 0, dt, 2 dt, ... with all three Euler angles equal to angles[i].
std::vector<RwaTelemetry> with_angles(const std::vector<double>& angles, double dt_s = 0.5) {
  std::vector<RwaTelemetry> records;
  for (std::size_t i = 0; i < angles.size(); ++i) {
    RwaTelemetry r;
    r.t_s = static_cast<double>(i) * dt_s;
    r.euler321_deg = {angles[i], angles[i], angles[i]};
    records.push_back(r);
  }
  return records;
}

// 50 Hz records of a body torque: a smooth ramp to `peak_Nm` on every axis, plus a `chatter_Hz`
// sinusoid of amplitude `chatter_Nm` on every axis.
std::vector<RwaTelemetry> torque_run(double peak_Nm, double chatter_Nm, double chatter_Hz) {
  std::vector<RwaTelemetry> records;
  for (int i = 0; i <= 1000; ++i) {
    RwaTelemetry r;
    r.t_s = 0.02 * i;
    const double smooth = peak_Nm * std::min(1.0, r.t_s / 10.0);
    const double wobble = chatter_Nm * std::sin(2.0 * M_PI * chatter_Hz * r.t_s);
    r.torque_B_Nm = {smooth + wobble, smooth + wobble, smooth + wobble};
    records.push_back(r);
  }
  return records;
}

TEST(RwaMetrics, ChatterIsZeroForASmoothSlewAndTheSineRmsOverThePeakForALimitCycle) {
  EXPECT_LT(slew_chatter(torque_run(2e-3, 0.0, 0.0), std::nullopt).index, 0.01);
  // A 3.5 Hz cycle of half the peak: RMS A / sqrt(2) over a peak of about 2 mNm + A.
  const SlewChatter cycle = slew_chatter(torque_run(2e-3, 1e-3, 3.5), std::nullopt);
  EXPECT_NEAR(cycle.torque_rms_Nm, 1e-3 / std::sqrt(2.0), 0.05e-3);
  EXPECT_NEAR(cycle.index, 1e-3 / std::sqrt(2.0) / 3e-3, 0.02);
  // Below the 1 Hz cutoff a slow sway is not chatter.
  EXPECT_LT(slew_chatter(torque_run(2e-3, 1e-3, 0.1), std::nullopt).index, 0.02);
}

TEST(RwaMetrics, ChatterIndexLooksFromOneSecondToTheSettlingTime) {
  auto records = torque_run(2e-3, 0.0, 0.0);
  for (auto& r : records) {
    if (r.t_s > 12.0) r.torque_B_Nm[0] += 1e-3 * std::sin(2.0 * M_PI * 4.0 * r.t_s);  // after
  }
  EXPECT_LT(slew_chatter(records, 10.0).index, 0.01);    // settled at 10 s: the later wobble is not the slew
  EXPECT_GT(slew_chatter(records, std::nullopt).index, 0.05);  // never settled: the whole run counts
  EXPECT_TRUE(std::isnan(slew_chatter(torque_run(2e-3, 0.0, 0.0), 0.5).index));  // no window
  EXPECT_TRUE(std::isnan(slew_chatter({}, std::nullopt).index));
}

TEST(RwaMetrics, SettlingTimeIsTheFirstRecordAfterTheLastExcursion) {
  // Out of the band at t = 0, 0.5, 1.0 (0.6 > 0.5), in it from t = 1.5 except a bump at 2.5.
  auto records = with_angles({10.0, 3.0, 0.6, 0.4, 0.2, -0.7, 0.3, 0.1, 0.0});
  ASSERT_TRUE(attitude_settling_time_s(records).has_value());
  EXPECT_DOUBLE_EQ(*attitude_settling_time_s(records), 3.0);  // after the -0.7 at t = 2.5
  EXPECT_DOUBLE_EQ(*attitude_settling_time_s(records, 1.0), 1.0);
  EXPECT_DOUBLE_EQ(*attitude_settling_time_s(records, 20.0), 0.0);  // never left the band
}

TEST(RwaMetrics, SettlingTimeLooksAtEveryAxis) {
  auto records = with_angles({0.1, 0.1, 0.1, 0.1});
  records[2].euler321_deg[2] = 0.51;  // only z leaves the band
  EXPECT_DOUBLE_EQ(*attitude_settling_time_s(records), 1.5);
  records[3].euler321_deg[1] = -0.5;  // exactly on the band edge counts as inside
  EXPECT_DOUBLE_EQ(*attitude_settling_time_s(records), 1.5);
}

TEST(RwaMetrics, SettlingTimeIsAbsentIfTheRunEndsOutsideTheBandOrHasNoRecords) {
  EXPECT_FALSE(attitude_settling_time_s(with_angles({5.0, 0.1, 0.8})).has_value());
  EXPECT_FALSE(attitude_settling_time_s({}).has_value());
  auto records = with_angles({0.1, 0.1});
  records[1].euler321_deg[0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(attitude_settling_time_s(records).has_value());
}

TEST(RwaMetrics, TailWindowHoldsTheLastTailSeconds) {
  const auto records = with_angles(std::vector<double>(41, 0.0), 0.5);  // t = 0 .. 20
  const auto tail = tail_window(records, 10.0);
  ASSERT_EQ(tail.size(), 21U);  // t = 10.0 .. 20.0, both ends
  EXPECT_DOUBLE_EQ(tail.front().t_s, 10.0);
  EXPECT_EQ(tail_window(records, 100.0).size(), records.size());
}

TEST(RwaMetrics, MaxAndRmsOverTheTailIgnoreEarlierRecords) {
  // t = 0..4 (dt 1): large transients before the 2 s tail; tail = t 2, 3, 4.
  auto records = with_angles({50.0, -40.0, 0.3, -0.4, 0.0}, 1.0);
  records[4].euler321_deg = {0.0, 0.0, 1.2};
  EXPECT_DOUBLE_EQ(max_abs_euler_deg_tail(records, 2.0), 1.2);
  // Per axis: x, y: sqrt((0.09 + 0.16 + 0) / 3); z: sqrt((0.09 + 0.16 + 1.44) / 3).
  const auto per_axis = rms_euler_deg_tail_per_axis(records, 2.0);
  EXPECT_DOUBLE_EQ(per_axis[0], std::sqrt(0.25 / 3.0));
  EXPECT_DOUBLE_EQ(per_axis[1], std::sqrt(0.25 / 3.0));
  EXPECT_DOUBLE_EQ(per_axis[2], std::sqrt(1.69 / 3.0));
  EXPECT_NEAR(rms_euler_deg_tail(records, 2.0), std::sqrt((0.25 + 0.25 + 1.69) / 9.0), 1e-15);
  EXPECT_TRUE(std::isnan(max_abs_euler_deg_tail({}, 10.0)));
  EXPECT_TRUE(std::isnan(rms_euler_deg_tail({}, 10.0)));
}

TEST(RwaMetrics, WheelExtremaCoverOnlyTheConfiguredWheels) {
  std::vector<RwaTelemetry> records(2);
  records[0].wheel_count = 3;
  records[0].wheel_speed_rad_s = {10.0, -250.0, 3.0, 9999.0};  // wheel 4 is not fitted
  records[0].voltage_cmd_V = {1.0, -4.5, 2.0, 100.0};
  records[0].reaction_torque_Nm = {0.01, 0.0, -0.02, 5.0};
  records[1] = records[0];
  records[1].wheel_speed_rad_s[0] = 300.0;
  records[1].torque_B_Nm = {0.0, -0.03, 0.0};
  EXPECT_DOUBLE_EQ(max_abs_wheel_speed_rad_s(records), 300.0);
  const auto per_wheel = max_abs_wheel_speed_per_wheel_rad_s(records);
  EXPECT_DOUBLE_EQ(per_wheel[0], 300.0);
  EXPECT_DOUBLE_EQ(per_wheel[1], 250.0);
  EXPECT_DOUBLE_EQ(per_wheel[2], 3.0);
  EXPECT_DOUBLE_EQ(per_wheel[3], 0.0);
  EXPECT_DOUBLE_EQ(max_abs_voltage_V(records), 4.5);
  EXPECT_DOUBLE_EQ(max_abs_reaction_torque_Nm(records), 0.02);
  EXPECT_DOUBLE_EQ(max_abs_body_torque_Nm(records), 0.03);
}

TEST(RwaMetrics, TimeAtVoltageLimitWeightsEachRecordByItsStep) {
  // t = 0, 0.125, ..., 1.125; limited at records 2, 3, 4 and the last one (9), which counts the
  // step before it.
  auto records = with_angles(std::vector<double>(10, 0.0), 0.125);
  for (const int i : {2, 3, 4, 9}) {
    records[static_cast<std::size_t>(i)].status_flags = rwa_status::kVoltageLimited;
    records[static_cast<std::size_t>(i)].voltage_cmd_V[1] = -9.0;
  }
  records[3].status_flags |= rwa_status::kSpeedLimited;
  EXPECT_DOUBLE_EQ(time_at_voltage_limit_s(records), 4 * 0.125);
  EXPECT_DOUBLE_EQ(time_at_voltage_limit_s(records, 9.0), 4 * 0.125);
  EXPECT_DOUBLE_EQ(time_at_voltage_limit_s(records, 9.5), 0.0);
  EXPECT_DOUBLE_EQ(
      time_with_status_s(records, rwa_status::kVoltageLimited | rwa_status::kSpeedLimited), 0.125);
}

TEST(RwaMetrics, FaultOnsetIsTheFirstRecordWithTheBitSet) {
  auto records = with_angles(std::vector<double>(6, 0.0), 1.0);
  records[3].fault_flags = 0b10;
  records[4].fault_flags = 0b11;
  EXPECT_FALSE(fault_onset_s(records, 2).has_value());
  EXPECT_DOUBLE_EQ(*fault_onset_s(records, 1), 3.0);
  EXPECT_DOUBLE_EQ(*fault_onset_s(records, 0), 4.0);
}

TEST(RwaMetrics, RunMetricsCollectEverythingAndSerialiseNaNAsNull) {
  auto records = with_angles({8.0, 2.0, 0.2, 0.1, 0.0}, 1.0);
  records[2].fault_flags = 0b100;
  records[3].status_flags = rwa_status::kSafeStop;
  records[4].overruns = 7;
  records[4].link_rx_frames = 123;
  records[1].rho = 0.9;
  records[4].rho = 0.5;
  records[2].wake_latency_us = 42.0;
  const RwaRunMetrics m = compute_rwa_metrics(records, 0.5, 2.0);
  EXPECT_EQ(m.records, 5U);
  EXPECT_DOUBLE_EQ(*m.settling_time_s, 2.0);
  EXPECT_DOUBLE_EQ(m.max_abs_euler_tail_deg, 0.2);
  EXPECT_DOUBLE_EQ(m.final_rho, 0.5);
  EXPECT_DOUBLE_EQ(m.max_rho, 0.9);
  EXPECT_DOUBLE_EQ(*m.safe_stop_at_s, 3.0);
  ASSERT_EQ(m.fault_onsets_s.size(), 3U);
  EXPECT_FALSE(m.fault_onsets_s[0].has_value());
  EXPECT_DOUBLE_EQ(*m.fault_onsets_s[2], 2.0);
  EXPECT_EQ(m.overruns, 7U);
  EXPECT_EQ(m.link_rx_frames, 123U);
  EXPECT_DOUBLE_EQ(m.max_wake_latency_us, 42.0);

  const nlohmann::json j = m;
  EXPECT_DOUBLE_EQ(j.at("settling_time_s").get<double>(), 2.0);
  EXPECT_TRUE(j.at("fault_onsets_s")[0].is_null());
  EXPECT_EQ(j.at("wheel_count").get<int>(), 3);
  EXPECT_EQ(j.at("max_abs_wheel_speed_per_wheel_rad_s").size(), 3U);

  const nlohmann::json empty = compute_rwa_metrics({});
  EXPECT_TRUE(empty.at("settling_time_s").is_null());
  EXPECT_TRUE(empty.at("rms_euler_tail_deg").is_null());
  EXPECT_NO_THROW((void)empty.dump());
}

}  // namespace
}  // namespace hilstation::daemon
