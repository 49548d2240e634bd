// End-to-end: the real `hilstation emulate rwa` process, driven over its pty through the
// drivers' TtyTransport and FramedLink exactly as the daemon does. Robust on a loaded machine:
// every wait is on a condition with a generous deadline; no latency number is asserted.

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <spdlog/logger.h>
#include <spdlog/sinks/null_sink.h>
#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>

#include "drivers/framed_link.hpp"
#include "drivers/tty_transport.hpp"
#include "protocol/frame_decoder.hpp"
#include "protocol/frame_encoder.hpp"
#include "protocol/messages.hpp"
#include "support/firmware_elf.hpp"
#include "support/pty_host.hpp"

extern char** environ;

namespace hilstation {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

constexpr auto kDeadline = 30s;

// The emulator as a child process; its first stdout line arrives through a pipe.
class EmulatorProcess {
 public:
  explicit EmulatorProcess(const std::vector<std::string>& args) {
    int fds[2];
    if (::pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error("pipe2");
    stdout_read_ = fds[0];
    std::vector<std::string> argv_strings{HILSTATION_BINARY, "emulate", "rwa"};
    argv_strings.insert(argv_strings.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& s : argv_strings) argv.push_back(s.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, fds[1], STDOUT_FILENO);
    const int rc = ::posix_spawn(&pid_, HILSTATION_BINARY, &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    ::close(fds[1]);
    if (rc != 0) throw std::runtime_error("posix_spawn " HILSTATION_BINARY);
  }
  EmulatorProcess(const EmulatorProcess&) = delete;
  EmulatorProcess& operator=(const EmulatorProcess&) = delete;
  ~EmulatorProcess() {
    if (pid_ > 0 && !exit_status_) {
      ::kill(pid_, SIGTERM);
      if (!wait_exit(10s)) {
        ::kill(pid_, SIGKILL);
        (void)wait_exit(10s);
      }
    }
    if (stdout_read_ >= 0) ::close(stdout_read_);
  }

  // The first stdout line (without the newline), or nullopt at EOF or deadline.
  std::optional<std::string> first_line() {
    std::string line;
    const auto deadline = Clock::now() + kDeadline;
    while (Clock::now() < deadline) {
      pollfd pfd{stdout_read_, POLLIN, 0};
      if (::poll(&pfd, 1, 100) <= 0) continue;
      char c = 0;
      const ssize_t n = ::read(stdout_read_, &c, 1);
      if (n <= 0) return std::nullopt;
      if (c == '\n') return line;
      line += c;
    }
    return std::nullopt;
  }

  // The exit status (WEXITSTATUS, or 128 + signal) once the process has ended.
  std::optional<int> wait_exit(std::chrono::milliseconds timeout) {
    if (exit_status_) return exit_status_;
    const auto deadline = Clock::now() + timeout;
    do {
      int status = 0;
      const pid_t r = ::waitpid(pid_, &status, WNOHANG);
      if (r == pid_) {
        exit_status_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        return exit_status_;
      }
      std::this_thread::sleep_for(20ms);
    } while (Clock::now() < deadline);
    return std::nullopt;
  }

  [[nodiscard]] pid_t pid() const { return pid_; }

 private:
  pid_t pid_ = -1;
  int stdout_read_ = -1;
  std::optional<int> exit_status_;
};

// Frames received from the emulator, with waiting on a predicate.
class Inbox {
 public:
  void push(const protocol::Frame& frame) {
    {
      std::lock_guard lock(mutex_);
      frames_.push_back(frame);
    }
    cv_.notify_all();
  }
  // Waits until some frame received after index `from` satisfies pred; returns it.
  std::optional<protocol::Frame> wait_for(const std::function<bool(const protocol::Frame&)>& pred,
                                          std::size_t from = 0,
                                          std::chrono::milliseconds timeout = kDeadline) {
    std::unique_lock lock(mutex_);
    std::optional<protocol::Frame> found;
    cv_.wait_for(lock, timeout, [&] {
      for (std::size_t i = from; i < frames_.size(); ++i) {
        if (pred(frames_[i])) {
          found = frames_[i];
          return true;
        }
      }
      return false;
    });
    return found;
  }
  std::size_t size() {
    std::lock_guard lock(mutex_);
    return frames_.size();
  }
  std::vector<protocol::Frame> snapshot() {
    std::lock_guard lock(mutex_);
    return frames_;
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<protocol::Frame> frames_;
};

template <class T>
const T* as(const protocol::Frame& f) {
  return std::get_if<T>(&f.message);
}

// The daemon side, with everything the board sends in an inbox.
class Host {
 public:
  explicit Host(const std::string& pty_path)
      : link_(pty_path, 1, [this](const protocol::Frame& f) { inbox.push(f); }) {}
  std::uint16_t send(protocol::Message message) { return link_.send(std::move(message)); }
  void close() { link_.close(); }

  Inbox inbox;

 private:
  test::PtyHost link_;  // after inbox: its I/O thread pushes into it
};

protocol::WheelVoltage three_volts(float v) {
  protocol::WheelVoltage command;
  command.wheel_count = 3;
  command.voltage_V = {v, v, v, 0.0f};
  return command;
}

std::string pty_path_of(EmulatorProcess& emulator) {
  const auto line = emulator.first_line();
  EXPECT_TRUE(line.has_value()) << "no first line from the emulator";
  if (!line) return {};
  EXPECT_EQ(line->rfind("pty /dev/", 0), 0u) << *line;
  return line->substr(4);
}

// The host's hello answered by a 3-wheel board 1 (firmware 1.0.0), then arm answered by an armed
// board_status.
void hello_and_arm(Host& host) {
  host.send(protocol::Hello{
      .board_kind = protocol::BoardKind::Host, .channel_count = 0, .firmware_version = {0, 1, 0}});
  const auto hello = host.inbox.wait_for(
      [](const protocol::Frame& f) { return as<protocol::Hello>(f) != nullptr; });
  ASSERT_TRUE(hello.has_value()) << "no hello from the board";
  EXPECT_EQ(*as<protocol::Hello>(*hello),
            (protocol::Hello{.board_kind = protocol::BoardKind::WheelBoard,
                             .channel_count = 3,
                             .firmware_version = {1, 0, 0}}));
  EXPECT_EQ(hello->board_id, 1);

  host.send(protocol::Arm{.armed = true});
  ASSERT_TRUE(host.inbox.wait_for([](const protocol::Frame& f) {
    const auto* s = as<protocol::BoardStatus>(f);
    return s && (s->flags & protocol::board_flag::kArmed);
  })) << "the board did not report itself armed";
}

// The emulator's pty opened by a host that has said hello and armed the board (null, with the
// failure recorded, when it could not).
std::unique_ptr<Host> armed_host(EmulatorProcess& emulator) {
  const std::string path = pty_path_of(emulator);
  EXPECT_FALSE(path.empty());
  if (path.empty()) return nullptr;
  auto host = std::make_unique<Host>(path);
  hello_and_arm(*host);
  return host;
}

// Commands 3 V on every wheel at ~50 Hz (each seq into `sent`) until a report shows wheel 1 at
// `until_rad_s` or the deadline passes; returns wheel 1's fastest reported speed.
float spin_up(Host& host, float until_rad_s, std::set<std::uint16_t>& sent) {
  float peak_rad_s = 0.0f;
  const auto spin_deadline = Clock::now() + kDeadline;
  while (Clock::now() < spin_deadline && peak_rad_s < until_rad_s) {
    sent.insert(host.send(three_volts(3.0f)));
    std::this_thread::sleep_for(20ms);
    for (const auto& f : host.inbox.snapshot()) {
      if (const auto* r = as<protocol::WheelSpeed>(f))
        peak_rad_s = std::max(peak_rad_s, r->speed_rad_s[0]);
    }
  }
  return peak_rad_s;
}

TEST(EmulatorProcess, SpinsUpOnCommandsAndItsWatchdogZeroesTheWheelsWhenTheyStop) {
  EmulatorProcess emulator(
      {"--wheels", "3", "--report-hz", "20", "--watchdog-ms", "250", "--seed", "1"});
  const auto host = armed_host(emulator);
  if (!host || HasFatalFailure()) return;

  // Command 3 V at ~50 Hz until a report shows the wheel well spun up (steady state ~326 rad/s).
  std::set<std::uint16_t> sent;
  const float peak_rad_s = spin_up(*host, 250.0f, sent);
  ASSERT_GE(peak_rad_s, 250.0f) << "the wheel did not spin up";
  const std::uint16_t last = *sent.rbegin();
  ASSERT_TRUE(host->inbox.wait_for([last](const protocol::Frame& f) {
    const auto* r = as<protocol::WheelSpeed>(f);
    return r && r->ack_seq == last;
  })) << "the last command was never acknowledged";
  for (const auto& f : host->inbox.snapshot()) {
    if (const auto* r = as<protocol::WheelSpeed>(f)) {
      EXPECT_EQ(r->wheel_count, 3);
      if (r->ack_seq != 0 || sent.count(0)) {  // before the first command ack_seq is 0
        EXPECT_TRUE(sent.count(r->ack_seq)) << "ack_seq " << r->ack_seq << " was never sent";
      }
    }
  }

  // Stop commanding: within the watchdog time the board zeroes every wheel and says so.
  const std::size_t after_stop = host->inbox.size();
  const auto zeroed = host->inbox.wait_for(
      [](const protocol::Frame& f) {
        const auto* r = as<protocol::WheelSpeed>(f);
        if (!r) return false;
        for (int i = 0; i < 3; ++i) {
          if (!(r->status[i] & protocol::wheel_flag::kWatchdogZeroed)) return false;
        }
        return true;
      },
      after_stop);
  ASSERT_TRUE(zeroed.has_value()) << "no report with the watchdog-zeroed bit";
  const auto decayed = host->inbox.wait_for(
      [peak_rad_s](const protocol::Frame& f) {
        const auto* r = as<protocol::WheelSpeed>(f);
        return r && (r->status[0] & protocol::wheel_flag::kWatchdogZeroed) &&
               r->speed_rad_s[0] < 0.5f * peak_rad_s;
      },
      after_stop);
  ASSERT_TRUE(decayed.has_value()) << "the wheel speed did not decay after the watchdog";
  const auto status = host->inbox.wait_for(
      [](const protocol::Frame& f) {
        const auto* s = as<protocol::BoardStatus>(f);
        return s && (s->flags & protocol::board_flag::kWatchdogActive) && s->watchdog_trips >= 1;
      },
      after_stop);
  ASSERT_TRUE(status.has_value()) << "no board_status showing the watchdog trip";

  // The host closes the pty: the emulator notices, zeroes the wheels and exits 0.
  host->close();
  EXPECT_EQ(emulator.wait_exit(kDeadline), 0);
}

// The doomed host, in a forked child (no threads, plain fd I/O): arms the board, commands 3 V
// at ~50 Hz, writes 'S' to `ready_fd` once a report shows the wheel spun up, and goes on
// commanding until it is killed.
[[noreturn]] void run_doomed_host(const std::string& path, int ready_fd) {
  const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
  if (fd < 0) ::_exit(10);
  termios tio{};
  ::tcgetattr(fd, &tio);
  ::cfmakeraw(&tio);
  ::tcsetattr(fd, TCSANOW, &tio);
  const auto send = [fd](std::uint16_t seq, protocol::Message message) {
    const auto encoded =
        protocol::encode(protocol::Frame{.board_id = 1, .seq = seq, .message = std::move(message)});
    if (encoded) (void)!::write(fd, encoded->view().data(), encoded->size);
  };
  send(0, protocol::Hello{});
  send(1, protocol::Arm{.armed = true});
  protocol::FrameDecoder decoder;
  bool told = false;
  const auto give_up = Clock::now() + 2 * kDeadline;
  for (std::uint16_t seq = 2; Clock::now() < give_up; ++seq) {
    send(seq, three_volts(3.0f));
    ::usleep(20000);
    std::array<std::byte, 1024> buffer{};
    ssize_t n = 0;
    while ((n = ::read(fd, buffer.data(), buffer.size())) > 0) {
      decoder.push(std::span<const std::byte>(buffer.data(), static_cast<std::size_t>(n)),
                   [&](const protocol::Frame& f) {
                     const auto* r = as<protocol::WheelSpeed>(f);
                     if (r && r->speed_rad_s[0] > 250.0f && !told) {
                       (void)!::write(ready_fd, "S", 1);
                       told = true;
                     }
                   });
    }
  }
  ::_exit(11);
}

TEST(EmulatorProcess, AHostKilledWithSigkillLeavesTheWheelsAtZeroVolts) {
  EmulatorProcess emulator({"--stay", "--report-hz", "20", "--watchdog-ms", "250"});
  const std::string path = pty_path_of(emulator);
  ASSERT_FALSE(path.empty());
  int ready[2];
  ASSERT_EQ(::pipe2(ready, O_CLOEXEC), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) run_doomed_host(path, ready[1]);
  ::close(ready[1]);
  pollfd pfd{ready[0], POLLIN, 0};
  const bool spun_up = ::poll(&pfd, 1, static_cast<int>(kDeadline / 1ms)) == 1;
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  ::close(ready[0]);
  ASSERT_TRUE(spun_up) << "the doomed host never saw the wheel spin up";

  // A new host on the same pty (--stay) sees every wheel zeroed and the wheels coasting down,
  // whether the emulator saw the hang-up (disarmed) or only stopped hearing commands (watchdog).
  Host host(path);
  host.send(protocol::Hello{});
  const auto stopped = host.inbox.wait_for([](const protocol::Frame& f) {
    const auto* r = as<protocol::WheelSpeed>(f);
    if (!r) return false;
    for (int i = 0; i < 3; ++i) {
      if (!(r->status[i] & protocol::wheel_flag::kWatchdogZeroed)) return false;
      if (r->speed_rad_s[i] > 125.0f) return false;
    }
    return true;
  });
  ASSERT_TRUE(stopped.has_value()) << "the wheels were not zeroed after the host was killed";
  host.close();
  ::kill(emulator.pid(), SIGTERM);
  EXPECT_EQ(emulator.wait_exit(kDeadline), 0);
}

TEST(EmulatorProcess, ExitsCleanlyOnSigterm) {
  EmulatorProcess emulator({});
  ASSERT_FALSE(pty_path_of(emulator).empty());
  ::kill(emulator.pid(), SIGTERM);
  EXPECT_EQ(emulator.wait_exit(kDeadline), 0);
}

TEST(EmulatorProcess, RefusesAFaultThatIsNotForAWheelBoard) {
  EmulatorProcess emulator({"--fault", "valve1:stuck@1", "--log-level", "error"});
  EXPECT_FALSE(emulator.first_line().has_value());
  EXPECT_EQ(emulator.wait_exit(kDeadline), 2);
}

// `emulate rwa --firmware`: the ATmega2560 wheel firmware in simavr answers the host over the pty
// as the C++ board does, and spins the wheels with its PWM.
TEST(FirmwareEmulatorProcess, AnswersHelloArmAndWheelVoltageWithWheelSpeedFromTheFirmware) {
  const std::string elf = test::wheel_firmware_elf();
  if (elf.empty()) GTEST_SKIP() << "no avr-gcc: the firmware is not built";
  EmulatorProcess emulator({"--firmware", elf, "--wheels", "3", "--seed", "1"});
  const auto host = armed_host(emulator);
  if (!host || HasFatalFailure()) return;

  // 3 V at ~50 Hz until a report shows the wheel spun up through PWM, physics and ADC.
  std::set<std::uint16_t> sent;
  const float peak_rad_s = spin_up(*host, 100.0f, sent);
  ASSERT_GE(peak_rad_s, 100.0f) << "the firmware's PWM did not spin the wheel up";
  for (const auto& f : host->inbox.snapshot()) {
    if (const auto* r = as<protocol::WheelSpeed>(f)) {
      EXPECT_EQ(r->wheel_count, 3);
      EXPECT_TRUE(sent.count(r->ack_seq)) << "ack_seq " << r->ack_seq << " was never sent";
    }
  }
  host->close();
  EXPECT_EQ(emulator.wait_exit(kDeadline), 0);
}

TEST(FirmwareEmulatorProcess, RefusesAMissingFirmwareAndTheOptionsOfTheCppBoardsRules) {
  const std::string elf = test::wheel_firmware_elf();
  if (elf.empty()) GTEST_SKIP() << "no avr-gcc: the firmware is not built";
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"--firmware", "/nonexistent/wheel_board.elf"},
        std::vector<std::string>{"--firmware", HILSTATION_BINARY},  // an x86-64 ELF
        std::vector<std::string>{"--firmware", elf, "--watchdog-ms", "100"},
        std::vector<std::string>{"--firmware", elf, "--fault", "wheel1:fail@1"},
        std::vector<std::string>{"--firmware", elf, "--baud", "115200"}}) {
    std::vector<std::string> quiet = args;
    quiet.insert(quiet.end(), {"--log-level", "error"});
    EmulatorProcess emulator(quiet);
    EXPECT_FALSE(emulator.first_line().has_value()) << args[1] << " " << args.back();
    EXPECT_EQ(emulator.wait_exit(kDeadline), 2) << args[1] << " " << args.back();
  }
}

}  // namespace
}  // namespace hilstation
