#pragma once
// What every session does the same way around its control cycle (daemon/session/session_runner
// runs them in order): the run directory, the daemon log, SIGINT/SIGTERM as a stop request, the
// progress line, and the value of a controller factory's result.

#include <atomic>
#include <csignal>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>

#include <spdlog/logger.h>

#include "controllers/common/controller_types.hpp"

namespace hilstation::daemon {

enum class SessionMode {
  Hil,       // a real board, or the emulator process behind a pty (--emulate)
  Simulate,  // the board(s) emulated in process, manual clock, faster than real time
};

// out_dir, or runs/<name>-<UTC time> when it is empty; created, with the session file copied
// in as config.toml and `effective_config` (every key as the session runs it, after the
// command line's overrides: `run`/`simulate` take it back) written as effective-config.toml.
std::filesystem::path prepare_run_directory(const std::filesystem::path& out_dir,
                                            const std::string& name,
                                            const std::filesystem::path& source,
                                            const std::string& effective_config);

// Warnings and errors on stderr, everything from info up in DIR/daemon.log.
std::shared_ptr<spdlog::logger> make_session_logger(const std::filesystem::path& dir);

// SIGINT and SIGTERM become a stop request for as long as the object lives (the previous
// handlers come back afterwards). One at a time: the flag is process-wide, as signals are.
class StopSignals {
 public:
  StopSignals();
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

  // The flag the scheduler and every wait loop poll.
  [[nodiscard]] static std::atomic<bool>& flag() noexcept;
  [[nodiscard]] static int signal_number() noexcept;  // 0 if no signal arrived

 private:
  struct sigaction old_int_ {};
  struct sigaction old_term_ {};
};

// A progress line on stderr while a session runs: updated in place every 0.5 s on a terminal,
// one line per 5 s of session time in a log. poll() writes the text and the session time of
// the newest record and returns false when there is nothing new yet.
class ProgressLine {
 public:
  using Poll = std::function<bool(std::string& text, double& t_s)>;
  explicit ProgressLine(Poll poll);
  ~ProgressLine();  // stops the thread and ends the line
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

 private:
  std::atomic<bool> done_{false};
  std::thread thread_;
};

// The value of a controller factory's result, or std::runtime_error "WHAT: reason".
template <class T>
T value_or_throw(controllers::Result<T> result, const char* what) {
  if (!result) {
    throw std::runtime_error(std::string(what) + ": " + std::string(controllers::to_string(result.error())));
  }
  return std::move(result).value();
}

}  // namespace hilstation::daemon
