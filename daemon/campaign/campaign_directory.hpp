#pragma once
// A campaign's directory: what it holds, and the steps before and after the cases that both
// engines share.
//
//   DIR/campaign.toml       the campaign file as started (a resume must use the same file)
//   DIR/cases.txt           the number of cases (the file's, or --cases)
//   DIR/cases/NNNNN/        case.toml, summary.json, outcome.json, stderr.log (when not empty)
//   DIR/campaign.json       the aggregate (daemon/campaign/campaign_aggregate.hpp)
//   DIR/report.md, *.png    the report and its figures

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "daemon/campaign/campaign_aggregate.hpp"

namespace hilstation::daemon {

// Creates DIR for a new campaign, or checks that it holds this campaign for --resume. Throws
// std::runtime_error saying what to do: an existing campaign without --resume, a resume with
// another campaign file (its [slurm] table aside) or case count.
void prepare_campaign_directory(const CampaignConfig& campaign, const std::filesystem::path& dir,
                                bool resume);

// The indices to run: all, or with `resume` the cases without an "ok" outcome (never run,
// stopped, failed, crashed or timed out).
[[nodiscard]] std::vector<int> cases_to_run(const CampaignConfig& campaign,
                                            const std::filesystem::path& dir, bool resume);

// Aggregates DIR and writes campaign.json, report.md and the figures there, and the report
// (with its figures beside it) also to `report` when given. `command` is quoted as the way to
// regenerate the report.
CampaignResult finish_campaign(const CampaignConfig& campaign, const std::filesystem::path& dir,
                               const std::string& command,
                               const std::optional<std::filesystem::path>& report = std::nullopt);

}  // namespace hilstation::daemon
