#pragma once
// What a campaign measured, read from its case directories only (outcome.json, summary.json)
// and the cases redrawn from the campaign file: so a resumed campaign, or one whose cases ran on
// a Slurm cluster, aggregates to the same campaign.json as one uninterrupted local run. Wall
// times are the only thing that differs between two such runs; they sit apart, under "timing".

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "daemon/campaign/campaign_case.hpp"
#include "daemon/campaign/campaign_config.hpp"

namespace hilstation::daemon {

// A pass rate with its Wilson score interval (95 %: z = 1.959964). Wilson rather than the
// normal approximation: it stays inside [0, 1] and is honest at 0 or n passes of a small n.
struct PassRate {
  int cases = 0;
  int passes = 0;
  double rate = 0.0;  // passes / cases (0 for no case)
  double lo = 0.0;
  double hi = 0.0;
};
inline constexpr double kWilsonZ95 = 1.959963984540054;
[[nodiscard]] PassRate wilson_interval(int passes, int cases, double z = kWilsonZ95);

struct CaseResult {
  CampaignCase c;
  std::string status;   // ok, failed, crashed, timeout, missing (no outcome yet)
  bool passed = false;
  std::string verdict;  // "pass" or why not: "safe stop (overspeed)", "settled late", ...
  std::optional<double> settling_time_s;
  std::optional<double> tail_deg;  // largest |angle| over the last 10 s
  std::optional<double> chatter_index;
  double wall_s = 0.0;
};

struct CampaignResult {
  std::vector<CaseResult> cases;  // in index order
  PassRate overall;               // over the cases that ran
  // dimension ("law", "configuration", "fault_kind", "target", "law/configuration",
  // "law/fault_kind") -> stratum value -> its rate; std::map keeps them sorted.
  std::map<std::string, std::map<std::string, PassRate>> strata;
  std::map<std::string, int> statuses;
};

[[nodiscard]] CampaignResult aggregate_campaign(const CampaignConfig& campaign,
                                                const std::filesystem::path& out_dir);

// The settling times (of the cases that settled) and the tails of one law's "ok" cases.
struct LawDistributions {
  std::vector<double> settling_time_s;
  std::vector<double> tail_deg;
};
[[nodiscard]] LawDistributions law_distributions(const CampaignResult& result,
                                                 const std::string& law);

// Nearest-rank percentile (the smallest value with at least p % of the values at or below it):
// always one of the values, so a report's number is a case's number. NaN for none.
[[nodiscard]] double percentile(std::vector<double> values, double p);

[[nodiscard]] nlohmann::ordered_json campaign_json(const CampaignConfig& campaign,
                                                   const CampaignResult& result);

}  // namespace hilstation::daemon
