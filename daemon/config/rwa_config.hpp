#pragma once
// An RWA session as configured: parsed once from TOML (config/rwa_*.toml), then overridden by
// the command line. Plain values only; no other folder sees a TOML node.

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "controllers/common/controller_types.hpp"
#include "controllers/rwa/wheel_distribution.hpp"
#include "daemon/config/config_error.hpp"
#include "daemon/config/output_options.hpp"
#include "daemon/core/scheduler.hpp"
#include "daemon/emulator/radio_options.hpp"

namespace hilstation::daemon {

enum class AttitudeLaw { SlidingMode, Pd };

// Which plant a session runs (session.plant): the HIL loop with a wheel board (tachometer
// differentiation, daemon/session/rwa/rwa_session.hpp), or the numerical study of thesis §4.4, voltages
// straight into the DC-motor model integrated with the spacecraft (daemon/session/rwa/rwa_numerical.hpp).
enum class SessionPlant { Hil, Numerical };

// The [numerical] table: step and the settings the literal thesis leaves open (spec §11.1, §14).
struct NumericalOptions {
  double step_s = 1e-5;   // control period; the pure-sgn law needs <= 1e-5 s (spec §14.6)
  int substeps = 1;       // RK4 steps of the plant per control period
  double record_interval_s = 0.01;            // telemetry.csv row spacing
  std::optional<double> wheel_inertia_kg_m2;  // Jw of every wheel; absent: profile's (FLAG-2)
  std::optional<double> voltage_limit_V;      // +- clamp on e_a; absent: profile's (FLAG-13)
  double diverged_rate_rad_s = 10.0;          // |omega_BL| above this: stop, "diverged"
};

// [controller]: the sliding-mode gains a lab tunes for its loop (absent: the profile's, as
// controllers/rwa/gain_profiles.cpp sets them and docs/performance.md measures them).
struct SmcOverrides {
  std::optional<double> alpha_Nm_s;
  std::optional<double> beta_1_s;
  std::optional<double> boundary_layer_rad_s;
  std::optional<double> integral_gain_Nm;
  std::optional<double> surface_rate_limit_rad_s;
};

// [guidance]: an eigenaxis slew reference for the law to track (controllers/rwa/slew_guidance.hpp)
// instead of the thesis' step to the target. Off by default: docs/performance.md, "Control
// quality", measures what it gives (a gentler slew) and what it costs (a larger chatter index).
struct GuidanceOptions {
  bool enabled = false;
  double slew_rate_rad_s = 0.15;          // peak slew rate
  std::optional<double> slew_accel_rad_s2;  // absent: 10 % of the wheel torque rating over Js
};

struct RwaConfig {
  std::filesystem::path source;  // the TOML file it came from
  std::string name;              // file stem, e.g. "rwa_orthogonal3"

  controllers::WheelConfiguration configuration = controllers::WheelConfiguration::orthogonal3;
  controllers::GainProfile profile = controllers::GainProfile::lab;
  AttitudeLaw law = AttitudeLaw::SlidingMode;
  SessionPlant plant = SessionPlant::Hil;
  double duration_s = 40.0;

  double rate_Hz = 50.0;
  double console_rate_Hz = 20.0;  // [console] rate_hz: live samples per key and client
  OverrunPolicy overrun = OverrunPolicy::SkipMissed;
  int realtime_priority = 80;  // SCHED_FIFO priority tried at start; 0 = do not try
  int spin_margin_us = 0;       // hybrid wait: sleep to this before each deadline, then spin

  std::string link = "emulate";  // "emulate" or a link spec (serial:, pty:, ...)
  std::uint32_t baud_Bd = 57600;
  std::uint8_t board_id = 1;
  double max_link_utilisation = 0.6;
  double report_timeout_s = 0.5;     // no wheel report for this long -> safe stop
  double handshake_timeout_s = 3.0;  // hello exchange at start

  std::array<double, 3> q0_vector{0.4, 0.4, 0.4};  // Eq. 4.59; q4 from the unit norm
  std::array<double, 3> inertia_kg_m2{0.0015, 0.0017, 0.0020};  // Table 4.2 principal moments
  // The simulated body's inertia is inertia_kg_m2 times this; the laws keep inertia_kg_m2, as a
  // flight law keeps the inertia it was designed with (model uncertainty, varied by campaigns).
  double inertia_scale = 1.0;
  std::optional<double> disturbance_scale;  // k_d of Eq. 4.13; default from the profile
  bool gravity_gradient = true;

  double speed_filter_Hz = 12.0;      // tachometer rate estimator (docs/performance.md, "Control quality")
  // Wheel speed bias held during the session (spun up before it starts). Absent: the lab
  // profile biases each wheel where its back-EMF equals its dead band (no torque gap there),
  // the thesis profile runs zero-bias wheels as the thesis' HIL did (L9630).
  std::optional<double> wheel_bias_rad_s;
  // Bandwidth of the per-wheel voltage-offset observer (controllers/rwa/wheel_offset_observer.hpp).
  // Absent: 5 Hz in the lab profile, off (0) in the thesis profile.
  std::optional<double> offset_observer_Hz;
  double overspeed_rad_s = 550.0;     // above the 523.6 rad/s rating -> safe stop
  double settle_band_deg = 0.5;       // summary's settling band

  SmcOverrides controller;
  GuidanceOptions guidance;
  EmulatorOptions emulator;
  NumericalOptions numerical;  // used when plant = Numerical
  OutputOptions output;
  std::vector<std::string> host_faults;   // applied by the daemon (thesis-style)
  std::vector<std::string> board_faults;  // applied inside the emulated board

  std::filesystem::path out_dir;  // empty: runs/<name>-<UTC time>

  [[nodiscard]] int wheel_count() const noexcept;
};

// Throws ConfigError. Unknown keys and bad values are refused with file, line and range.
[[nodiscard]] RwaConfig load_rwa_config(const std::filesystem::path& path);
// Every key of the file with the value `c` holds, as TOML that load_rwa_config reads back to
// the same configuration (`hilstation config defaults rwa`, a run's effective-config.toml).
[[nodiscard]] std::string rwa_config_toml(const RwaConfig& c);

[[nodiscard]] std::string_view configuration_name(controllers::WheelConfiguration c) noexcept;

// Thesis fault scenarios as presets: HIL "4.68" (Case I), "4.69" (Case II), "4.70" (Case III);
// numerical (§4.4) "4.63" (Case I), "4.65" (Case II), "4.67" (Case III).
struct FaultScenario {
  std::string_view name;
  controllers::WheelConfiguration configuration;
  std::vector<std::string> faults;
};
[[nodiscard]] std::optional<FaultScenario> thesis_fault_scenario(std::string_view name);

}  // namespace hilstation::daemon
