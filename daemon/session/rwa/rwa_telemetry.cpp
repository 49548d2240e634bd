#include "daemon/session/rwa/rwa_telemetry.hpp"

#include "daemon/session/live_points.hpp"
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

std::vector<LiveChannel<RwaTelemetry>> RwaTelemetryLayout::live_channels(int wheel_count) {
  using R = const RwaTelemetry&;
  std::vector<LiveChannel<RwaTelemetry>> c;
  const auto vector3 = [&](const std::string& key, const std::string& name, const std::string& unit,
                           auto field) {
    for (int k = 0; k < 3; ++k) {
      const std::string axis(1, "xyz"[k]);
      c.push_back(live_channel<RwaTelemetry>("attitude." + key + "_" + axis + "_" + unit,
                                             name + " " + axis,
                                             unit == "Nm" ? "N m" : unit == "rad_s" ? "rad/s" : unit,
                                             [k, field](R r) { return (r.*field)[k]; }));
    }
  };
  vector3("euler", "Euler angle (3-2-1)", "deg", &RwaTelemetry::euler321_deg);
  for (int k = 0; k < 4; ++k) {
    const std::string n = std::to_string(k + 1);
    c.push_back(live_channel<RwaTelemetry>("attitude.q" + n, "Attitude quaternion q" + n, "",
                                           [k](R r) { return r.q_BL[k]; }));
  }
  for (int k = 0; k < 4; ++k) {
    const std::string n = std::to_string(k + 1);
    c.push_back(live_channel<RwaTelemetry>("attitude.target_q" + n, "Reference quaternion q" + n,
                                           "", [k](R r) { return r.target_q_DL[k]; }));
  }
  vector3("rate_error", "Rate error", "rad_s", &RwaTelemetry::omega_e_B_rad_s);
  vector3("sigma", "Sliding variable", "rad_s", &RwaTelemetry::sigma_B_rad_s);
  c.push_back(live_channel<RwaTelemetry>("attitude.rho", "Adaptive gain rho", "",
                                         [](R r) { return r.rho; }));
  vector3("torque", "Body torque", "Nm", &RwaTelemetry::torque_B_Nm);
  for (int i = 0; i < wheel_count; ++i) {
    const std::string w = "wheel" + std::to_string(i + 1);
    const std::string name = "Wheel " + std::to_string(i + 1) + " ";
    c.push_back(live_channel<RwaTelemetry>(w + ".speed_rad_s", name + "speed", "rad/s",
                                           [i](R r) { return r.wheel_speed_rad_s[i]; }));
    c.push_back(live_channel<RwaTelemetry>(w + ".voltage_V", name + "voltage sent", "V",
                                           [i](R r) { return r.voltage_cmd_V[i]; }));
    c.push_back(live_channel<RwaTelemetry>(w + ".torque_Nm", name + "reaction torque", "N m",
                                           [i](R r) { return r.reaction_torque_Nm[i]; }));
    c.push_back(live_channel<RwaTelemetry>(w + ".offset_V", name + "voltage offset estimate", "V",
                                           [i](R r) { return r.offset_estimate_V[i]; }));
  }
  c.push_back(live_channel<RwaTelemetry>("wheels.status", "Status bits", "",
                                         [](R r) { return static_cast<double>(r.status_flags); },
                                         "integer"));
  append_link_and_loop_channels(c);
  return c;
}

template class TelemetryRecorder<RwaTelemetryLayout>;

}  // namespace hilstation::daemon
