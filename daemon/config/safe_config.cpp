#include "daemon/config/safe_config.hpp"

#include "daemon/config/board_session_keys.hpp"
#include "daemon/config/toml_checker.hpp"

namespace hilstation::daemon {

using controllers::GainProfile;
using controllers::SafeConfiguration;

std::string_view configuration_name(SafeConfiguration c) noexcept {
  return c == SafeConfiguration::fully_actuated ? "fully_actuated" : "underactuated";
}

controllers::SafeControlProfile SafeConfig::control_profile() const {
  controllers::SafeControlProfile p = controllers::safe_profile(profile, configuration);
  if (spin_rate_rad_s) p.design_spin_rate_rad_s = *spin_rate_rad_s;
  if (deadband_m_s) p.gains.deadband_m_s = *deadband_m_s;
  if (estimator_bandwidth_Hz) p.estimator_bandwidth_Hz = *estimator_bandwidth_Hz;
  p.control_rate_Hz = rate_Hz;
  p.camera_rate_Hz = camera_rate_Hz.value_or(bench.camera_rate_Hz);
  p.start_I_m = {start_m[0], start_m[1]};
  p.target_I_m = {target_m[0], target_m[1]};
  return p;
}

namespace {

void read_session(TomlChecker& t, SafeConfig& c) {
  t.session_kind_is("safe", "a SAFE session");
  t.session_name(c.name);
  t.choice<SafeConfiguration>("session", "configuration", c.configuration,
                              {{"fully_actuated", SafeConfiguration::fully_actuated},
                               {"underactuated", SafeConfiguration::underactuated}});
  t.choice<GainProfile>("session", "profile", c.profile,
                        {{"lab", GainProfile::lab}, {"thesis", GainProfile::thesis}});
  t.number("session", "duration_s", c.duration_s, 1.0, 86400.0, "s");
  t.number("session", "settle_band_m", c.settle_band_m, 0.0005, 1.0, "m");
  t.number("session", "tail_window_s", c.tail_window_s, 0.1, 3600.0, "s");
  t.check(c.tail_window_s <= c.duration_s, "session", "tail_window_s",
          "session.tail_window_s must not be longer than session.duration_s");
}

void read_camera(TomlChecker& t, SafeConfig& c) {
  t.string("camera", "source", c.camera, "\"emulate\", a device index (\"0\"), a file or a URL");
  t.path("camera", "calibration", c.calibration, "empty: the nominal camera of config/safe_camera.toml");
  t.path("camera", "marker", c.marker, "empty: the default three-LED marker");
  t.number("camera", "pose_timeout_s", c.pose_timeout_s, 0.01, 10.0, "s");
  t.number("camera", "lost_s", c.camera_lost_s, 0.1, 600.0, "s");
  t.optional_number("camera", "estimator_bandwidth_hz", c.estimator_bandwidth_Hz, 0.01, 20.0);
  t.optional_number("camera", "latency_ms", c.camera_latency_ms, 0.0, 2000.0);
  t.optional_number("camera", "rate_hz", c.camera_rate_Hz, 1.0, 120.0);
  t.check(c.camera_lost_s >= c.pose_timeout_s, "camera", "lost_s",
          "camera.lost_s must be at least camera.pose_timeout_s");
}

void read_acquisition(TomlChecker& t, SafeConfig& c) {
  // The 3 m x 2 m table, centred on the origin (docs/vision.md).
  t.vector("acquisition", "start_m", c.start_m, -1.5, 1.5);
  t.vector("acquisition", "target_m", c.target_m, -1.5, 1.5);
  t.number("acquisition", "start_theta_rad", c.start_theta_rad, -7.0, 7.0, "rad");
  t.optional_number("acquisition", "spin_rate_rad_s", c.spin_rate_rad_s, -2.0, 2.0);
  t.optional_number("control", "deadband_m_s", c.deadband_m_s, 1e-6, 1.0);
}

void read_emulator(TomlChecker& t, SafeConfig& c) {
  read_radio_options(t, c.emulator, c.rate_Hz, "close the valves");
  SafeEmulatorOptions& b = c.bench;
  t.number("emulator", "thrust_n", b.thrust_N, 1e-4, 10.0, "N");
  t.number("emulator", "tether_stiffness_n_m", b.tether_stiffness_N_m, 0.0, 10.0, "N/m");
  t.number("emulator", "tether_noise_n", b.tether_noise_N, 0.0, 1.0, "N");
  t.number("emulator", "tilt_rad", b.tilt_rad, 0.0, 0.01, "rad");
  t.number("emulator", "tilt_azimuth_rad", b.tilt_azimuth_rad, -7.0, 7.0, "rad");
  t.number("emulator", "valve_open_ms", b.valve_open_ms, 0.0, 1000.0, "ms");
  t.number("emulator", "valve_close_ms", b.valve_close_ms, 0.0, 1000.0, "ms");
  t.number("emulator", "valve_min_on_ms", b.valve_min_on_ms, 0.0, 1000.0, "ms");
  t.number("emulator", "camera_hz", b.camera_rate_Hz, 1.0, 120.0, "Hz");
  t.number("emulator", "camera_latency_ms", b.camera_latency_ms, 0.0, 2000.0, "ms");
  t.number("emulator", "camera_noise_dn", b.camera_noise_DN, 0.0, 50.0, "DN");
  t.number("emulator", "camera_blur_px", b.camera_blur_px, 0.0, 30.0, "px");
}

// Every key of a SAFE session file, read into `c` or written from it (TomlChecker::writer()).
void safe_keys(TomlChecker& t, SafeConfig& c) {
  read_session(t, c);
  read_loop_and_link(t, c, 200.0);
  read_camera(t, c);
  read_acquisition(t, c);
  read_emulator(t, c);
  t.strings("faults", "host", c.host_faults, "TARGET:KIND[=VALUE]@START[-END], as --fault");
  t.strings("faults", "board", c.board_faults, "as --board-fault");
  read_output_options(t, c.output);

  check_report_timeout(t, c.report_timeout_s, c.rate_Hz);
  t.check(c.pose_timeout_s * c.control_profile().camera_rate_Hz >= 2.0, "camera", "pose_timeout_s",
          "camera.pose_timeout_s must cover at least two camera frames (camera.rate_hz, default "
          "emulator.camera_hz)");
}

}  // namespace

SafeConfig load_safe_config(const std::filesystem::path& path) {
  return load_session_file(path, SafeConfig{}, safe_keys);
}

std::string safe_config_toml(const SafeConfig& c) { return session_file_toml(c, safe_keys); }

}  // namespace hilstation::daemon
