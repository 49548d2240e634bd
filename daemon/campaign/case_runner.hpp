#pragma once
// Running one case: its case.toml written from the campaign, then `hilstation simulate` on it in
// a child process (a case that crashes takes only itself down), watched against the campaign's
// timeout, its stderr kept. The child is a fork of this process calling the simulate command's
// code: a fresh hilstation spends 0.18 s loading its 250 shared libraries (mostly OpenCV's
// codecs), far longer than a 60 s RWA case takes to simulate. With `simulator` set, the child
// execs that binary's `simulate` instead (another build, or a test's stand-in). Every case that ran leaves DIR/cases/NNNNN/outcome.json, written
// last and atomically: a case directory without one is a case still to run (--resume).
//
//   status "ok"       the session ran to its end or to a safe stop: summary.json holds its figures
//   status "failed"   simulate refused or failed (exit code and message in stderr)
//   status "crashed"  killed by a signal it did not ask for (SIGSEGV, SIGABRT, ...)
//   status "timeout"  still running after campaign.case_timeout_s: killed

#include <atomic>
#include <filesystem>
#include <functional>
#include <mutex>
#include <optional>
#include <string>

#include "daemon/campaign/campaign_config.hpp"

namespace hilstation::daemon {

struct CaseOutcome {
  int index = 0;
  std::string status;  // ok, failed, crashed, timeout
  std::optional<int> exit_code;
  std::optional<std::string> signal;  // "SIGSEGV"
  std::string stderr_text;            // the last few kB of the case's stderr
  double wall_s = 0.0;
};

// `hilstation simulate CASE_TOML --out DIR --quiet` as a call (the CLI provides it): exit code.
using SimulateCall =
    std::function<int(const std::filesystem::path& case_toml, const std::filesystem::path& out_dir)>;

struct CaseRunOptions {
  std::filesystem::path out_dir;  // the campaign directory
  SimulateCall simulate;          // run in a fork of this process ...
  std::filesystem::path simulator;  // ... or, when set, exec this hilstation binary
  // Set by the engine on Ctrl-C: a running case is stopped and records no outcome, so that
  // --resume runs it again.
  const std::atomic<bool>* stop = nullptr;
};

// The engine's turn: every thread of an engine that forks cases holds it, except while it waits
// for its case's child (run_campaign_case lets it go for that wait only). So a fork never finds
// another thread of the engine inside malloc, a stdio stream or the sanitizer's allocator: a
// child forked then would wait for ever on that thread's lock at its first allocation (seen
// under ASan at --jobs 2: GCC 12's runtime takes no allocator lock around fork, glibc's malloc
// does).
[[nodiscard]] std::mutex& campaign_engine_mutex();

[[nodiscard]] std::filesystem::path case_directory(const std::filesystem::path& out_dir, int index);

// Runs case `index`; nullopt when stopped through options.stop. Throws std::runtime_error when
// the case directory cannot be written or the child cannot be started. `turn` holds
// campaign_engine_mutex(), and holds it again on return.
std::optional<CaseOutcome> run_campaign_case(const CampaignConfig& campaign, int index,
                                             const CaseRunOptions& options,
                                             std::unique_lock<std::mutex>& turn);

// The outcome.json of a case directory, nullopt when the case has not run.
[[nodiscard]] std::optional<CaseOutcome> read_case_outcome(const std::filesystem::path& case_dir);

}  // namespace hilstation::daemon
