#include "daemon/campaign/campaign_directory.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>

#include "daemon/campaign/campaign_report.hpp"
#include "daemon/campaign/case_runner.hpp"

namespace hilstation::daemon {

namespace {

std::string text_of(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void write_text(const std::filesystem::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::binary);
  out << text;
  if (!out.flush()) throw std::runtime_error("cannot write " + file.string());
}

// The campaign file without its [slurm] table, and without blank lines (the table's absence
// leaves one). Where the cases run is no part of what they are: a resume may raise the time
// limit or change the partition after Slurm ended tasks.
std::string without_slurm_table(const std::string& text) {
  std::istringstream lines(text);
  std::string kept;
  bool in_slurm = false;
  for (std::string line; std::getline(lines, line);) {
    const auto start = line.find_first_not_of(" \t\r");
    if (start == std::string::npos) continue;
    if (line[start] == '[') in_slurm = line.compare(start, 7, "[slurm]") == 0;
    if (!in_slurm) kept += line + "\n";
  }
  return kept;
}

}  // namespace

void prepare_campaign_directory(const CampaignConfig& campaign, const std::filesystem::path& dir,
                                bool resume) {
  const std::filesystem::path copy = dir / "campaign.toml";
  const std::string file = text_of(campaign.source);
  const std::string cases = std::to_string(campaign.cases) + "\n";
  if (std::filesystem::exists(copy)) {
    if (!resume) {
      throw std::runtime_error(dir.string() + " already holds a campaign: --resume to run its "
                               "missing cases, or choose another --out");
    }
    if (without_slurm_table(text_of(copy)) != without_slurm_table(file)) {
      throw std::runtime_error(campaign.source.string() + " is not the campaign file " +
                               dir.string() + " was started with (" + copy.string() + ")");
    }
    if (const std::string started = text_of(dir / "cases.txt"); started != cases) {
      throw std::runtime_error(dir.string() + " was started with " +
                               started.substr(0, started.find('\n')) + " cases, not " +
                               std::to_string(campaign.cases) + ": resume with the same --cases");
    }
    return;
  }
  if (resume) {
    throw std::runtime_error(dir.string() + " holds no campaign to resume (no campaign.toml)");
  }
  std::filesystem::create_directories(dir / "cases");
  write_text(copy, file);
  write_text(dir / "cases.txt", cases);
}

std::vector<int> cases_to_run(const CampaignConfig& campaign, const std::filesystem::path& dir,
                              bool resume) {
  std::vector<int> cases;
  for (int i = 0; i < campaign.cases; ++i) {
    // A summary without an "ok" outcome is a case stopped between the two: run it again.
    const auto outcome = resume ? read_case_outcome(case_directory(dir, i)) : std::nullopt;
    if (!outcome || outcome->status != "ok") {
      cases.push_back(i);
    }
  }
  return cases;
}

CampaignResult finish_campaign(const CampaignConfig& campaign, const std::filesystem::path& dir,
                               const std::string& command,
                               const std::optional<std::filesystem::path>& report) {
  CampaignResult result = aggregate_campaign(campaign, dir);
  write_text(dir / "campaign.json", campaign_json(campaign, result).dump(2) + "\n");
  write_campaign_report(campaign, result,
                        {.report = dir / "report.md", .figure_prefix = dir / "", .command = command});
  if (report) {
    const std::filesystem::path prefix =
        report->parent_path() / (report->stem().string() + "-");
    write_campaign_report(campaign, result,
                          {.report = *report, .figure_prefix = prefix, .command = command});
  }
  return result;
}

}  // namespace hilstation::daemon
