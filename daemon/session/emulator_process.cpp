#include "daemon/session/emulator_process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstring>
#include <stdexcept>
#include <thread>

extern char** environ;

namespace hilstation::daemon {

EmulatorArguments::EmulatorArguments(std::string_view board, std::uint8_t board_id,
                                     std::uint32_t baud_Bd, const RadioOptions& radio)
    : EmulatorArguments(board, baud_Bd, radio) {
  add("--board-id", board_id).add("--watchdog-ms", radio.watchdog_ms);
}

EmulatorArguments::EmulatorArguments(std::string_view board, std::uint32_t baud_Bd,
                                     const RadioOptions& radio) {
  args_ = {"emulate", std::string(board)};
  add("--baud", baud_Bd);
  add("--latency-ms", radio.latency_ms).add("--jitter-ms", radio.jitter_ms);
  add("--loss", radio.loss).add("--corrupt", radio.corrupt);
  add("--seed", std::to_string(radio.seed));
}

EmulatorArguments& EmulatorArguments::add(std::string_view flag, double value) {
  char text[32];
  const auto [end, ec] = std::to_chars(text, text + sizeof text, value);  // shortest exact form
  return add(flag, std::string_view(text, ec == std::errc{} ? end : text));
}

EmulatorArguments& EmulatorArguments::add(std::string_view flag, std::string_view value) {
  args_.emplace_back(flag);
  args_.emplace_back(value);
  return *this;
}

std::vector<std::string> EmulatorArguments::with_faults(const std::vector<std::string>& faults) const {
  std::vector<std::string> args = args_;
  for (const auto& f : faults) args.insert(args.end(), {"--fault", f});
  return args;
}

EmulatorProcess::EmulatorProcess(const std::filesystem::path& binary,
                                 const std::vector<std::string>& args,
                                 const std::filesystem::path& log_file,
                                 std::chrono::milliseconds timeout) {
  int out[2];
  if (pipe2(out, O_CLOEXEC) != 0) {
    throw std::runtime_error(std::string("emulator: pipe: ") + std::strerror(errno));
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, out[1], STDOUT_FILENO);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, log_file.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addclosefrom_np(&actions, 3);  // no daemon log or pty fd leaks in
  std::vector<std::string> argv_storage{binary.string()};
  argv_storage.insert(argv_storage.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_storage) argv.push_back(a.data());
  argv.push_back(nullptr);
  // Its own process group: a Ctrl-C at the terminal reaches the daemon only, which then stops
  // the board with 0 V acknowledged before it closes the pty (the emulator's cue to exit).
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETPGROUP);
  posix_spawnattr_setpgroup(&attributes, 0);
  const int rc = posix_spawn(&pid_, binary.c_str(), &actions, &attributes, argv.data(), environ);
  posix_spawnattr_destroy(&attributes);
  posix_spawn_file_actions_destroy(&actions);
  close(out[1]);
  if (rc != 0) {
    close(out[0]);
    throw std::runtime_error("emulator: cannot start " + binary.string() + ": " +
                             std::strerror(rc));
  }
  std::string line;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (line.find('\n') == std::string::npos) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    pollfd pfd{.fd = out[0], .events = POLLIN, .revents = 0};
    if (left.count() <= 0 || poll(&pfd, 1, static_cast<int>(left.count())) <= 0) break;
    char buffer[256];
    const ssize_t n = read(out[0], buffer, sizeof buffer);
    if (n <= 0) break;
    line.append(buffer, static_cast<std::size_t>(n));
  }
  close(out[0]);
  const auto newline = line.find('\n');
  if (newline == std::string::npos || line.rfind("pty ", 0) != 0) {
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
    pid_ = -1;
    throw std::runtime_error("emulator did not report its pty within " +
                             std::to_string(timeout.count()) + " ms (see " + log_file.string() +
                             ")");
  }
  pty_path_ = line.substr(4, newline - 4);
  const std::string rest = line.substr(newline + 1);
  const auto camera_end = rest.find('\n');
  if (rest.rfind("camera ", 0) == 0 && camera_end != std::string::npos) {
    camera_url_ = rest.substr(7, camera_end - 7);
  }
}

int EmulatorProcess::wait_for_exit(std::chrono::milliseconds timeout) {
  if (pid_ < 0) return exit_status_;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (true) {
    int status = 0;
    const pid_t r = waitpid(pid_, &status, WNOHANG);
    if (r == pid_) {
      exit_status_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      pid_ = -1;
      return exit_status_;
    }
    if (r < 0 || std::chrono::steady_clock::now() >= deadline) return -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

EmulatorProcess::~EmulatorProcess() {
  if (pid_ < 0) return;
  if (wait_for_exit(std::chrono::milliseconds(2000)) >= 0) return;
  kill(pid_, SIGTERM);
  if (wait_for_exit(std::chrono::milliseconds(1000)) >= 0) return;
  kill(pid_, SIGKILL);
  waitpid(pid_, nullptr, 0);
}

}  // namespace hilstation::daemon
