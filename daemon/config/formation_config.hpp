#pragma once
// Session file of an offline formation study (`[session] kind = "formation"`, thesis §2.3 and
// §3.2), parsed once into plain structs (style.md: no toml node leaves daemon/).
//
//   [session]     kind, title, law (asmc, antsmc, case1, case2, none), profile (lab, thesis),
//                 reading (corrected, printed: Table 3.2), reference_feedforward,
//                 duration_orbits, step_s, record_interval_s
//   [orbit]       perigee_radius_km, eccentricity, inclination_deg
//   [formation]   shapes (pcf, cf), radii_m, start_orbits (the reconfiguration schedule), phase_deg
//   [initial]     offset_m (added to X_d(0)), at_leader (X(0) = 0, case F1)
//   [disturbance] model (none, sinusoidal = Eq. 2.87, j2 = Eqs. 2.10-2.15)
//   [thrusters]   limit_N (per axis, Eq. 2.27), mass_kg
//   [metrics]     steady_state_from_orbits, converged_band_m
//   [faults]      thrusters = ["thruster1:scale=0.1@113.5", ...] (daemon/core/fault_spec.hpp, seconds)
//
// Every problem is reported at once as FILE:LINE: what (allowed range); unknown keys are refused.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "controllers/formation/formation_scenario.hpp"
#include "controllers/formation/underactuated_formation.hpp"
#include "daemon/core/fault_spec.hpp"

namespace hilstation::daemon {

enum class FormationLawChoice : std::uint8_t {
  Asmc,     // §2.2.3
  Antsmc,   // §2.2.4
  CaseI,    // §3.1, no radial thrust
  CaseII,   // §3.1, no along-track thrust
  None,     // no control (Fig. 3.1)
};

[[nodiscard]] std::string_view to_string(FormationLawChoice law) noexcept;

struct FormationConfig {
  std::filesystem::path source;
  std::string name;   // file stem
  std::string title;  // for plots and the results file
  FormationLawChoice law = FormationLawChoice::Antsmc;
  controllers::GainProfile profile = controllers::GainProfile::lab;  // ASMC/ANTSMC gains
  controllers::Table3_2Reading reading = controllers::Table3_2Reading::Corrected;
  bool reference_feedforward = false;  // underactuated lab addition (controllers header)
  // Orbit, schedule, initial state, disturbance, duration, step, steady-state window; its
  // faults come from `faults` when the session starts.
  controllers::FormationScenario scenario;
  double thrust_limit_N = 0.01;     // N_i of Table 2.1, per axis
  double record_interval_s = 10.0;  // telemetry.csv decimation
  double converged_band_m = 1.0;    // convergence time: |e| stays below this until the end
  std::vector<FaultSpec> faults;    // thruster faults only
  std::filesystem::path out_dir;    // empty: runs/<name>-<UTC time>
};

// Throws ConfigError (daemon/config/rwa_config.hpp) listing every problem as FILE:LINE: what.
[[nodiscard]] FormationConfig load_formation_config(const std::filesystem::path& path);
// Every key of the file with the value `c` holds, as TOML that load_formation_config reads back
// (`hilstation config defaults formation`, a run's effective-config.toml).
[[nodiscard]] std::string formation_config_toml(const FormationConfig& c);

// The thruster faults of the grammar as controllers::ThrusterFault (thrusterN -> axis N - 1).
// Throws std::invalid_argument for a fault whose target is not a thruster.
[[nodiscard]] std::vector<controllers::ThrusterFault> thruster_faults(
    const std::vector<FaultSpec>& faults);

}  // namespace hilstation::daemon
