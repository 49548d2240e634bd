#pragma once
// Starts `hilstation emulate ...` as a child process (--emulate) and learns its pty from the
// first stdout line ("pty /dev/pts/N") and, from a child with a camera (`emulate safe`), the
// camera's URL from the second ("camera http://127.0.0.1:PORT/stream.mjpg"). A child prints
// both lines with one flush, so they arrive together; a child without a camera prints one. The
// child is a separate process on purpose: the session then exercises the real driver path, and a
// daemon killed with SIGKILL leaves a board that notices the silence and zeroes its wheels
// through its own watchdog. EmulatorArguments builds the child's command line from the
// session's settings, the way `hilstation emulate` reads it (daemon/cli/emulate_process).

#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "daemon/emulator/radio_options.hpp"

namespace hilstation::daemon {

// `emulate BOARD --board-id --baud` and the radio options every board takes; then the board's
// own options, and the board-side faults last.
class EmulatorArguments {
 public:
  EmulatorArguments(std::string_view board, std::uint8_t board_id, std::uint32_t baud_Bd,
                    const RadioOptions& radio);
  // The radio options only: for a board whose id and watchdog are its firmware's (--firmware).
  EmulatorArguments(std::string_view board, std::uint32_t baud_Bd, const RadioOptions& radio);
  // "--flag VALUE", a number in its shortest form that reads back exactly.
  EmulatorArguments& add(std::string_view flag, double value);
  EmulatorArguments& add(std::string_view flag, std::string_view value);
  // One --fault per spec, then the finished command line.
  [[nodiscard]] std::vector<std::string> with_faults(const std::vector<std::string>& faults) const;

 private:
  std::vector<std::string> args_;
};

class EmulatorProcess {
 public:
  // Throws std::runtime_error if the child cannot start or prints no pty within `timeout`.
  // The child's stderr goes to `log_file`.
  EmulatorProcess(const std::filesystem::path& binary, const std::vector<std::string>& args,
                  const std::filesystem::path& log_file, std::chrono::milliseconds timeout);
  EmulatorProcess(const EmulatorProcess&) = delete;
  EmulatorProcess& operator=(const EmulatorProcess&) = delete;
  // Waits up to 2 s for the child to exit by itself (it does when its pty is closed), then
  // sends SIGTERM, then SIGKILL.
  ~EmulatorProcess();

  [[nodiscard]] const std::string& pty_path() const noexcept { return pty_path_; }
  // Empty for a child that printed no camera line.
  [[nodiscard]] const std::string& camera_url() const noexcept { return camera_url_; }
  [[nodiscard]] pid_t pid() const noexcept { return pid_; }
  // Exit status once the child ended (after wait_for_exit), -1 while running.
  int wait_for_exit(std::chrono::milliseconds timeout);

 private:
  pid_t pid_ = -1;
  int exit_status_ = -1;
  std::string pty_path_;
  std::string camera_url_;
};

}  // namespace hilstation::daemon
