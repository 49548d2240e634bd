#pragma once
// A fault campaign as configured (config/campaign_*.toml): which RWA sessions and laws, how many
// cases from which seed, the distributions of what varies from case to case, the pass criteria
// and, for the Slurm engine, the cluster's options. Plain values; only this file's loader sees
// TOML. docs/campaigns.md describes every key.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "daemon/config/rwa_config.hpp"

namespace hilstation::daemon {

// A uniform draw in [lo, hi]; lo == hi is a fixed value.
struct DrawRange {
  double lo = 0.0;
  double hi = 0.0;
};

// [fault]: one wheel fault per case (or none), the --fault grammar's fields drawn.
struct FaultDraws {
  std::vector<std::string> kinds{"fail", "scale", "bias"};  // each case picks one; "none" too
  DrawRange scale{0.2, 1.0};    // wheelN:scale=G, effectiveness
  DrawRange bias_V{-0.2, 0.2};  // wheelN:bias=V
  DrawRange onset_s{5.0, 30.0};
  std::optional<DrawRange> length_s;  // absent: the fault lasts to the end of the case
};

// [link] and [plant]: the conditions and the model uncertainty of each case.
struct ConditionDraws {
  DrawRange loss{0.0, 0.0};          // frame loss probability, each direction
  DrawRange corrupt{0.0, 0.0};       // byte corruption probability, each direction
  std::optional<DrawRange> latency_ms;         // one-way; absent: each session's
  DrawRange inertia_scale{1.0, 1.0};           // the body against the law's model
  DrawRange motor_constant_scale{1.0, 1.0};    // the wheels against the law's model
  std::optional<DrawRange> tach_noise_rad_s;   // absent: each session's
  std::optional<DrawRange> initial_angle_deg;  // eigenaxis angle, random axis; absent: session's
};

// [pass]: what a case must do to pass (read from its summary.json).
struct PassCriteria {
  double band_deg = 0.5;           // the session's settling band (session.settle_band_deg)
  double settling_limit_s = 45.0;  // in the band from this time at the latest, to the end
  std::optional<double> tail_limit_deg;  // largest |angle| over the last 10 s (absent: band_deg)
};

// [slurm]: how the Slurm engine submits the cases (daemon/campaign/slurm_engine.hpp).
struct SlurmOptions {
  std::string partition;                // empty: the cluster's default
  std::string account;                  // empty: none
  std::string time_limit = "00:10:00";  // per array task (sbatch --time)
  int cases_per_task = 1;               // task i runs cases [i*c, i*c+c-1] of the list
  int max_parallel = 0;                 // %K of --array; 0: the --jobs value
  std::vector<std::string> setup;       // shell lines before the task, e.g. "module load gcc/12"
  std::vector<std::string> sbatch_options;  // extra #SBATCH options, verbatim, e.g. "--mem=2G"
};

struct CampaignConfig {
  std::filesystem::path source;  // the campaign file
  std::string name;              // campaign.name, default the file's stem

  // The RWA session files as loaded once (source: the absolute path); every case is drawn from
  // these, so a file edited while a campaign runs changes none of its cases.
  std::vector<RwaConfig> sessions;
  std::vector<std::string> laws{"smc", "pd"};   // session.law values
  int cases = 100;
  std::uint64_t seed = 1;
  double duration_s = 60.0;       // every case's session length
  double case_timeout_s = 300.0;  // wall time before a case is killed and recorded "timeout"
  bool keep_telemetry = false;    // telemetry.csv in each case directory
  bool keep_figures = false;      // the session's PNGs in each case directory

  PassCriteria pass;
  FaultDraws fault;
  ConditionDraws conditions;
  SlurmOptions slurm;

  // Each draw of the perturbations runs once on every (session, law) pair, so that the laws
  // and layouts are compared on the same faults and conditions.
  [[nodiscard]] int pairs() const noexcept {
    return static_cast<int>(sessions.size() * laws.size());
  }
};

// Throws ConfigError listing every problem with FILE:LINE.
[[nodiscard]] CampaignConfig load_campaign_config(const std::filesystem::path& path);

}  // namespace hilstation::daemon
