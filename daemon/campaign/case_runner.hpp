#pragma once
// Running one case: its case.toml written from the campaign, then `hilstation simulate` on it in
// a child process (a case that crashes takes only itself down), watched against the campaign's
// timeout, its stderr kept. The child is a fork of this process calling the simulate command's
// code: a fresh hilstation spends 0.18 s loading its 250 shared libraries (mostly OpenCV's
// codecs), far longer than a 60 s RWA case takes to simulate. With `simulator` set, the child
// execs that binary's `simulate` instead (another build, or a test's stand-in). Every case that
// ran leaves DIR/cases/NNNNN/outcome.json, written last and atomically: a case directory without
// one is a case still to run (--resume).
//
//   status "ok"       the session ran to its end or to a safe stop: summary.json holds its figures
//   status "failed"   simulate refused or failed (exit code and message in stderr)
//   status "crashed"  killed by a signal it did not ask for (SIGSEGV, SIGABRT, ...)
//   status "timeout"  still running after campaign.case_timeout_s: killed

#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <functional>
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
};

[[nodiscard]] std::filesystem::path case_directory(const std::filesystem::path& out_dir, int index);

// One case from its start to its outcome. The child is forked by the engine's only thread: a
// fork from a process with other threads can copy a lock one of them holds (an allocator's, a
// stdio stream's, the sanitizer's), and the child then waits for it for ever at its first
// allocation (seen under ASan at --jobs 2, when a fork met a thread that was starting).
class CaseRun {
 public:
  // Writes the case's case.toml and starts its child. Throws std::runtime_error when the case
  // directory cannot be written or the child cannot be started.
  CaseRun(const CampaignConfig& campaign, int index, const CaseRunOptions& options);
  ~CaseRun();  // a child still running is killed and reaped, and the case gets no outcome
  CaseRun(const CaseRun&) = delete;
  CaseRun& operator=(const CaseRun&) = delete;

  // Readable (poll) once the child has ended.
  [[nodiscard]] int pidfd() const noexcept { return pidfd_; }
  // When the case is killed as "timeout" (campaign.case_timeout_s after its start).
  [[nodiscard]] std::chrono::steady_clock::time_point deadline() const noexcept {
    return deadline_;
  }

  // Reaps the child (waiting for it, unless `timed_out`: then it is killed first) and writes
  // the case's outcome.json, which it returns.
  CaseOutcome finish(bool timed_out);

 private:
  int reap();  // the child's wait status
  int index_;
  std::filesystem::path dir_;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point deadline_;
  pid_t pid_ = -1;  // -1 once reaped
  int pidfd_ = -1;
};

// The outcome.json of a case directory, nullopt when the case has not run.
[[nodiscard]] std::optional<CaseOutcome> read_case_outcome(const std::filesystem::path& case_dir);

}  // namespace hilstation::daemon
