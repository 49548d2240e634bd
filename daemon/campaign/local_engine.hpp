#pragma once
// The local engine: a pool of `jobs` workers on this machine, each taking the next case of the
// list and running it as its own `hilstation simulate` (daemon/campaign/case_runner.hpp).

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

// Runs the cases; when `stop` is set (Ctrl-C) the running cases are killed without an outcome
// and no new one starts. Returns how many of the list got no outcome (0: all ran). Rethrows the
// first error a worker met (after the others have stopped).
int run_local_campaign(const LocalCampaign& run, const std::atomic<bool>& stop);

}  // namespace hilstation::daemon
