#pragma once
// The `hilstation` process as the e2e tests drive it (HILSTATION_BINARY): spawn, wait, signal,
// and read what a session leaves in its run directory.

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

// Sessions that judge control performance in real time (settling, tail error over 25-60 s)
// belong to the plain suite; under ASan the short safety sessions drive the same daemon and
// emulator code for memory errors in a fraction of the time.
#if defined(__SANITIZE_ADDRESS__)
#define SKIP_CONTROL_PERFORMANCE_UNDER_ASAN() \
  GTEST_SKIP() << "real-time control performance: judged in the plain suite"
#else
#define SKIP_CONTROL_PERFORMANCE_UNDER_ASAN() (void)0
#endif

namespace hilstation::test {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

class DaemonProcess {
 public:
  // `stderr_file`: the process's standard error goes there (e.g. to read the console's URL).
  explicit DaemonProcess(const std::vector<std::string>& args, const fs::path& stderr_file = {}) {
    std::vector<std::string> storage{HILSTATION_BINARY};
    storage.insert(storage.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : storage) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
    if (!stderr_file.empty()) {
      posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, stderr_file.c_str(),
                                       O_WRONLY | O_CREAT | O_TRUNC, 0644);
    }
    EXPECT_EQ(posix_spawn(&pid_, HILSTATION_BINARY, &actions, nullptr, argv.data(), environ), 0);
    posix_spawn_file_actions_destroy(&actions);
  }
  ~DaemonProcess() {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  // Exit code (128 + signal for a signal death); -1 on timeout.
  int wait(std::chrono::seconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
      std::this_thread::sleep_for(50ms);
    }
    return -1;
  }
  void signal(int s) const { kill(pid_, s); }
  [[nodiscard]] pid_t pid() const noexcept { return pid_; }

 private:
  pid_t pid_ = -1;
};

inline nlohmann::json read_summary(const fs::path& dir) {
  std::ifstream in(dir / "summary.json");
  EXPECT_TRUE(in.good()) << "no summary.json in " << dir;
  nlohmann::json j;
  if (in.good()) in >> j;
  return j;
}

// Session time of the last telemetry row (the CSV is flushed while the session runs).
inline double last_telemetry_time_s(const fs::path& dir) {
  std::ifstream in(dir / "telemetry.csv");
  std::string line, last;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    if (!line.empty()) last = line;
  }
  return last.empty() ? -1.0 : std::stod(last.substr(0, last.find(',')));
}

inline bool wait_for_telemetry(const fs::path& dir, double t_s, std::chrono::seconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (fs::exists(dir / "telemetry.csv") && last_telemetry_time_s(dir) >= t_s) return true;
    std::this_thread::sleep_for(100ms);
  }
  return false;
}

inline int run_session(const std::vector<std::string>& args, std::chrono::seconds timeout = 120s) {
  DaemonProcess daemon(args);
  return daemon.wait(timeout);
}

// dir/name.toml holding toml (dir created).
inline fs::path write_session_file(const fs::path& dir, const std::string& name, const std::string& toml) {
  fs::create_directories(dir);
  const fs::path file = dir / (name + ".toml");
  std::ofstream(file) << toml;
  return file;
}


}  // namespace hilstation::test
