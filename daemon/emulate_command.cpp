// `hilstation emulate rwa`: the reaction-wheel board behind an emulated serial radio, on a pty
// (design.md §6-7, docs/emulator.md). One thread, one ppoll loop that sleeps to the next event:
// a byte due for delivery in either direction, the board's next deadline (watchdog expiry,
// periodic report or status), the end of --duration-s, host input or a signal. The board logic
// is WheelBoardEmulator, the radio is two LinkImpairment queues, the pty is PtyEndpoint.

#include <poll.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <memory>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <spdlog/fmt/fmt.h>
#include <spdlog/logger.h>
#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>

#include "daemon/clock.hpp"
#include "daemon/commands.hpp"
#include "daemon/fault_spec.hpp"
#include "daemon/link_impairment.hpp"
#include "daemon/pty_endpoint.hpp"
#include "daemon/wheel_board_emulator.hpp"
#include "protocol/frame_encoder.hpp"
#include "sim/wheel_motor.hpp"

namespace hilstation::daemon {
namespace {

struct RwaOptions {
  int wheels = 3;
  int board_id = 1;
  std::string profile = "lab";
  double baud_Bd = 57600.0;
  EmulatorOptions board;  // radio, tachometer, watchdog, seed (shared with the in-process board)
  double physics_Hz = 1000.0;
  double report_Hz = 0.0;
  double status_Hz = 1.0;
  std::vector<std::string> faults;
  std::string fault_clock = "session";
  double time_scale = 1.0;
  double chunk_ms = 1.0;
  double duration_s = 0.0;
  bool stay = false;
  std::string log_file;
  std::string log_level = "info";
};

volatile std::sig_atomic_t g_stop_signal = 0;  // the only way a signal handler may talk

void on_stop_signal(int signal_number) { g_stop_signal = signal_number; }

std::chrono::nanoseconds from_ms(double ms) {
  return std::chrono::nanoseconds{static_cast<std::int64_t>(std::llround(ms * 1e6))};
}

std::shared_ptr<spdlog::logger> make_logger(const RwaOptions& o) {
  spdlog::sink_ptr sink;
  if (o.log_file.empty()) {
    sink = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
  } else {
    sink = std::make_shared<spdlog::sinks::basic_file_sink_mt>(o.log_file, true);
  }
  auto logger = std::make_shared<spdlog::logger>("emulate", sink);
  logger->set_level(spdlog::level::from_str(o.log_level));
  logger->flush_on(spdlog::level::info);
  return logger;
}

// Refuses faults that do not belong on a wheel board, naming them.
std::vector<FaultSpec> rwa_faults(const RwaOptions& o) {
  auto faults = parse_fault_specs(o.faults);
  for (const FaultSpec& f : faults) {
    if (f.target == FaultTarget::Valve || f.target == FaultTarget::Camera) {
      throw std::invalid_argument("fault \"" + f.text +
                                  "\": valve and camera faults do not apply to the wheel board");
    }
    if (f.target == FaultTarget::Wheel && f.channel > o.wheels) {
      throw std::invalid_argument("fault \"" + f.text + "\": the board has only " +
                                  std::to_string(o.wheels) + " wheels (--wheels)");
    }
  }
  return faults;
}

// One engine per consumer (board, each radio direction), each its own stream of the seed, so
// that a run is reproducible from the seed whatever the interleaving of events.
std::mt19937_64 engine(std::uint64_t seed, std::uint64_t stream) {
  std::seed_seq sequence{seed & 0xFFFFFFFFu, seed >> 32, stream};
  return std::mt19937_64(sequence);
}

std::string speeds_text(const WheelBoardEmulator& board) {
  std::string text = "[";
  for (std::size_t i = 0; i < board.wheel_count(); ++i) {
    if (i > 0) text += ", ";
    text += fmt::format("{:.1f}", board.wheel(i).speed_rad_s);
  }
  return text + "] rad/s";
}

class RwaEmulator {
 public:
  RwaEmulator(const RwaOptions& o, spdlog::logger& log)
      : o_(o),
        log_(log),
        clock_(make_clock(o.time_scale)),
        board_rng_(engine(o.board.seed, 1)),
        h2b_rng_(engine(o.board.seed, 2)),
        b2h_rng_(engine(o.board.seed, 3)),
        faults_(rwa_faults(o)),
        board_(board_config(), board_rng_, clock_->now()),
        h2b_(link_config(), h2b_rng_),
        b2h_(link_config(), b2h_rng_) {
    if (o.duration_s > 0.0) {
      end_ = clock_->now() +
             std::chrono::nanoseconds{static_cast<std::int64_t>(std::llround(o.duration_s * 1e9))};
    }
  }

