// `hilstation campaign FILE --out DIR`: runs a fault campaign's cases (local pool or Slurm job
// array), then aggregates them into campaign.json, report.md and the figures (docs/campaigns.md).

#include <signal.h>

#include <atomic>
#include <charconv>
#include <cstdio>
#include <memory>
#include <numeric>
#include <thread>

#include "daemon/campaign/campaign_directory.hpp"
#include "daemon/campaign/local_engine.hpp"
#include "daemon/campaign/slurm_engine.hpp"
#include "daemon/cli/commands.hpp"
#include "daemon/cli/installed_files.hpp"

namespace hilstation::daemon {

namespace {

std::atomic<bool> g_campaign_stop{false};

extern "C" void on_campaign_stop(int) { g_campaign_stop = true; }

struct CampaignOptions {
  std::string file;
  std::string out;
  std::string engine = "local";
  int jobs = 0;
  bool resume = false;
  int cases = 0;
  std::string case_range;
  bool aggregate_only = false;
  bool dry_run = false;
  std::string report;
  std::string simulator;
};

// "7" or "7-12" -> [first, last].
std::pair<int, int> case_range(const std::string& text, int cases) {
  int first = 0, last = 0;
  const char* end = text.data() + text.size();
  std::from_chars_result r = std::from_chars(text.data(), end, first);
  last = first;
  if (r.ec == std::errc() && r.ptr != end && *r.ptr == '-') r = std::from_chars(r.ptr + 1, end, last);
  if (r.ec != std::errc() || r.ptr != end || first < 0 || last < first || last >= cases) {
    throw std::invalid_argument("--case " + text + ": expected FIRST or FIRST-LAST within 0-" +
                                std::to_string(cases - 1));
  }
  return {first, last};
}

std::string rerun_command(const CampaignOptions& o) {
  return "hilstation campaign " + o.file + " --out " + o.out +
         (o.cases > 0 ? " --cases " + std::to_string(o.cases) : "") +
         (o.report.empty() ? "" : " --report " + o.report);
}

int run_campaign(const CampaignOptions& o) {
  CampaignConfig campaign = load_campaign_config(o.file);
  if (o.cases > 0) campaign.cases = o.cases;
  const std::filesystem::path dir = std::filesystem::absolute(o.out);
  const std::filesystem::path simulator = o.simulator;
  if (!o.case_range.empty()) {  // one task of an engine: run the cases, record their outcomes
    const auto [first, last] = case_range(o.case_range, campaign.cases);
    std::vector<int> cases(static_cast<std::size_t>(last - first + 1));
    std::iota(cases.begin(), cases.end(), first);
    (void)run_local_campaign({.campaign = &campaign,
                              .out_dir = dir,
                              .simulate = simulate_session_file,
                              .simulator = simulator,
                              .cases = cases,
                              .jobs = 1,
                              .progress = false},
                             g_campaign_stop);
    return 0;
  }
  const std::optional<std::filesystem::path> report =
      o.report.empty() ? std::nullopt : std::optional<std::filesystem::path>(o.report);
  if (o.aggregate_only) {
    finish_campaign(campaign, dir, rerun_command(o), report);
    std::fprintf(stderr, "campaign %s: aggregated into %s\n", campaign.name.c_str(),
                 (dir / "campaign.json").c_str());
    return 0;
  }
  const int jobs = o.jobs > 0 ? o.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  // The Slurm engine (daemon/campaign/slurm_engine.hpp): the same cases as one job array.
  const auto slurm_run = [&](std::vector<int> cases, bool dry_run) {
    return SlurmCampaign{.campaign = &campaign, .out_dir = dir, .hilstation = self_binary(),
                         .simulator = simulator, .cases = std::move(cases), .jobs = jobs,
                         .dry_run = dry_run};
  };
  if (o.engine == "slurm" && o.dry_run) {  // the script only: nothing written, nothing submitted
    return run_slurm_campaign(slurm_run(cases_to_run(campaign, dir, o.resume), true), g_campaign_stop);
  }
  // A cluster that cannot take the job is refused before DIR holds a campaign to --resume.
  if (o.engine == "slurm") check_slurm_submission(slurm_run(cases_to_run(campaign, dir, o.resume), false));
  prepare_campaign_directory(campaign, dir, o.resume);
  const std::vector<int> cases = cases_to_run(campaign, dir, o.resume);
  struct sigaction action {}, old_int {}, old_term {};
  action.sa_handler = on_campaign_stop;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, &old_int);
  sigaction(SIGTERM, &action, &old_term);
  const int not_run = o.engine == "slurm"
                          ? run_slurm_campaign(slurm_run(cases, false), g_campaign_stop)
                          : run_local_campaign({.campaign = &campaign,
                                                .out_dir = dir,
                                                .simulate = simulate_session_file,
                                                .simulator = simulator,
                                                .cases = cases,
                                                .jobs = jobs},
                                               g_campaign_stop);
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);
  if (not_run > 0 && !g_campaign_stop) {  // Slurm ended tasks before their cases did (listed)
    std::fprintf(stderr, "campaign %s: %d of %zu cases have no outcome, so no aggregate yet; "
                 "`--resume` runs them (or `--aggregate` reports without them)\n",
                 campaign.name.c_str(), not_run, cases.size());
    return 1;
  }
  if (not_run > 0) {
    std::fprintf(stderr, "campaign %s: stopped, %d of %zu cases not run; `--resume` runs them\n",
                 campaign.name.c_str(), not_run, cases.size());
    return 130;
  }
  const CampaignResult result = finish_campaign(campaign, dir, rerun_command(o), report);
  std::fprintf(stderr, "campaign %s: %d of %d passed (%.1f %%); %s\n", campaign.name.c_str(),
               result.overall.passes, result.overall.cases, 100.0 * result.overall.rate,
               (dir / "report.md").c_str());
  return 0;
}

}  // namespace

