#include "daemon/campaign/local_engine.hpp"

#include <algorithm>
#include <exception>
#include <mutex>
#include <thread>

#include "daemon/campaign/campaign_progress.hpp"
#include "daemon/campaign/case_runner.hpp"

namespace hilstation::daemon {

int run_local_campaign(const LocalCampaign& run, const std::atomic<bool>& stop) {
  std::atomic<std::size_t> next{0};
  std::atomic<bool> halt{false};  // stop, or a worker's error
  int done = 0, not_ok = 0;       // with the exception, under the engine's turn
  std::exception_ptr error;
  CampaignProgress progress(run.campaign->name, static_cast<int>(run.cases.size()), run.progress);
  const CaseRunOptions options{
      .out_dir = run.out_dir, .simulate = run.simulate, .simulator = run.simulator, .stop = &halt};

  // A worker holds the engine's turn but while its case runs (campaign_engine_mutex).
  const auto worker = [&] {
    std::unique_lock turn(campaign_engine_mutex());
    for (std::size_t i = next++; i < run.cases.size() && !halt; i = next++) {
      try {
        const auto outcome = run_campaign_case(*run.campaign, run.cases[i], options, turn);
        if (!outcome) continue;
        ++done;
        if (outcome->status != "ok") ++not_ok;
        progress.update(done, not_ok);
      } catch (...) {
        if (!turn.owns_lock()) turn.lock();
        if (!error) error = std::current_exception();
        halt = true;
      }
    }
  };
  {
    std::vector<std::jthread> pool;
    const int jobs = std::clamp(run.jobs, 1, static_cast<int>(std::max<std::size_t>(1, run.cases.size())));
    // The watcher only sleeps and reads flags: it needs no turn. The stop flag of the caller
    // reaches the cases through `halt`.
    std::jthread watcher;
    {
      const std::lock_guard starting(campaign_engine_mutex());  // no fork while threads start
      for (int j = 0; j < jobs; ++j) pool.emplace_back(worker);
      watcher = std::jthread([&](std::stop_token token) {
        while (!token.stop_requested() && !halt) {
          if (stop) halt = true;
          std::this_thread::sleep_for(std::chrono::milliseconds(50));
        }
      });
    }
    for (auto& t : pool) t.join();
    watcher.request_stop();
  }
  if (error) std::rethrow_exception(error);
  if (!halt) progress.finish(done, not_ok);  // a stopped campaign says so itself, not "took"
  return static_cast<int>(run.cases.size()) - done;
}

}  // namespace hilstation::daemon
