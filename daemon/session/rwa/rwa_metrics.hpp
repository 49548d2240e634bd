#pragma once
// Figures of merit of an RWA session, computed from its telemetry records after the run (for
// summary.json and the console). Pure functions: no I/O, no clock.
//
// Records are taken in time order, one per control cycle. Statistics over a window weight every
// record equally (the loop runs at a fixed rate); durations weight each record by the time to
// the next one (the last record by the step before it). Euler angles are the 3-2-1 angles of the
// attitude error, in degrees, as recorded.

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "daemon/results/run_metrics.hpp"
#include "daemon/session/rwa/rwa_telemetry.hpp"

namespace hilstation::daemon {

// Earliest time after which every Euler angle stays within +-band_deg until the end of the run:
// the time of the first record after the last record with some |angle| > band_deg (or NaN), or the
// first record's time if none ever leaves the band. nullopt for no records or if the last record is
// outside the band (the run never settled).
[[nodiscard]] std::optional<double> attitude_settling_time_s(std::span<const RwaTelemetry> records,
                                                             double band_deg = 0.5);


// Largest |angle| over the three Euler angles and the last tail_s seconds. NaN for no records.
[[nodiscard]] double max_abs_euler_deg_tail(std::span<const RwaTelemetry> records,
                                            double tail_s = 10.0);
// Root mean square over the three Euler angles and the last tail_s seconds,
// sqrt(sum(angle^2) / (3 N)): the pointing accuracy reached. NaN for no records.
[[nodiscard]] double rms_euler_deg_tail(std::span<const RwaTelemetry> records,
                                        double tail_s = 10.0);
// The same per axis (x, y, z).
[[nodiscard]] std::array<double, 3> rms_euler_deg_tail_per_axis(
    std::span<const RwaTelemetry> records, double tail_s = 10.0);

// Largest |wheel speed| over every wheel and record; per wheel (entries >= wheel_count are 0).
[[nodiscard]] double max_abs_wheel_speed_rad_s(std::span<const RwaTelemetry> records);
[[nodiscard]] std::array<double, kMaxTelemetryWheels> max_abs_wheel_speed_per_wheel_rad_s(
    std::span<const RwaTelemetry> records);
// Largest |commanded voltage| over every wheel and record.
[[nodiscard]] double max_abs_voltage_V(std::span<const RwaTelemetry> records);
// Largest |reaction torque| over every wheel and record.
[[nodiscard]] double max_abs_reaction_torque_Nm(std::span<const RwaTelemetry> records);
// Largest |body torque| component.
[[nodiscard]] double max_abs_body_torque_Nm(std::span<const RwaTelemetry> records);

// Chatter index of the slew (docs/performance.md): the RMS, over the three axes and the records
// from kChatterFrom_s to the settling time (the end of the run if it never settled), of the body
// torque's part above kChatterCutoff_Hz, divided by the run's largest |torque component|. 0 is a
// smooth slew; a sinusoidal limit cycle as large as the torque itself on every axis gives 0.71.
// NaN with fewer than 3 records, no window or no torque. The RMS itself, in N m, is given too:
// a gentle slew has a small peak, so the same noise floor is a larger index.
inline constexpr double kChatterCutoff_Hz = 1.0;
inline constexpr double kChatterFrom_s = 1.0;
struct SlewChatter {
  double torque_rms_Nm = 0.0;  // RMS above the cutoff over the window
  double index = 0.0;          // torque_rms_Nm / the largest |torque component|
};
[[nodiscard]] SlewChatter slew_chatter(std::span<const RwaTelemetry> records,
                                       std::optional<double> settling_time_s);

// Time spent with all bits of `status_mask` set in status_flags.
[[nodiscard]] double time_with_status_s(std::span<const RwaTelemetry> records,
                                        std::uint32_t status_mask);
// Time with some wheel command clipped (rwa_status::kVoltageLimited).
[[nodiscard]] double time_at_voltage_limit_s(std::span<const RwaTelemetry> records);
// Time with some |commanded voltage| >= limit_V (when the status flag is not trusted or absent).
[[nodiscard]] double time_at_voltage_limit_s(std::span<const RwaTelemetry> records, double limit_V);

// First record time at which bit `fault_index` of fault_flags is set; nullopt if never.
[[nodiscard]] std::optional<double> fault_onset_s(std::span<const RwaTelemetry> records,
                                                  int fault_index);

// Everything above, for summary.json.
struct RwaRunMetrics {
  std::uint64_t records = 0;
  double t_first_s = 0.0;
  double t_last_s = 0.0;
  double band_deg = 0.5;
  double tail_s = 10.0;
  std::optional<double> settling_time_s;
  double max_abs_euler_tail_deg = 0.0;
  double rms_euler_tail_deg = 0.0;
  std::array<double, 3> rms_euler_tail_per_axis_deg{};
  std::array<double, 3> final_euler_deg{};
  double final_rho = 0.0;
  double max_rho = 0.0;
  double max_abs_wheel_speed_rad_s = 0.0;
  std::array<double, kMaxTelemetryWheels> max_abs_wheel_speed_per_wheel_rad_s{};
  double max_abs_voltage_V = 0.0;
  double max_abs_reaction_torque_Nm = 0.0;
  double max_abs_body_torque_Nm = 0.0;
  SlewChatter chatter;
  double time_at_voltage_limit_s = 0.0;
  double time_at_speed_limit_s = 0.0;
  double time_report_stale_s = 0.0;
  double time_uncontrollable_s = 0.0;
  std::optional<double> safe_stop_at_s;               // first record with rwa_status::kSafeStop
  std::vector<std::optional<double>> fault_onsets_s;  // per fault bit 0..31 up to the highest seen
  double max_wake_latency_us = 0.0;
  double max_exec_time_us = 0.0;
  std::uint64_t overruns = 0;        // last record's cumulative count
  std::uint64_t link_rx_frames = 0;  // last record's cumulative count
  int wheel_count = 0;

  friend bool operator==(const RwaRunMetrics&, const RwaRunMetrics&) = default;
};

[[nodiscard]] RwaRunMetrics compute_rwa_metrics(std::span<const RwaTelemetry> records,
                                                double band_deg = 0.5, double tail_s = 10.0);

// JSON object with the field names above (units in the names); NaN / absent values are null.
void to_json(nlohmann::json& j, const RwaRunMetrics& metrics);

}  // namespace hilstation::daemon
