#include "daemon/emulator/board_process_loop.hpp"

#include <poll.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include <spdlog/fmt/fmt.h>

#include "daemon/core/realtime.hpp"
#include "protocol/frame_encoder.hpp"

namespace hilstation::daemon {
namespace {

volatile std::sig_atomic_t g_stop_signal = 0;  // the only way a signal handler may talk

void on_stop_signal(int signal_number) { g_stop_signal = signal_number; }

}  // namespace

FaultClock fault_clock(const ProcessOptions& o) {
  return o.fault_clock == "start" ? FaultClock::Start : FaultClock::Session;
}

std::unique_ptr<timing::Clock> make_emulator_clock(double time_scale) {
  if (time_scale == 1.0) return std::make_unique<timing::SteadyClock>();
  return std::make_unique<timing::ScaledClock>(time_scale);
}

BoardProcessLoop::BoardProcessLoop(const ProcessOptions& o, const std::vector<FaultSpec>& faults,
                                   timing::Clock& clock, spdlog::logger& log)
    : o_(o),
      clock_(clock),
      log_(log),
      radio_(radio_link_config(o.board, o.baud_Bd, faults), o.board.seed) {
  if (o.duration_s > 0.0) {
    end_ = clock_.now() +
           timing::from_s(o.duration_s);
  }
  install_signals();
}

void BoardProcessLoop::install_signals() {
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  ::sigaction(SIGINT, &action, nullptr);
  ::sigaction(SIGTERM, &action, nullptr);
  // Blocked except inside ppoll, so a signal can never slip in between check and sleep.
  sigset_t block;
  sigemptyset(&block);
  sigaddset(&block, SIGINT);
  sigaddset(&block, SIGTERM);
  ::sigprocmask(SIG_BLOCK, &block, &poll_mask_);
  sigdelset(&poll_mask_, SIGINT);
  sigdelset(&poll_mask_, SIGTERM);
}

std::string BoardProcessLoop::radio_summary() const {
  const LinkImpairmentStats &h = radio_.host_to_board(), &b = radio_.board_to_host();
  return fmt::format(
      "host->board lost {} frames {} outage bytes {} corrupted, board->host lost {} frames {} "
      "outage bytes {} corrupted, radio overflow {}/{} bytes, tx dropped {} bytes",
      h.frames_lost, h.bytes_outage, h.bytes_corrupted, b.frames_lost, b.bytes_outage,
      b.bytes_corrupted, h.bytes_overflow, b.bytes_overflow, tx_dropped_);
}

void BoardProcessLoop::write_to_host(const std::vector<TimedByte>& due) {
  if (due.empty()) return;
  tx_buffer_.clear();
  for (const TimedByte& b : due) tx_buffer_.push_back(b.value);
  const ssize_t n = ::write(pty_.master_fd(), tx_buffer_.data(), tx_buffer_.size());
  if (n < 0) {
    // EAGAIN: the host does not read and the pty buffer is full; a radio has no flow control,
    // so the bytes are lost. EIO: no slave open (handled by the hang-up path).
    tx_dropped_ += tx_buffer_.size();
  } else if (static_cast<std::size_t>(n) < tx_buffer_.size()) {
    tx_dropped_ += tx_buffer_.size() - static_cast<std::size_t>(n);
  }
}

// Reads everything the host wrote. Returns false when the host has closed the pty.
bool BoardProcessLoop::read_from_host() {
  std::array<std::byte, 4096> buffer{};
  for (;;) {
    const ssize_t n = ::read(pty_.master_fd(), buffer.data(), buffer.size());
    if (n > 0) {
      radio_.from_host(std::span<const std::byte>(buffer.data(), static_cast<std::size_t>(n)),
                       clock_.now());
      if (pty_.holding_slave()) {
        pty_.release_slave();  // the host has the slave open: its close must reach us
        log_.info("host connected on {}", pty_.slave_path());
      }
      continue;
    }
    if (n == 0) return pty_.holding_slave();
    if (errno == EINTR) continue;
    if (errno == EAGAIN || errno == EWOULDBLOCK) return true;
    if (errno == EIO && !pty_.holding_slave()) return false;
    log_.error("read {}: {}", pty_.slave_path(), std::strerror(errno));
    return pty_.holding_slave();
  }
}

// Byte deliveries wake the loop at most once per --chunk-ms (the board still sees every byte at
// its own due time; the host gets board bytes in chunks at most chunk late, as through a
// USB-serial adapter's latency timer). Board deadlines and the end are exact.
std::optional<timing::TimePoint> BoardProcessLoop::next_wake(const EmulatedBoard& board,
                                                     timing::TimePoint woke) const {
  std::optional<timing::TimePoint> next;
  const auto consider = [&next](std::optional<timing::TimePoint> t) {
    if (t && (!next || *t < *next)) next = t;
  };
  if (const auto t = radio_.next_delivery()) consider(std::max(*t, woke + timing::from_ms(o_.chunk_ms)));
  consider(board.next_deadline());
  consider(end_);
  return next;
}

timespec BoardProcessLoop::poll_timeout(timing::TimePoint wake) const {
  const auto sim_wait = std::max(std::chrono::nanoseconds{0}, wake - clock_.now());
  const auto real_ns = static_cast<std::int64_t>(
      std::ceil(static_cast<double>(sim_wait.count()) / o_.time_scale));
  return timespec{.tv_sec = static_cast<time_t>(real_ns / 1'000'000'000),
                  .tv_nsec = static_cast<long>(real_ns % 1'000'000'000)};
}

// Delivers the due bytes both ways and lets the board catch up to `now`.
void BoardProcessLoop::serve(EmulatedBoard& board, timing::TimePoint now) {
  write_to_host(radio_.exchange(board, now));
  board.log_events();
}

std::string BoardProcessLoop::run(EmulatedBoard& board) {
  if (o_.realtime_priority > 0) {
    const RealtimeSetup rt = try_realtime(o_.realtime_priority);
    if (rt.fully_realtime()) {
      log_.info("real time: {}", rt.summary());
    } else {
      log_.warn("real time: {} (board timing then follows the machine's load)", rt.summary());
    }
  }
  for (;;) {
    if (g_stop_signal != 0) return g_stop_signal == SIGINT ? "SIGINT" : "SIGTERM";
    const timing::TimePoint now = clock_.now();
    if (end_ && now >= *end_) return "duration reached";
    serve(board, now);

    pollfd pfd{.fd = pty_.master_fd(), .events = POLLIN, .revents = 0};
    timespec timeout{};
    timespec* timeout_ptr = nullptr;
    if (const auto wake = next_wake(board, now)) {
      timeout = poll_timeout(*wake);
      timeout_ptr = &timeout;
    }
    const int ready = ::ppoll(&pfd, 1, timeout_ptr, &poll_mask_);
    if (ready < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(std::string("ppoll: ") + std::strerror(errno));
    }
    if (ready == 0) continue;
    bool connected = true;
    if ((pfd.revents & POLLIN) != 0) connected = read_from_host();
    if ((pfd.revents & (POLLHUP | POLLERR)) != 0 && !pty_.holding_slave()) connected = false;
    if (connected) continue;
    const std::string done = board.host_lost(clock_.now());
    board.log_events();
    log_.info("host closed {}: {}", pty_.slave_path(), done);
    if (!o_.stay) return "host closed the pty";
    radio_.clear();
    pty_.hold_slave();  // wait for the next host without a hang-up storm
    log_.info("--stay: waiting for the next host on {}", pty_.slave_path());
  }
}

}  // namespace hilstation::daemon
