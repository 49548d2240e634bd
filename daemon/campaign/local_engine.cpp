#include "daemon/campaign/local_engine.hpp"

#include <poll.h>

#include <algorithm>
#include <memory>

#include "daemon/campaign/campaign_progress.hpp"

namespace hilstation::daemon {

namespace {

// How often a wait looks at the stop flag when no case ends (a signal also ends the poll).
constexpr auto kStopCheck = std::chrono::milliseconds(100);

// The poll timeout until the first deadline of `running`, at most kStopCheck; rounded up, as a
// truncated 0.9 ms would end the wait before the deadline.
int wait_ms(const std::vector<std::unique_ptr<CaseRun>>& running) {
  auto wait = std::chrono::steady_clock::duration(kStopCheck);
  const auto now = std::chrono::steady_clock::now();
  for (const auto& r : running) wait = std::min(wait, r->deadline() - now);
  return static_cast<int>(
      std::max<long>(0, std::chrono::ceil<std::chrono::milliseconds>(wait).count()));
}

}  // namespace

int run_local_campaign(const LocalCampaign& run, const std::atomic<bool>& stop) {
  CampaignProgress progress(run.campaign->name, static_cast<int>(run.cases.size()), run.progress);
  const CaseRunOptions options{
      .out_dir = run.out_dir, .simulate = run.simulate, .simulator = run.simulator};
  const std::size_t jobs = static_cast<std::size_t>(std::max(1, run.jobs));
  std::vector<std::unique_ptr<CaseRun>> running;  // destroyed (killed, no outcome) on a throw
  std::vector<pollfd> ends;
  std::size_t next = 0;
  int done = 0, not_ok = 0;
  while (!stop) {
    while (running.size() < jobs && next < run.cases.size()) {
      running.push_back(std::make_unique<CaseRun>(*run.campaign, run.cases[next++], options));
    }
    if (running.empty()) break;
    ends.clear();
    for (const auto& r : running) {
      ends.push_back({.fd = r->pidfd(), .events = POLLIN, .revents = 0});
    }
    // EINTR: a signal, maybe the Ctrl-C that sets `stop`.
    if (poll(ends.data(), ends.size(), wait_ms(running)) < 0) continue;
    const auto now = std::chrono::steady_clock::now();
    std::size_t kept = 0;
    for (std::size_t i = 0; i < running.size(); ++i) {
      const bool ended = ends[i].revents != 0;
      if (!ended && now < running[i]->deadline()) {
        running[kept++] = std::move(running[i]);
        continue;
      }
      const CaseOutcome outcome = running[i]->finish(!ended);
      ++done;
      if (outcome.status != "ok") ++not_ok;
      progress.update(done, not_ok);
    }
    running.resize(kept);
  }
  // Stopped: `running` kills its cases as it goes, without an outcome (--resume reruns them).
  if (!stop) progress.finish(done, not_ok);  // a stopped campaign says so itself, not "took"
  return static_cast<int>(run.cases.size()) - done;
}

}  // namespace hilstation::daemon
