#pragma once
// One control cycle of an RWA session, as the control thread hands it to the recorder thread
// (through a preallocated SpscQueue, so it is a trivially copyable aggregate of plain arrays).
// Columns of telemetry.csv are these fields in this order (docs/operator-guide.md).

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <type_traits>

#include "daemon/session/live_session.hpp"
#include "daemon/telemetry/telemetry_csv.hpp"
#include "daemon/telemetry/telemetry_recorder.hpp"

namespace hilstation::daemon {

inline constexpr int kMaxTelemetryWheels = 4;

struct RwaTelemetry {
  double t_s = 0.0;                                 // session time at the cycle's deadline
  std::array<double, 4> q_BL{0, 0, 0, 1};           // attitude, scalar last (Eq. 4.6)
  std::array<double, 3> euler321_deg{};             // about body x, y, z (3-2-1 sequence)
  std::array<double, 3> omega_e_B_rad_s{};          // rate error (Eq. 4.16)
  std::array<double, 3> sigma_B_rad_s{};            // sliding variable (Eq. 4.29)
  double rho = 0.0;                                 // adaptive gain (Eq. 4.40)
  std::array<double, 3> torque_B_Nm{};              // A tau_rw applied to the simulated body
  int wheel_count = 3;
  std::array<double, kMaxTelemetryWheels> voltage_cmd_V{};      // sent, after host faults
  std::array<double, kMaxTelemetryWheels> wheel_speed_rad_s{};  // measured (tachometer)
  std::array<double, kMaxTelemetryWheels> reaction_torque_Nm{}; // tau_rw from the speeds
  std::uint32_t fault_flags = 0;   // bit i: the i-th --fault spec active in this cycle
  std::uint32_t status_flags = 0;  // RwaStatusFlag bits
  double wake_latency_us = 0.0;    // this cycle's wake time minus its deadline
  double exec_time_us = 0.0;       // previous cycle's read + update + write
  std::uint64_t overruns = 0;      // cumulative
  std::uint64_t link_rx_frames = 0;  // cumulative
  // For the console only (not in telemetry.csv):
  std::array<double, 4> target_q_DL{0, 0, 0, 1};               // the reference the law tracks
  std::array<double, kMaxTelemetryWheels> offset_estimate_V{};  // WheelOffsetObserver
  std::uint64_t link_lost_frames = 0;
  std::uint64_t link_crc_errors = 0;
  double link_rtt_ms = 0.0;  // p50 so far
};
static_assert(std::is_trivially_copyable_v<RwaTelemetry>);

namespace rwa_status {
inline constexpr std::uint32_t kReportStale = 1u << 0;       // no fresh wheel report this cycle
inline constexpr std::uint32_t kWatchdogActive = 1u << 1;    // board says its watchdog zeroed us
inline constexpr std::uint32_t kVoltageLimited = 1u << 2;    // some wheel command was clipped
inline constexpr std::uint32_t kSpeedLimited = 1u << 3;      // some wheel at its speed limit
inline constexpr std::uint32_t kUncontrollable = 1u << 4;    // healthy wheels span < 3 axes
inline constexpr std::uint32_t kSafeStop = 1u << 5;          // session is in its safe stop
}  // namespace rwa_status

// RwaTelemetry for TelemetryRecorder. telemetry.csv columns (header row, units in the names),
// only wheel_count wheel columns:
//   t_s, q1..q4 (scalar last), euler_x_deg, euler_y_deg, euler_z_deg (3-2-1), omega_e_x_rad_s ..,
//   sigma_x_rad_s .., rho, torque_B_x_Nm .., voltage_cmd_<i>_V, wheel_speed_<i>_rad_s,
//   reaction_torque_<i>_Nm (i = 1..wheel_count), fault_flags, status_flags (decimal bit masks),
//   wake_latency_us, exec_time_us, overruns, link_rx_frames.
struct RwaTelemetryLayout {
  using Record = RwaTelemetry;
  static constexpr int kMaxChannels = kMaxTelemetryWheels;  // wheel columns
  // Status bits that may toggle every cycle: summarised as episodes instead of one line each.
  static constexpr std::uint32_t kEpisodicStatus =
      rwa_status::kReportStale | rwa_status::kVoltageLimited | rwa_status::kSpeedLimited;
  static std::span<const StatusName> status_names() noexcept;
  static std::string csv_header(int wheel_count);
  static void append_csv_row(std::string& out, const RwaTelemetry& record, int wheel_count);
  // The console's points (docs/console.md) for wheel_count wheels.
  static std::vector<LiveChannel<RwaTelemetry>> live_channels(int wheel_count);
};

extern template class TelemetryRecorder<RwaTelemetryLayout>;  // in rwa_telemetry.cpp
using RwaTelemetryRecorder = TelemetryRecorder<RwaTelemetryLayout>;

}  // namespace hilstation::daemon
