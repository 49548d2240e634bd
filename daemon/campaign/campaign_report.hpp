#pragma once
// The campaign's report.md and figures, from its aggregate alone: every number and every
// sentence that compares is computed here from the cases, so a rerun with other results
// writes another report. Figures: the envelope map per wheel layout (fault size against onset,
// pass or fail per case, a panel per law and fault kind), the pass rate per stratum with its
// Wilson interval, and the distribution of settling times per law.

#include <filesystem>
#include <string>
#include <vector>

#include "daemon/campaign/campaign_aggregate.hpp"

namespace hilstation::daemon {

struct CampaignReportFiles {
  std::filesystem::path report;       // the markdown file
  // Each PNG is this path with the figure's name appended ("DIR/" -> DIR/settling.png,
  // "docs/results-campaign-rwa-" -> docs/results-campaign-rwa-settling.png), linked relative
  // to the report's folder.
  std::filesystem::path figure_prefix;
  std::string command;                // the command that reruns it, quoted in the report
};

// Writes the report and its figures; returns the figure files written. Throws
// std::runtime_error when a file cannot be written.
std::vector<std::filesystem::path> write_campaign_report(const CampaignConfig& campaign,
                                                         const CampaignResult& result,
                                                         const CampaignReportFiles& files);

}  // namespace hilstation::daemon
