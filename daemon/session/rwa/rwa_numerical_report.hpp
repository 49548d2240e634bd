#pragma once
// What a run of the chapter 4 numerical study (daemon/session/rwa/rwa_numerical.hpp) writes
// besides its telemetry: summary.json (set-up, faults, S1-S10 figures, Table 4.3 ratings,
// speed), numerical.png (the Figs. 4.5-4.14 set) and the one-line set-up every output is
// titled with.

#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "controllers/rwa/gain_profiles.hpp"
#include "controllers/rwa/wheel_distribution.hpp"
#include "daemon/config/rwa_config.hpp"
#include "daemon/session/rwa/rwa_numerical.hpp"
#include "sim/attitude/spacecraft.hpp"

namespace hilstation::daemon {

// The set-up a run used, resolved from the config and the profile (said in every output).
struct NumericalSetup {
  const RwaConfig& cfg;
  controllers::WheelDistribution A;
  sim::SpacecraftParams params;
  controllers::AttitudeControlProfile profile;
};

// The profile's plant and law with the [numerical] overrides; throws std::invalid_argument
// naming the file and, for an indefinite J (FLAG-2), the key that fixes it.
[[nodiscard]] NumericalSetup resolve_numerical_setup(const RwaConfig& cfg);

// "profile thesis, law SMC, step 1e-05 s, Jw 1e-05 kg m2, k_d 1, voltage clamp none".
[[nodiscard]] std::string setup_line(const NumericalSetup& s);

// "Settled": |q_e| within 2% of |q_v0| (spec §14).
[[nodiscard]] double qe_settle_band(const RwaConfig& cfg);

void write_numerical_summary(const std::filesystem::path& dir, const NumericalSetup& s,
                             const NumericalRunRequest& request, const NumericalRunResult& r);
// A figure that cannot be written adds its reason to `errors`.
void write_numerical_figure(const std::filesystem::path& dir, const NumericalSetup& s,
                            const std::vector<FaultSpec>& faults,
                            std::span<const RwaTelemetry> records, std::vector<std::string>& errors);

}  // namespace hilstation::daemon