void add_campaign_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<CampaignOptions>();
  auto* cmd = app.add_subcommand(
      "campaign", "Run a fault campaign: many randomized simulate cases, on this machine or a "
                  "Slurm cluster, and the envelope they measure (campaign.json, report.md)");
  cmd->add_option("file", o->file, "Campaign file, e.g. config/campaign_rwa_wheel_faults.toml")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", o->out, "Campaign directory")->required();
  cmd->add_option("--engine", o->engine, "Where the cases run: local (a pool here) or slurm")
      ->check(CLI::IsMember({"local", "slurm"}))
      ->capture_default_str();
  cmd->add_option("--jobs", o->jobs, "Cases at once (local: default the cores; slurm: the "
                                     "array's %K unless slurm.max_parallel)")
      ->check(CLI::Range(1, 4096));
  cmd->add_flag("--resume", o->resume, "Run only the cases of --out that have not ended \"ok\" (never run, stopped, failed, crashed)");
  cmd->add_option("--cases", o->cases, "Number of cases (overrides campaign.cases)")
      ->check(CLI::Range(1, 1000000));
  cmd->add_option("--case", o->case_range,
                  "Run case FIRST or cases FIRST-LAST only and record their outcomes (what a "
                  "Slurm task runs); no aggregate");
  cmd->add_flag("--aggregate", o->aggregate_only,
                "Aggregate the cases --out holds (campaign.json, report.md) without running any");
  cmd->add_flag("--dry-run", o->dry_run, "slurm: print the job script, submit nothing");
  cmd->add_option("--report", o->report,
                  "Also write the report here, its figures beside it (e.g. "
                  "docs/results-campaign-rwa.md)");
  cmd->add_option("--simulator", o->simulator,
                  "Run each case by exec'ing this hilstation binary's simulate (default: a fork "
                  "of this process, which spares each case the binary's 0.2 s start)")
      ->check(CLI::ExistingFile);
  cmd->callback([o, &exit_code] {
    if (o->dry_run && o->engine != "slurm") throw std::invalid_argument("--dry-run is for --engine slurm");
    exit_code = run_campaign(*o);
  });
}

}  // namespace hilstation::daemon
