#pragma once
// The local engine: up to `jobs` cases at once on this machine, each its own `hilstation
// simulate` child (daemon/campaign/case_runner.hpp), started and awaited by one thread.

#include <atomic>
#include <filesystem>
#include <vector>

#include "daemon/campaign/campaign_config.hpp"
#include "daemon/campaign/case_runner.hpp"

namespace hilstation::daemon {

struct LocalCampaign {
  const CampaignConfig* campaign = nullptr;
  std::filesystem::path out_dir;
  SimulateCall simulate;            // how a case runs (daemon/campaign/case_runner.hpp) ...
  std::filesystem::path simulator;  // ... or the binary it execs, when set
  std::vector<int> cases;           // indices to run
  int jobs = 1;
  bool progress = true;
};

// Runs the cases in the list's order; when `stop` is set (Ctrl-C) the running cases are killed
// without an outcome and no new one starts. Returns how many of the list got no outcome (0: all
// ran). Throws CaseRun's errors, the running cases killed first.
int run_local_campaign(const LocalCampaign& run, const std::atomic<bool>& stop);

}  // namespace hilstation::daemon
