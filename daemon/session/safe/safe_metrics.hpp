#pragma once
// The numbers a SAFE session reports (summary.json "position", "valves", "vision"), from its
// telemetry records: pure functions, so that tests check them on constructed records.

#include <array>
#include <optional>
#include <span>

#include "daemon/session/safe/safe_telemetry.hpp"

namespace hilstation::daemon {

inline constexpr std::size_t kSafeValves = 8;

struct SafeRunMetrics {
  // Into (and staying in) a circle of band_m around the target; nullopt: never settled.
  std::optional<double> settling_time_s;
  double max_error_m_tail = 0.0;   // largest distance from the target over the tail window
  double rms_error_m_tail = 0.0;
  double final_error_m = 0.0;
  std::array<double, 2> max_abs_error_m_tail{};  // per table axis X, Y
  // Time each valve was open by the board's reports (each record's mask held for its period).
  std::array<double, kSafeValves> valve_open_time_s{};
  double valve_open_time_total_s = 0.0;
  // How hard the law works the solenoids, as a thruster engineer counts it (valve life is rated in
  // cycles): openings of each valve per second of the run, from the board's reports; total = sum.
  std::array<double, kSafeValves> valve_openings_per_s{};
  double valve_openings_per_s_total = 0.0;
  double time_safety_hold_s = 0.0;  // valves held closed by the session (stale pose, link)
  double pose_age_ms_p50 = 0.0;     // age of the pose the law used, over the cycles with a
  double pose_age_ms_p99 = 0.0;     //   fresh pose
  double pose_age_ms_max = 0.0;
};

// All zero for no records; cycles without a pose (NaN error) are left out of the error numbers
// (rms NaN if the whole tail had none). Errors are taken
// from the pose estimate (what the daemon knows); the emulator's truth is compared in tests.
[[nodiscard]] SafeRunMetrics compute_safe_metrics(std::span<const SafeTelemetry> records,
                                                  double band_m, double tail_s);

}  // namespace hilstation::daemon