  int run() {
    install_signals();
    std::printf("pty %s\n", pty_.slave_path().c_str());  // the one machine-readable line
    std::fflush(stdout);
    log_start();
    const std::string reason = loop();
    const TimePoint now = clock_->now();
    board_.host_lost(now);  // 0 V on every wheel
    log_summary(reason, now);
    return 0;
  }

 private:
  static std::unique_ptr<Clock> make_clock(double scale) {
    if (scale == 1.0) return std::make_unique<SteadyClock>();
    return std::make_unique<ScaledClock>(scale);
  }

  WheelBoardConfig board_config() const {
    WheelBoardConfig c = wheel_board_config(
        o_.wheels, o_.profile == "thesis" ? sim::ModelProfile::Thesis : sim::ModelProfile::Lab,
        o_.board, faults_);
    c.board_id = static_cast<std::uint8_t>(o_.board_id);
    c.physics_rate_Hz = o_.physics_Hz;
    c.report_rate_Hz = o_.report_Hz;
    c.status_rate_Hz = o_.status_Hz;
    c.fault_clock = o_.fault_clock == "start" ? FaultClock::Start : FaultClock::Session;
    return c;
  }

  LinkImpairmentConfig link_config() const {
    return LinkImpairmentConfig{.baud_rate_Bd = o_.baud_Bd,
                                .latency = from_ms(o_.board.latency_ms),
                                .jitter = from_ms(o_.board.jitter_ms),
                                .loss_probability = o_.board.loss,
                                .corrupt_probability = o_.board.corrupt,
                                .faults = faults_};
  }

