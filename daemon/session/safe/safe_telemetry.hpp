#pragma once
// One control cycle of a SAFE session (daemon/session/safe/safe_session.hpp), as the control thread hands it
// to the recorder thread: a trivially copyable aggregate. telemetry.csv columns are these fields
// in this order (docs/operator-guide.md, "SAFE sessions").

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <type_traits>

#include "daemon/session/live_session.hpp"
#include "daemon/telemetry/telemetry_csv.hpp"
#include "daemon/telemetry/telemetry_recorder.hpp"

namespace hilstation::daemon {

struct SafeTelemetry {
  double t_s = 0.0;                           // session time at the cycle's deadline
  std::array<double, 3> pose_estimate{};      // X_m, Y_m, theta_rad (pose tracker, table frame)
  std::array<double, 3> rate_estimate{};      // X_dot_m_s, Y_dot_m_s, theta_rate_rad_s
  std::array<double, 3> pose_measured{};      // newest tracked frame; NaN when it had no pose
  double pose_age_ms = 0.0;                   // newest valid pose: capture to this cycle
  double leds = 0.0;                          // LEDs matched in the newest frame
  std::array<double, 2> error_I_m{};          // X - X_d, Y - Y_d on the table
  std::array<double, 4> error_B{};            // x~, y~ [m], x~', y~' [m/s] (Eq. 3.64)
  std::array<double, 2> surface_m_s{};        // S_x (or S_xy), S_y (Eqs. 3.65, 3.70)
  std::array<double, 2> force_B_N{};          // f_x, f_y (Eqs. 3.66-3.67, 3.73)
  std::uint32_t valves_commanded = 0;         // mask sent, bit i = valve i+1 (after host faults)
  std::uint32_t valves_applied = 0;           // mask the board reports open
  std::uint32_t fault_flags = 0;              // bit i: the i-th host fault active
  std::uint32_t status_flags = 0;             // safe_status bits
  double wake_latency_us = 0.0;
  double exec_time_us = 0.0;
  std::uint64_t overruns = 0;
  std::uint64_t link_rx_frames = 0;
  std::uint64_t camera_frames = 0;            // frames tracked so far
  // For the console only (not in telemetry.csv):
  std::array<double, 2> target_m{};           // X_d, Y_d on the table
  std::uint64_t link_lost_frames = 0;
  std::uint64_t link_crc_errors = 0;
  double link_rtt_ms = 0.0;  // p50 so far
};
static_assert(std::is_trivially_copyable_v<SafeTelemetry>);

namespace safe_status {
inline constexpr std::uint32_t kPoseStale = 1u << 0;     // no valid pose recent enough to fire on
inline constexpr std::uint32_t kNoPose = 1u << 1;        // the newest frame gave no pose
inline constexpr std::uint32_t kCameraStalled = 1u << 2; // the capture thread sees no frames
inline constexpr std::uint32_t kReportStale = 1u << 3;   // no fresh valve report this cycle
inline constexpr std::uint32_t kWatchdogClosed = 1u << 4;  // the board's watchdog closed valves
inline constexpr std::uint32_t kInterlock = 1u << 5;     // the board refused an opposing pair
inline constexpr std::uint32_t kValveFault = 1u << 6;    // a valve does not follow its command
inline constexpr std::uint32_t kSafetyHold = 1u << 7;    // all valves held closed (pose or link)
inline constexpr std::uint32_t kSafeStop = 1u << 8;      // session is in its safe stop
}  // namespace safe_status

// SafeTelemetry for TelemetryRecorder (wheel_count is not used).
struct SafeTelemetryLayout {
  using Record = SafeTelemetry;
  static constexpr int kMaxChannels = 1;  // no per-channel columns
  static constexpr std::uint32_t kEpisodicStatus =
      safe_status::kPoseStale | safe_status::kNoPose | safe_status::kReportStale;
  static std::span<const StatusName> status_names() noexcept;
  static std::string csv_header(int wheel_count);
  static void append_csv_row(std::string& out, const SafeTelemetry& record, int wheel_count);
  // The console's points (docs/console.md).
  static std::vector<LiveChannel<SafeTelemetry>> live_channels(int wheel_count);
};

extern template class TelemetryRecorder<SafeTelemetryLayout>;  // in safe_telemetry.cpp
using SafeTelemetryRecorder = TelemetryRecorder<SafeTelemetryLayout>;

}  // namespace hilstation::daemon
