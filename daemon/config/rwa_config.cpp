#include "daemon/config/rwa_config.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>

#include "daemon/config/board_session_keys.hpp"
#include "daemon/config/toml_checker.hpp"

namespace hilstation::daemon {

using controllers::GainProfile;
using controllers::WheelConfiguration;

int RwaConfig::wheel_count() const noexcept {
  return configuration == WheelConfiguration::orthogonal3 ? 3 : 4;
}

std::string_view configuration_name(WheelConfiguration c) noexcept {
  switch (c) {
    case WheelConfiguration::orthogonal3: return "orthogonal3";
    case WheelConfiguration::skew3p1: return "standard4";
    case WheelConfiguration::pyramid4: return "pyramid4";
  }
  return "unknown";
}

namespace {

// emulator.firmware names a file the emulator can open (what it holds, the emulator checks:
// an ELF for the ATmega2560, at the line's baud).
void check_firmware_file(TomlChecker& t, const std::filesystem::path& elf) {
  if (elf.empty() || t.writing()) return;
  std::error_code ec;
  const bool regular = std::filesystem::is_regular_file(elf, ec);
  t.check(regular, "emulator", "firmware",
          "emulator.firmware = \"" + elf.string() +
              "\": " + (std::filesystem::exists(elf, ec) ? "not a regular file" : "no such file") +
              " (build it with ./scripts/build-firmware.sh: build/firmware/avr/wheel_board.elf)");
  if (regular) {
    std::ifstream in(elf, std::ios::binary);
    t.check(static_cast<bool>(in), "emulator", "firmware",
            "emulator.firmware = \"" + elf.string() + "\": cannot be read");
  }
}

// Every key of an RWA session file, read into `c` or written from it (TomlChecker::writer()).
void rwa_keys(TomlChecker& t, RwaConfig& c) {
  t.session_kind_is("rwa", "an RWA session");
  t.session_name(c.name);
  t.choice<WheelConfiguration>("session", "configuration", c.configuration,
                               {{"orthogonal3", WheelConfiguration::orthogonal3},
                                {"standard4", WheelConfiguration::skew3p1},
                                {"pyramid4", WheelConfiguration::pyramid4}});
  t.choice<GainProfile>("session", "profile", c.profile,
                        {{"lab", GainProfile::lab}, {"thesis", GainProfile::thesis}});
  t.choice<AttitudeLaw>("session", "law", c.law,
                        {{"smc", AttitudeLaw::SlidingMode}, {"pd", AttitudeLaw::Pd}});
  t.choice<SessionPlant>("session", "plant", c.plant,
                         {{"hil", SessionPlant::Hil}, {"numerical", SessionPlant::Numerical}});
  t.number("session", "duration_s", c.duration_s, 0.1, 86400.0, "s");
  t.number("session", "settle_band_deg", c.settle_band_deg, 0.001, 90.0, "deg");

  read_loop_and_link(t, c, 10000.0);
  t.number("link", "max_utilisation", c.max_link_utilisation, 0.05, 1.0);

  t.vector("initial", "q_vector", c.q0_vector, -1.0, 1.0);
  const double q_norm2 = c.q0_vector[0] * c.q0_vector[0] + c.q0_vector[1] * c.q0_vector[1] +
                         c.q0_vector[2] * c.q0_vector[2];
  t.check(q_norm2 <= 1.0, "initial", "q_vector",
          "initial.q_vector must have norm <= 1 (it is the vector part of a unit quaternion)");

  t.vector("spacecraft", "inertia_kg_m2", c.inertia_kg_m2, 1e-6, 1e6);
  t.number("spacecraft", "inertia_scale", c.inertia_scale, 0.5, 2.0);
  t.check(c.plant == SessionPlant::Hil || c.inertia_scale == 1.0, "spacecraft", "inertia_scale",
          "spacecraft.inertia_scale is for the HIL plant (run, simulate); the numerical study "
          "designs its law for the body it integrates");
  t.optional_number("spacecraft", "disturbance_scale", c.disturbance_scale, 0.0, 10.0);
  t.boolean("spacecraft", "gravity_gradient", c.gravity_gradient);

  t.number("wheels", "speed_filter_hz", c.speed_filter_Hz, 0.1, 1000.0, "Hz");
  t.number("wheels", "overspeed_rad_s", c.overspeed_rad_s, 1.0, 5000.0, "rad/s");
  t.optional_number("wheels", "bias_rad_s", c.wheel_bias_rad_s, 0.0, 400.0);
  t.optional_number("wheels", "offset_observer_hz", c.offset_observer_Hz, 0.0, 1000.0);
  if (c.offset_observer_Hz) {
    t.check(*c.offset_observer_Hz * 2.0 < c.rate_Hz, "wheels", "offset_observer_hz",
            "wheels.offset_observer_hz = " + std::to_string(*c.offset_observer_Hz) +
                " must be below half of loop.rate_hz (" + std::to_string(c.rate_Hz / 2.0) + " Hz)");
  }

  SmcOverrides& k = c.controller;
  t.optional_number("controller", "alpha_nm_s", k.alpha_Nm_s, 1e-6, 10.0);
  t.optional_number("controller", "beta_1_s", k.beta_1_s, 1e-3, 100.0);
  t.optional_number("controller", "boundary_layer_rad_s", k.boundary_layer_rad_s, 1e-6, 10.0);
  t.optional_number("controller", "integral_gain_nm", k.integral_gain_Nm, 0.0, 10.0);
  t.optional_number("controller", "surface_rate_limit_rad_s", k.surface_rate_limit_rad_s, 1e-3,
                    10.0);

  GuidanceOptions& g = c.guidance;
  t.boolean("guidance", "enabled", g.enabled);
  t.number("guidance", "slew_rate_rad_s", g.slew_rate_rad_s, 1e-3, 2.0, "rad/s");
  t.optional_number("guidance", "slew_accel_rad_s2", g.slew_accel_rad_s2, 1e-4, 100.0);

  EmulatorOptions& e = c.emulator;
  read_radio_options(t, e, c.rate_Hz, "zero the wheels");
  t.number("emulator", "tach_quantum_rad_s", e.tach_quantum_rad_s, 0.0, 100.0, "rad/s");
  t.number("emulator", "tach_noise_rad_s", e.tach_noise_rad_s, 0.0, 100.0, "rad/s");
  t.number("emulator", "tach_delay_ms", e.tach_delay_ms, 0.0, 5000.0, "ms");
  t.number("emulator", "motor_constant_scale", e.motor_constant_scale, 0.5, 2.0);
  t.path("emulator", "firmware", e.firmware,
         "empty: the C++ wheel board; an ATmega2560 ELF (build/firmware/avr/wheel_board.elf) runs "
         "in simavr as the board, relative to this file");
  check_firmware_file(t, e.firmware);

  NumericalOptions& nu = c.numerical;
  t.number("numerical", "step_s", nu.step_s, 1e-7, 0.1, "s");
  t.number("numerical", "substeps", nu.substeps, 1, 1000);
  t.number("numerical", "record_interval_s", nu.record_interval_s, 1e-6, 10.0, "s");
  t.optional_number("numerical", "wheel_inertia_kg_m2", nu.wheel_inertia_kg_m2, 1e-9, 1.0);
  t.optional_number("numerical", "voltage_limit_V", nu.voltage_limit_V, 0.1, 1e6);
  t.number("numerical", "diverged_rate_rad_s", nu.diverged_rate_rad_s, 0.01, 1e6, "rad/s");
  t.check(nu.record_interval_s >= nu.step_s, "numerical", "record_interval_s",
          "numerical.record_interval_s must be at least numerical.step_s (one row per step)");

  t.strings("faults", "host", c.host_faults, "TARGET:KIND[=VALUE]@START[-END], as --fault");
  t.strings("faults", "board", c.board_faults, "as --board-fault");
  read_output_options(t, c.output);

  check_report_timeout(t, c.report_timeout_s, c.rate_Hz);
}

}  // namespace

RwaConfig load_rwa_config(const std::filesystem::path& path) {
  return load_session_file(path, RwaConfig{}, rwa_keys);
}

std::string rwa_config_toml(const RwaConfig& c) { return session_file_toml(c, rwa_keys); }

std::optional<FaultScenario> thesis_fault_scenario(std::string_view name) {
  // Eq. 4.68 (HIL Case I), 4.69 (Case II), 4.70 (Case III); "Omega_i = 0.5 Omega_i" is the
  // effectiveness fault scale=0.5 and "v_i = 0" a failed wheel (FLAG-8, FLAG-9).
  if (name == "4.68") {
    return FaultScenario{"4.68", WheelConfiguration::orthogonal3,
                         {"wheel1:bias=0.1@10-30", "wheel2:scale=0.5@10"}};
  }
  if (name == "4.69") {
    return FaultScenario{"4.69", WheelConfiguration::skew3p1,
                         {"wheel1:bias=0.1@10-30", "wheel3:fail@10", "wheel2:scale=0.5@10"}};
  }
  // Numerical §4.4: Eq. 4.63 (Case I) and 4.65 (Case II) are the faults of 4.68 and 4.69;
  // 4.67 (Case III) is 4.70 without its Omega_4 = 0.5 Omega_4.
  if (name == "4.63" || name == "4.65") {
    auto same = thesis_fault_scenario(name == "4.63" ? "4.68" : "4.69");
    same->name = name == "4.63" ? "4.63" : "4.65";
    return same;
  }
  if (name == "4.67") {
    return FaultScenario{"4.67", WheelConfiguration::pyramid4,
                         {"wheel2:bias=0.1@10-20", "wheel1:fail@5", "wheel3:fail@5"}};
  }
  if (name == "4.70") {
    return FaultScenario{"4.70", WheelConfiguration::pyramid4,
                         {"wheel2:bias=0.1@10-20", "wheel1:fail@5", "wheel3:fail@5",
                          "wheel4:scale=0.5@10"}};
  }
  return std::nullopt;
}

}  // namespace hilstation::daemon