  void install_signals() {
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

  void log_start() {
    log_.info(
        "emulate rwa: pty {}, board id {}, {} wheels ({} profile), seed {}, {} Bd, latency {} ms "
        "+ jitter {} ms, loss {}, corrupt {}, watchdog {} ms, physics {} Hz, report {} Hz, tach "
        "quantum {} rad/s noise {} rad/s delay {} ms, time scale {}, fault clock {}",
        pty_.slave_path(), o_.board_id, o_.wheels, o_.profile, o_.board.seed, o_.baud_Bd,
        o_.board.latency_ms, o_.board.jitter_ms, o_.board.loss, o_.board.corrupt,
        o_.board.watchdog_ms, o_.physics_Hz, o_.report_Hz, o_.board.tach_quantum_rad_s,
        o_.board.tach_noise_rad_s, o_.board.tach_delay_ms, o_.time_scale, o_.fault_clock);
    for (const FaultSpec& f : faults_) log_.info("emulate rwa: fault {}", f.text);
  }

  void log_summary(const std::string& reason, TimePoint now) {
    const WheelBoardStats& s = board_.stats();
    log_.info(
        "emulate rwa: exit ({}): frames rx {} tx {} (suppressed {}), commands applied {} "
        "disarmed {} refused {}, watchdog trips {}, crc errors {}, framing errors {}, "
        "host->board lost {} frames {} outage bytes {} corrupted, board->host lost {} frames {} "
        "outage bytes {} corrupted, radio overflow {}/{} bytes, tx dropped {} bytes, wheel speeds "
        "{} at exit, 0 V applied, "
        "{:.1f} s",
        reason, s.frames_rx, s.frames_tx, s.frames_suppressed, s.commands_applied,
        s.commands_disarmed, s.commands_refused, s.watchdog_trips, s.decoder.crc_errors,
        s.decoder.framing_errors, h2b_.stats().frames_lost, h2b_.stats().bytes_outage,
        h2b_.stats().bytes_corrupted, b2h_.stats().frames_lost, b2h_.stats().bytes_outage,
        b2h_.stats().bytes_corrupted, h2b_.stats().bytes_overflow, b2h_.stats().bytes_overflow,
        tx_dropped_, speeds_text(board_), to_s(now - start_time_));
  }

  // Encodes the board's frames and hands them to the board->host radio at time t.
  void transmit(TimePoint t) {
    for (const protocol::Frame& frame : out_) {
      const auto encoded = protocol::encode(frame);
      if (encoded) b2h_.push(encoded->view(), t);
    }
    out_.clear();
  }

  // Logs what changed in the board since the last look (the board itself does not log).
  void log_board_events() {
    const WheelBoardStats& s = board_.stats();
    if (s.watchdog_trips != last_.watchdog_trips) {
      log_.warn("watchdog: no valid wheel_voltage for {} ms: 0 V on every wheel (trip {}), {}",
                o_.board.watchdog_ms, s.watchdog_trips, speeds_text(board_));
    }
    if (last_watchdog_active_ && !board_.watchdog_active()) {
      log_.info("watchdog {}",
                board_.armed() ? "cleared by a valid wheel_voltage" : "released: board disarmed");
    }
    if (board_.armed() != last_armed_) log_.info("board {}", board_.armed() ? "armed" : "disarmed");
    if (s.commands_refused != last_.commands_refused) {
      log_.warn(
          "refused a wheel_voltage (wrong wheel count for {} wheels, or not finite); {} so far",
          o_.wheels, s.commands_refused);
    }
    if (s.commands_disarmed > 0 && last_.commands_disarmed == 0) {
      log_.warn("wheel_voltage received while disarmed: 0 V held (send arm first)");
    }
    if (s.decoder.crc_errors != last_.decoder.crc_errors) {
      log_.debug("crc errors: {}", s.decoder.crc_errors);
    }
    if (s.frames_suppressed > 0 && last_.frames_suppressed == 0) {
      log_.warn("board:silent: the board stops transmitting");
    }
    last_ = s;
    last_armed_ = board_.armed();
    last_watchdog_active_ = board_.watchdog_active();
  }

  void write_to_host() {
    if (due_.empty()) return;
    tx_buffer_.clear();
    for (const TimedByte& b : due_) tx_buffer_.push_back(b.value);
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
  bool read_from_host() {
    std::array<std::byte, 4096> buffer{};
    for (;;) {
      const ssize_t n = ::read(pty_.master_fd(), buffer.data(), buffer.size());
      if (n > 0) {
        h2b_.push(std::span<const std::byte>(buffer.data(), static_cast<std::size_t>(n)),
                  clock_->now());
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

  // Byte deliveries wake the loop at most once per --chunk-ms (the board still sees every byte
  // at its own due time; the host gets board bytes in chunks at most chunk late, as through a
  // USB-serial adapter's latency timer). Board deadlines and the end are exact.
  std::optional<TimePoint> next_wake(TimePoint woke) const {
    std::optional<TimePoint> next;
    const auto consider = [&next](std::optional<TimePoint> t) {
      if (t && (!next || *t < *next)) next = t;
    };
    const auto chunk = from_ms(o_.chunk_ms);
    for (const auto& t : {h2b_.next_delivery(), b2h_.next_delivery()}) {
      if (t) consider(std::max(*t, woke + chunk));
    }
    consider(board_.next_deadline());
    consider(end_);
    return next;
  }

  std::string loop() {
    for (;;) {
      if (g_stop_signal != 0) return g_stop_signal == SIGINT ? "SIGINT" : "SIGTERM";
      const TimePoint now = clock_->now();
      if (end_ && now >= *end_) return "duration reached";

      const auto origin = board_.fault_origin();
      h2b_.set_fault_origin(origin);
      b2h_.set_fault_origin(origin);

      due_.clear();
      h2b_.pop_due(now, due_);
      for (const TimedByte& b : due_) {
        board_.receive(std::span<const std::byte>(&b.value, 1), b.at, out_);
        transmit(b.at);
      }
      board_.tick(now, out_);
      transmit(now);
      due_.clear();
      b2h_.pop_due(now, due_);
      write_to_host();
      log_board_events();

      pollfd pfd{.fd = pty_.master_fd(), .events = POLLIN, .revents = 0};
      timespec timeout{};
      timespec* timeout_ptr = nullptr;
      if (const auto wake = next_wake(now)) {
        const auto sim_wait = std::max(std::chrono::nanoseconds{0}, *wake - clock_->now());
        const auto real_ns = static_cast<std::int64_t>(
            std::ceil(static_cast<double>(sim_wait.count()) / o_.time_scale));
        timeout.tv_sec = static_cast<time_t>(real_ns / 1'000'000'000);
        timeout.tv_nsec = static_cast<long>(real_ns % 1'000'000'000);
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
      if (!connected) {
        const TimePoint t = clock_->now();
        board_.host_lost(t);
        log_board_events();
        log_.info("host closed {}: 0 V on every wheel, {}", pty_.slave_path(), speeds_text(board_));
        if (!o_.stay) return "host closed the pty";
        h2b_.clear();
        b2h_.clear();
        pty_.hold_slave();  // wait for the next host without a hang-up storm
        log_.info("--stay: waiting for the next host on {}", pty_.slave_path());
      }
    }
  }

  const RwaOptions& o_;
  spdlog::logger& log_;
  std::unique_ptr<Clock> clock_;
  TimePoint start_time_ = clock_->now();
  std::mt19937_64 board_rng_;
  std::mt19937_64 h2b_rng_;
  std::mt19937_64 b2h_rng_;
  std::vector<FaultSpec> faults_;
  PtyEndpoint pty_;
  WheelBoardEmulator board_;
  LinkImpairment h2b_;  // host -> board radio
  LinkImpairment b2h_;  // board -> host radio
  std::optional<TimePoint> end_;
  sigset_t poll_mask_{};
  std::vector<protocol::Frame> out_;
  std::vector<TimedByte> due_;
  std::vector<std::byte> tx_buffer_;
  std::uint64_t tx_dropped_ = 0;
  WheelBoardStats last_;
  bool last_armed_ = false;
  bool last_watchdog_active_ = false;
};

void add_rwa_options(CLI::App& cmd, RwaOptions& o) {
  cmd.add_option("--wheels", o.wheels, "Number of reaction wheels on the board")
      ->check(CLI::Range(1, 4))
      ->capture_default_str();
  cmd.add_option("--board-id", o.board_id, "Board id the board answers to (1..254)")
      ->check(CLI::Range(1, 254))
      ->capture_default_str();
  cmd.add_option("--profile", o.profile,
                 "Wheel parameters: lab (Table 4.1 + measured inertia, dead zone, limits) or "
                 "thesis (printed numerical set-up)")
      ->check(CLI::IsMember({"lab", "thesis"}))
      ->capture_default_str();
  cmd.add_option("--baud", o.baud_Bd, "Radio baud rate [Bd]; a byte takes 10/baud s (0: no pacing)")
      ->check(CLI::Range(0.0, 1e8))
      ->capture_default_str();
  cmd.add_option("--latency-ms", o.board.latency_ms, "One-way radio latency [ms], each direction")
      ->check(CLI::Range(0.0, 1e5))
      ->capture_default_str();
  cmd.add_option("--jitter-ms", o.board.jitter_ms,
                 "Extra one-way latency, uniform in [0, J] per frame [ms]")
      ->check(CLI::Range(0.0, 1e5))
      ->capture_default_str();
  cmd.add_option("--loss", o.board.loss, "Probability that a frame is lost, each direction")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd.add_option("--corrupt", o.board.corrupt, "Probability that a byte gets one bit flipped")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd.add_option("--tach-quantum-rad-s", o.board.tach_quantum_rad_s,
                 "Tachometer resolution [rad/s] (0: none)")
      ->check(CLI::Range(0.0, 1e4))
      ->capture_default_str();
  cmd.add_option("--tach-noise-rad-s", o.board.tach_noise_rad_s,
                 "Tachometer Gaussian noise sigma [rad/s] (0: none)")
      ->check(CLI::Range(0.0, 1e4))
      ->capture_default_str();
  cmd.add_option("--tach-delay-ms", o.board.tach_delay_ms,
                 "Delay from tachometer measurement to report [ms]")
      ->check(CLI::Range(0.0, 10000.0))
      ->capture_default_str();
  cmd.add_option("--watchdog-ms", o.board.watchdog_ms,
                 "Command watchdog: no valid wheel_voltage for this long -> 0 V [ms]")
      ->check(CLI::Range(1.0, 1e6))
      ->capture_default_str();
  cmd.add_option("--physics-hz", o.physics_Hz, "Wheel integration rate [Hz]")
      ->check(CLI::Range(10.0, 1e6))
      ->capture_default_str();
  cmd.add_option("--report-hz", o.report_Hz,
                 "0: answer each command with wheel_speed; >0: also report at this rate when no "
                 "command arrives [Hz]")
      ->check(CLI::Range(0.0, 1e4))
      ->capture_default_str();
  cmd.add_option("--status-hz", o.status_Hz, "board_status rate [Hz] (0: never)")
      ->check(CLI::Range(0.0, 1e3))
      ->capture_default_str();
  cmd.add_option("--seed", o.board.seed, "Seed of the noise, loss and corruption generators")
      ->capture_default_str();
  cmd.add_option("--fault", o.faults,
                 "Board-side fault TARGET:KIND[=VALUE]@START[-END], repeatable: wheelN:bias=V, "
                 "wheelN:scale=G, wheelN:fail, wheelN:short, wheelN:stuck, link:loss=P, "
                 "link:corrupt=P, link:drop, link:latency=MS, board:silent")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  cmd.add_option("--fault-clock", o.fault_clock,
                 "Fault times count from: session (first valid wheel_voltage) or start (emulator "
                 "start)")
      ->check(CLI::IsMember({"session", "start"}))
      ->capture_default_str();
  cmd.add_option("--time-scale", o.time_scale,
                 "Emulated seconds per wall-clock second (>1: faster than real time)")
      ->check(CLI::Range(0.01, 1000.0))
      ->capture_default_str();
  cmd.add_option("--chunk-ms", o.chunk_ms,
                 "Byte deliveries wake the loop at most once per this many ms (bytes reach the "
                 "host at most this late, in chunks; 0: every byte on time)")
      ->check(CLI::Range(0.0, 100.0))
      ->capture_default_str();
  cmd.add_option("--duration-s", o.duration_s,
                 "Exit after this many emulated seconds (0: until the host closes the pty or "
                 "SIGINT/SIGTERM)")
      ->check(CLI::Range(0.0, 1e9))
      ->capture_default_str();
  cmd.add_flag("--stay", o.stay, "Keep running when the host closes the pty (wait for the next)");
  cmd.add_option("--log", o.log_file, "Log to this file instead of stderr");
  cmd.add_option("--log-level", o.log_level, "trace, debug, info, warn, error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}))
      ->capture_default_str();
}

// An error goes to the log, and to stderr as well when the log is a file.
void report(const RwaOptions& o, spdlog::logger& log, const char* what) {
  log.error("emulate rwa: {}", what);
  if (!o.log_file.empty()) std::fprintf(stderr, "hilstation emulate rwa: %s\n", what);
}

}  // namespace

void add_emulate_command(CLI::App& app, int& exit_code) {
  auto* emulate = app.add_subcommand(
      "emulate", "Run a board emulator on a pty (prints \"pty /dev/pts/N\" as its first line)");
  emulate->require_subcommand(1);
  auto options = std::make_shared<RwaOptions>();
  auto* rwa = emulate->add_subcommand(
      "rwa", "Reaction-wheel board: wheel physics, tachometers, watchdog, radio impairments");
  add_rwa_options(*rwa, *options);
  rwa->callback([options, &exit_code] {
    auto logger = make_logger(*options);
    try {
      RwaEmulator emulator(*options, *logger);
      exit_code = emulator.run();
    } catch (const std::invalid_argument& e) {
      report(*options, *logger, e.what());
      exit_code = 2;  // a bad option or fault spec
    } catch (const std::exception& e) {
      report(*options, *logger, e.what());
      exit_code = 1;  // the pty could not be created
    }
    logger->flush();
  });
}

}  // namespace hilstation::daemon
