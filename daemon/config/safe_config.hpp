#pragma once
// A SAFE session as configured (config/safe_*.toml, `[session] kind = "safe"`): parsed once
// from TOML, then overridden by the command line. Plain values only.

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "controllers/common/controller_types.hpp"
#include "controllers/safe/safe_gains.hpp"
#include "daemon/config/config_error.hpp"
#include "daemon/config/output_options.hpp"
#include "daemon/core/scheduler.hpp"
#include "daemon/emulator/radio_options.hpp"

namespace hilstation::daemon {

// The platform and camera the emulator runs (`hilstation emulate safe`, or in process for
// `simulate`); a real table ignores them. Defaults: the lab table of docs/thesis-deviations.md.
struct SafeEmulatorOptions {
  double thrust_N = 0.05;                // per valve at regulator pressure (spec G9)
  double tether_stiffness_N_m = 0.01;    // toward the target (hose from a boom above it)
  double tether_noise_N = 2e-4;          // per table axis, resampled at the control rate
  double tilt_rad = 2e-6;                // residual table tilt (spec G13)
  double tilt_azimuth_rad = 0.8;
  double valve_open_ms = 10.0;           // sim::ValveTiming (spec G10)
  double valve_close_ms = 10.0;
  double valve_min_on_ms = 20.0;
  double camera_rate_Hz = 20.0;
  double camera_latency_ms = 30.0;       // exposure to frame on the wire
  double camera_noise_DN = 3.0;
  double camera_blur_px = 0.0;
};

struct SafeConfig {
  std::filesystem::path source;  // the TOML file it came from
  std::string name;              // file stem, e.g. "safe_full"
  controllers::SafeConfiguration configuration = controllers::SafeConfiguration::fully_actuated;
  controllers::GainProfile profile = controllers::GainProfile::lab;
  double duration_s = 60.0;
  double settle_band_m = 0.02;   // summary's settling band around the target
  double tail_window_s = 10.0;   // summary's hold window at the end of the run

  double rate_Hz = 10.0;         // control law (thesis: 10 Hz, spec G7)
  double console_rate_Hz = 20.0;  // [console] rate_hz: live samples per key and client
  OverrunPolicy overrun = OverrunPolicy::SkipMissed;
  int realtime_priority = 80;
  int spin_margin_us = 0;       // hybrid wait: sleep to this before each deadline, then spin

  std::string link = "emulate";  // "emulate" or a link spec (serial:, pty:, ...)
  std::uint32_t baud_Bd = 57600;
  std::uint8_t board_id = 2;
  double report_timeout_s = 0.5;     // no valve report for this long -> safe stop
  double handshake_timeout_s = 3.0;

  std::string camera = "emulate";    // "emulate", a device index ("0"), a file or a URL
  std::filesystem::path calibration; // empty: the nominal camera of config/safe_camera.toml
  std::filesystem::path marker;      // empty: the default three-LED marker
  double pose_timeout_s = 0.25;      // newest valid pose older than this: valves held closed
  double camera_lost_s = 3.0;        // no valid pose for this long: safe stop
  // Exposure to arrival of a frame, measured for the camera; absent: the emulator's
  // camera_latency_ms when the camera is emulated, 0 otherwise.
  std::optional<double> camera_latency_ms;
  // Frame rate the pose tracker is tuned for; absent: the emulator's camera_hz.
  std::optional<double> camera_rate_Hz;

  std::array<double, 2> start_m{0.06, -0.08};   // §3.3.3
  std::array<double, 2> target_m{0.0, 0.0};
  double start_theta_rad = 0.0;
  std::optional<double> spin_rate_rad_s;        // absent: the profile's
  std::optional<double> deadband_m_s;           // absent: the profile's
  std::optional<double> estimator_bandwidth_Hz; // absent: the profile's

  RadioOptions emulator;             // radio, watchdog, seed
  SafeEmulatorOptions bench;
  std::vector<std::string> host_faults;
  std::vector<std::string> board_faults;
  OutputOptions output;
  std::filesystem::path out_dir;     // empty: runs/<name>-<UTC time>

  // The profile's control set-up with this file's overrides applied.
  [[nodiscard]] controllers::SafeControlProfile control_profile() const;
};

// Throws ConfigError listing every problem, each "FILE:LINE: what (allowed ...)". Relative
// calibration and marker paths are taken from the session file's directory.
[[nodiscard]] SafeConfig load_safe_config(const std::filesystem::path& path);
// Every key of the file with the value `c` holds, as TOML that load_safe_config reads back to
// the same configuration (`hilstation config defaults safe`, a run's effective-config.toml).
[[nodiscard]] std::string safe_config_toml(const SafeConfig& c);

[[nodiscard]] std::string_view configuration_name(controllers::SafeConfiguration c) noexcept;

}  // namespace hilstation::daemon
