#include "daemon/session/rwa/rwa_telemetry.hpp"

#include "daemon/telemetry/telemetry_recorder_impl.hpp"

namespace hilstation::daemon {
namespace {

constexpr std::array<StatusName, 6> kStatusNames{{
    {rwa_status::kReportStale, "stale wheel report", EventLevel::Warn},
    {rwa_status::kWatchdogActive, "board watchdog zeroed the wheels", EventLevel::Warn},
    {rwa_status::kVoltageLimited, "voltage limit", EventLevel::Info},
    {rwa_status::kSpeedLimited, "wheel speed limit", EventLevel::Warn},
    {rwa_status::kUncontrollable, "healthy wheels span fewer than 3 axes", EventLevel::Error},
    {rwa_status::kSafeStop, "safe stop", EventLevel::Warn},
}};

}  // namespace

std::span<const StatusName> RwaTelemetryLayout::status_names() noexcept { return kStatusNames; }

std::string RwaTelemetryLayout::csv_header(int wheel_count) {
  std::string h = "t_s,q1,q2,q3,q4,euler_x_deg,euler_y_deg,euler_z_deg";
  for (const char* axis : {"x", "y", "z"}) {
    h += std::string(",omega_e_") + axis + "_rad_s";
  }
  for (const char* axis : {"x", "y", "z"}) {
    h += std::string(",sigma_") + axis + "_rad_s";
  }
  h += ",rho";
  for (const char* axis : {"x", "y", "z"}) {
    h += std::string(",torque_B_") + axis + "_Nm";
  }
  const auto per_wheel = [&](const char* prefix, const char* unit) {
    for (int i = 1; i <= wheel_count; ++i) {
      h += std::string(",") + prefix + "_" + std::to_string(i) + "_" + unit;
    }
  };
  per_wheel("voltage_cmd", "V");
  per_wheel("wheel_speed", "rad_s");
  per_wheel("reaction_torque", "Nm");
  h += ",fault_flags,status_flags,wake_latency_us,exec_time_us,overruns,link_rx_frames\n";
  return h;
}

void RwaTelemetryLayout::append_csv_row(std::string& out, const RwaTelemetry& r, int wheel_count) {
  const auto wheels = static_cast<std::size_t>(wheel_count);
  append_csv_double(out, r.t_s);
  append_csv_doubles(out, r.q_BL, 4);
  append_csv_doubles(out, r.euler321_deg, 3);
  append_csv_doubles(out, r.omega_e_B_rad_s, 3);
  append_csv_doubles(out, r.sigma_B_rad_s, 3);
  append_csv_doubles(out, {r.rho});
  append_csv_doubles(out, r.torque_B_Nm, 3);
  append_csv_doubles(out, r.voltage_cmd_V, wheels);
  append_csv_doubles(out, r.wheel_speed_rad_s, wheels);
  append_csv_doubles(out, r.reaction_torque_Nm, wheels);
  append_csv_ints(out, {r.fault_flags, r.status_flags});
  append_csv_doubles(out, {r.wake_latency_us, r.exec_time_us});
  append_csv_ints(out, {r.overruns, r.link_rx_frames});
  out += '\n';
}

template class TelemetryRecorder<RwaTelemetryLayout>;

}  // namespace hilstation::daemon
