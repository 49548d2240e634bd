#pragma once
// One case of a campaign, drawn from (seed, index) alone: which session and law it runs, its
// fault and its conditions. Case index i runs perturbation draw i / pairs on the (session, law)
// pair i % pairs, so every pair meets the same faults and conditions (a paired comparison).
// The draws are rounded to the digits a case file shows, so the file is the case.

#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "daemon/campaign/campaign_config.hpp"
#include "daemon/config/rwa_config.hpp"

namespace hilstation::daemon {

struct CampaignCase {
  int index = 0;
  int draw = 0;  // index / pairs: the perturbation draw this case shares with its pair mates
  std::filesystem::path session;
  std::string law;            // "smc" or "pd"
  std::string configuration;  // the session's wheel layout, e.g. "standard4"

  std::string fault_kind = "none";  // none, fail, scale, bias, stuck
  int fault_wheel = 0;              // 1-based; 0 without a fault
  double fault_value = 0.0;         // scale or bias; 0 for the others
  double fault_onset_s = 0.0;
  std::optional<double> fault_end_s;
  std::optional<std::string> fault;  // the --fault text, e.g. "wheel2:scale=0.431@12.37"

  double loss = 0.0;
  double corrupt = 0.0;
  std::optional<double> latency_ms;
  double inertia_scale = 1.0;
  double motor_constant_scale = 1.0;
  std::optional<double> tach_noise_rad_s;
  std::optional<std::array<double, 3>> q0_vector;  // vector part of the initial attitude
  std::uint64_t emulator_seed = 1;                 // tachometer noise and radio
};

// The session's wheel count is read from its file (the fault's wheel is drawn among them).
// Throws ConfigError when a session file does not load, std::out_of_range for a bad index.
[[nodiscard]] CampaignCase campaign_case(const CampaignConfig& campaign, int index);

// The RWA session of the case: its session file with the case applied, the extras the campaign
// does not keep turned off. rwa_config_toml() of it is the case's case.toml.
[[nodiscard]] RwaConfig case_session(const CampaignConfig& campaign, const CampaignCase& c);

// "00042": the case directory's name under DIR/cases.
[[nodiscard]] std::string case_directory_name(int index);

}  // namespace hilstation::daemon
