#include "daemon/session/safe/safe_telemetry.hpp"

#include "daemon/session/live_points.hpp"
#include "daemon/telemetry/telemetry_recorder_impl.hpp"
#include "sim/common/units.hpp"

namespace hilstation::daemon {
namespace {

constexpr std::array<StatusName, 9> kStatusNames{{
    {safe_status::kPoseStale, "no recent pose: valves held closed", EventLevel::Warn},
    {safe_status::kNoPose, "frame without a pose", EventLevel::Warn},
    {safe_status::kCameraStalled, "camera stalled", EventLevel::Error},
    {safe_status::kReportStale, "stale valve report", EventLevel::Warn},
    {safe_status::kWatchdogClosed, "board watchdog closed the valves", EventLevel::Warn},
    {safe_status::kInterlock, "board refused an opposing valve pair", EventLevel::Error},
    {safe_status::kValveFault, "a valve does not follow its command", EventLevel::Error},
    {safe_status::kSafetyHold, "all valves held closed", EventLevel::Warn},
    {safe_status::kSafeStop, "safe stop", EventLevel::Warn},
}};

}  // namespace

std::span<const StatusName> SafeTelemetryLayout::status_names() noexcept { return kStatusNames; }

std::string SafeTelemetryLayout::csv_header(int) {
  return "t_s,X_m,Y_m,theta_rad,X_dot_m_s,Y_dot_m_s,theta_rate_rad_s,measured_X_m,measured_Y_m,"
         "measured_theta_rad,pose_age_ms,leds,error_X_m,error_Y_m,error_x_B_m,error_y_B_m,"
         "error_x_dot_B_m_s,error_y_dot_B_m_s,surface_x_m_s,surface_y_m_s,force_x_B_N,"
         "force_y_B_N,valves_commanded,valves_applied,fault_flags,status_flags,wake_latency_us,"
         "exec_time_us,overruns,link_rx_frames,camera_frames\n";
}

void SafeTelemetryLayout::append_csv_row(std::string& out, const SafeTelemetry& r, int) {
  append_csv_double(out, r.t_s);
  append_csv_doubles(out, r.pose_estimate);
  append_csv_doubles(out, r.rate_estimate);
  append_csv_doubles(out, r.pose_measured);
  append_csv_doubles(out, {r.pose_age_ms, r.leds});
  append_csv_doubles(out, r.error_I_m);
  append_csv_doubles(out, r.error_B);
  append_csv_doubles(out, r.surface_m_s);
  append_csv_doubles(out, r.force_B_N);
  append_csv_ints(out, {r.valves_commanded, r.valves_applied, r.fault_flags, r.status_flags});
  append_csv_doubles(out, {r.wake_latency_us, r.exec_time_us});
  append_csv_ints(out, {r.overruns, r.link_rx_frames, r.camera_frames});
  out += '\n';
}

std::vector<LiveChannel<SafeTelemetry>> SafeTelemetryLayout::live_channels(int) {
  using R = const SafeTelemetry&;
  using T = SafeTelemetry;
  std::vector<LiveChannel<SafeTelemetry>> c;
  c.push_back(live_channel<T>("safe.x_m", "Platform X (estimate)", "m", [](R r) { return r.pose_estimate[0]; }));
  c.push_back(live_channel<T>("safe.y_m", "Platform Y (estimate)", "m", [](R r) { return r.pose_estimate[1]; }));
  c.push_back(live_channel<T>("safe.theta_deg", "Platform heading (estimate)", "deg",
                              [](R r) { return r.pose_estimate[2] * sim::kRadToDeg; }));
  c.push_back(live_channel<T>("safe.target_x_m", "Target X", "m", [](R r) { return r.target_m[0]; }));
  c.push_back(live_channel<T>("safe.target_y_m", "Target Y", "m", [](R r) { return r.target_m[1]; }));
  c.push_back(live_channel<T>("safe.error_x_m", "Position error X", "m", [](R r) { return r.error_I_m[0]; }));
  c.push_back(live_channel<T>("safe.error_y_m", "Position error Y", "m", [](R r) { return r.error_I_m[1]; }));
  c.push_back(live_channel<T>("safe.force_x_N", "Force command x (body)", "N", [](R r) { return r.force_B_N[0]; }));
  c.push_back(live_channel<T>("safe.force_y_N", "Force command y (body)", "N", [](R r) { return r.force_B_N[1]; }));
  c.push_back(live_channel<T>("safe.valves_commanded", "Valves commanded (bit i: valve i+1)", "",
                              [](R r) { return static_cast<double>(r.valves_commanded); }, "integer"));
  c.push_back(live_channel<T>("safe.valves_applied", "Valves open (board)", "",
                              [](R r) { return static_cast<double>(r.valves_applied); }, "integer"));
  c.push_back(live_channel<T>("safe.pose_age_ms", "Pose age", "ms", [](R r) { return r.pose_age_ms; }));
  c.push_back(live_channel<T>("safe.leds", "LEDs matched", "", [](R r) { return r.leds; }, "integer"));
  c.push_back(live_channel<T>("safe.status", "Status bits", "",
                              [](R r) { return static_cast<double>(r.status_flags); }, "integer"));
  append_link_and_loop_channels(c);
  return c;
}

template class TelemetryRecorder<SafeTelemetryLayout>;

}  // namespace hilstation::daemon
