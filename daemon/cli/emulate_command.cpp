// `hilstation emulate rwa`: the reaction-wheel board behind an emulated serial radio, on a pty
// (design.md §6-7, docs/emulator.md). The board logic is WheelBoardEmulator; the pty, the radio
// and the one ppoll loop are BoardProcessLoop, shared with every emulated board.

#include <chrono>
#include <cstdio>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <spdlog/fmt/fmt.h>
#include <spdlog/logger.h>

#include "daemon/cli/commands.hpp"
#include "daemon/cli/emulate_process.hpp"
#include "daemon/core/fault_spec.hpp"
#include "daemon/emulator/board_process_loop.hpp"
#include "daemon/emulator/firmware_wheel_board.hpp"
#include "daemon/emulator/wheel_board_emulator.hpp"
#include "sim/attitude/wheel_motor.hpp"
#include "timing/clock.hpp"

namespace hilstation::daemon {
namespace {

using namespace std::chrono_literals;

struct RwaOptions {
  int wheels = 3;
  int board_id = 1;
  std::string profile = "lab";
  ProcessOptions process;  // radio, watchdog, seed, faults, run (tachometer in process.board)
  double physics_Hz = 1000.0;
  double report_Hz = 0.0;
  double status_Hz = 1.0;
  std::string firmware;  // an ATmega2560 ELF: the firmware in simavr instead of the C++ board
};

// The options of the C++ board's own rules: with --firmware the firmware has its own (compiled
// into the ELF, firmware/ports/avr/wheel_board_main.c), so they are refused, not ignored.
constexpr const char* kBoardRuleOptions[] = {
    "--board-id",   "--watchdog-ms",        "--report-hz",    "--status-hz",
    "--physics-hz", "--tach-quantum-rad-s", "--tach-delay-ms"};

// Refuses faults that do not belong on a wheel board, naming them.
std::vector<FaultSpec> rwa_faults(const RwaOptions& o) {
  auto faults = parse_fault_specs(o.process.faults);
  for (const FaultSpec& f : faults) {
    if (f.target == FaultTarget::Valve || f.target == FaultTarget::Camera ||
        f.target == FaultTarget::Led || f.target == FaultTarget::Thruster) {
      throw std::invalid_argument("fault \"" + f.text +
                                  "\": valve, camera, LED and thruster faults do not apply to the wheel board");
    }
    if (f.target == FaultTarget::Wheel && f.channel > o.wheels) {
      throw std::invalid_argument("fault \"" + f.text + "\": the board has only " +
                                  std::to_string(o.wheels) + " wheels (--wheels)");
    }
  }
  return faults;
}

sim::ModelProfile model_profile(const RwaOptions& o) {
  return o.profile == "thesis" ? sim::ModelProfile::Thesis : sim::ModelProfile::Lab;
}

// The one machine-readable line, at once.
void print_pty_line(const BoardProcessLoop& loop) {
  std::printf("pty %s\n", loop.pty_path().c_str());
  std::fflush(stdout);
}

// "[1.0, -2.5]": one decimal each, for the log.
std::string listed(const std::vector<double>& values) {
  std::string text = "[";
  for (std::size_t i = 0; i < values.size(); ++i)
    text += fmt::format("{}{:.1f}", i > 0 ? ", " : "", values[i]);
  return text + "]";
}

std::string speeds_text(const WheelBoardEmulator& board) {
  std::vector<double> speeds;
  for (std::size_t i = 0; i < board.wheel_count(); ++i)
    speeds.push_back(board.wheel(i).speed_rad_s);
  return listed(speeds) + " rad/s";
}

class RwaEmulator final : public EmulatedBoard {
 public:
  RwaEmulator(const RwaOptions& o, spdlog::logger& log)
      : o_(o),
        log_(log),
        clock_(make_emulator_clock(o.process.time_scale)),
        board_rng_(emulator_engine(o.process.board.seed, 1)),
        faults_(rwa_faults(o)),
        board_(board_config(), board_rng_, clock_->now()),
        loop_(o.process, faults_, *clock_, log) {}

  int run() {
    print_pty_line(loop_);
    log_start();
    const std::string reason = loop_.run(*this);
    const timing::TimePoint now = clock_->now();
    board_.host_lost(now);  // 0 V on every wheel
    log_summary(reason, now);
    return 0;
  }

  void receive(std::span<const std::byte> bytes, timing::TimePoint at,
               std::vector<protocol::Frame>& out) override {
    board_.receive(bytes, at, out);
  }
  void tick(timing::TimePoint now, std::vector<protocol::Frame>& out) override { board_.tick(now, out); }
  std::optional<timing::TimePoint> next_deadline() const override { return board_.next_deadline(); }
  std::optional<timing::TimePoint> fault_origin() const override { return board_.fault_origin(); }
  std::string host_lost(timing::TimePoint now) override {
    board_.host_lost(now);
    return "0 V on every wheel, " + speeds_text(board_);
  }

  // Logs what changed in the board since the last look (the board itself does not log).
  void log_events() override {
    const WheelBoardStats& s = board_.stats();
    if (s.watchdog_trips != last_.watchdog_trips) {
      log_.warn("watchdog: no valid wheel_voltage for {} ms: 0 V on every wheel (trip {}), {}",
                o_.process.board.watchdog_ms, s.watchdog_trips, speeds_text(board_));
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

 private:
  WheelBoardConfig board_config() const {
    WheelBoardConfig c =
        wheel_board_config(o_.wheels, model_profile(o_), o_.process.board, faults_);
    c.board_id = static_cast<std::uint8_t>(o_.board_id);
    c.physics_rate_Hz = o_.physics_Hz;
    c.report_rate_Hz = o_.report_Hz;
    c.status_rate_Hz = o_.status_Hz;
    c.fault_clock = fault_clock(o_.process);
    return c;
  }

  void log_start() {
    const ProcessOptions& p = o_.process;
    log_.info(
        "emulate rwa: pty {}, board id {}, {} wheels ({} profile), seed {}, {} Bd, latency {} ms "
        "+ jitter {} ms, loss {}, corrupt {}, watchdog {} ms, physics {} Hz, report {} Hz, tach "
        "quantum {} rad/s noise {} rad/s delay {} ms, time scale {}, fault clock {}",
        loop_.pty_path(), o_.board_id, o_.wheels, o_.profile, p.board.seed, p.baud_Bd,
        p.board.latency_ms, p.board.jitter_ms, p.board.loss, p.board.corrupt,
        p.board.watchdog_ms, o_.physics_Hz, o_.report_Hz, p.board.tach_quantum_rad_s,
        p.board.tach_noise_rad_s, p.board.tach_delay_ms, p.time_scale, p.fault_clock);
    for (const FaultSpec& f : faults_) log_.info("emulate rwa: fault {}", f.text);
  }

  void log_summary(const std::string& reason, timing::TimePoint now) {
    const WheelBoardStats& s = board_.stats();
    log_.info(
        "emulate rwa: exit ({}): frames rx {} tx {} (suppressed {}), commands applied {} "
        "disarmed {} refused {}, watchdog trips {}, crc errors {}, framing errors {}, {}, wheel "
        "speeds {} at exit, 0 V applied, {:.1f} s",
        reason, s.frames_rx, s.frames_tx, s.frames_suppressed, s.commands_applied,
        s.commands_disarmed, s.commands_refused, s.watchdog_trips, s.decoder.crc_errors,
        s.decoder.framing_errors, loop_.radio_summary(), speeds_text(board_),
        timing::to_s(now - start_time_));
  }

  const RwaOptions& o_;
  spdlog::logger& log_;
  std::unique_ptr<timing::Clock> clock_;
  timing::TimePoint start_time_ = clock_->now();
  std::mt19937_64 board_rng_;
  std::vector<FaultSpec> faults_;
  WheelBoardEmulator board_;
  BoardProcessLoop loop_;
  WheelBoardStats last_;
  bool last_armed_ = false;
  bool last_watchdog_active_ = false;
};

// With --firmware only the radio's faults apply: the board's rules are the firmware's, and the
// wheel faults of the C++ board are not wired into the firmware bench's physics.
std::vector<FaultSpec> firmware_faults(const RwaOptions& o) {
  auto faults = rwa_faults(o);
  for (const FaultSpec& f : faults) {
    if (f.target != FaultTarget::Link) {
      throw std::invalid_argument("fault \"" + f.text +
                                  "\": with --firmware only link faults apply (board and wheel "
                                  "faults are the C++ board's, docs/firmware.md)");
    }
  }
  return faults;
}

// `emulate rwa --firmware ELF`: FirmwareWheelBoard behind the same process loop, the MCU paced to
// the loop's clock (every wake runs it up to `now`); how far it trails the clock after each
// catch-up is its lag.
class RwaFirmwareEmulator final : public EmulatedBoard {
 public:
  RwaFirmwareEmulator(const RwaOptions& o, spdlog::logger& log)
      : o_(o),
        log_(log),
        clock_(make_emulator_clock(o.process.time_scale)),
        board_rng_(emulator_engine(o.process.board.seed, 1)),
        faults_(firmware_faults(o)),
        board_(board_config(), board_rng_, power_on_),
        loop_(o.process, faults_, *clock_, log) {}

  int run() {
    print_pty_line(loop_);
    log_start();
    const std::string reason = loop_.run(*this);
    std::vector<protocol::Frame> ignored;
    tick(clock_->now(), ignored);
    const std::string at_exit = outputs_text();
    const std::chrono::nanoseconds exit_lag = last_lag_;
    // No host any more: what the firmware's own watchdog leaves, past its 250 ms, simulated
    // without pacing (nobody listens), in 1 ms steps that time what it sends.
    const timing::TimePoint settle_from = power_on_ + board_.simulated();
    for (auto t = 1ms; t <= kWatchdogSettle; t += 1ms) {
      const auto wall = std::chrono::steady_clock::now();
      ignored.clear();
      board_.tick(settle_from + t, ignored);
      account(wall, ignored, 0);
    }
    log_events();
    log_summary(reason, at_exit, exit_lag);
    return board_.mcu().stopped() ? 1 : 0;
  }

  void receive(std::span<const std::byte> bytes, timing::TimePoint at,
               std::vector<protocol::Frame>& out) override {
    const std::size_t before = out.size();
    const auto wall = std::chrono::steady_clock::now();
    board_.receive(bytes, at, out);
    account(wall, out, before);
  }
  void tick(timing::TimePoint now, std::vector<protocol::Frame>& out) override {
    const std::size_t before = out.size();
    const auto wall = std::chrono::steady_clock::now();
    board_.tick(now, out);
    account(wall, out, before);
    const std::chrono::nanoseconds lag = clock_->now() - now;
    last_lag_ = lag;
    if (lag > kLagWarning && now - last_lag_warning_ > 1s) {
      pending_warnings_.push_back(fmt::format(
          "the MCU trails the clock by {:.1f} ms ({:.3f} s after reset): simavr or this process "
          "was slower than real time",
          timing::to_ms(lag), timing::to_s(board_.simulated())));
      last_lag_warning_ = now;
    }
    if (lag > max_lag_) {
      max_lag_ = lag;
      max_lag_at_s_ = timing::to_s(board_.simulated());
    }
  }
  std::optional<timing::TimePoint> next_deadline() const override { return board_.next_deadline(); }
  std::optional<timing::TimePoint> fault_origin() const override {
    return fault_clock(o_.process) == FaultClock::Start ? std::optional(power_on_) : first_applied_;
  }
  std::string host_lost(timing::TimePoint) override {
    return fmt::format(
        "left to the firmware's own watchdog; at the hang-up ({:.3f} s after reset) {}",
        timing::to_s(board_.simulated()), outputs_text());
  }

  void log_events() override {
    const protocol::DecoderStats& d = board_.mcu().decoder_stats();
    if (d.bytes_discarded != last_discarded_) {
      log_.error(
          "USART0 output: {} bytes the decoder rejected so far (crc {}, framing {}, oversize {}, "
          "non-finite {}, version {}): the firmware sent a bad frame",
          d.bytes_discarded, d.crc_errors, d.framing_errors, d.oversize_frames, d.non_finite,
          d.version_mismatches);
      last_discarded_ = d.bytes_discarded;
    }
    if (board_.mcu().stopped() && !stop_logged_) {
      log_.error(
          "the MCU stopped (simavr: crashed or sleeping with interrupts off) at pc {:#x}, "
          "{:.3f} s after reset",
          board_.mcu().pc(), timing::to_s(board_.simulated()));
      stop_logged_ = true;
    }
    for (const std::string& line : pending_log_) log_.info("{}", line);
    for (const std::string& line : pending_warnings_) log_.warn("{}", line);
    pending_log_.clear();
    pending_warnings_.clear();
  }

 private:
  static constexpr std::chrono::milliseconds kWatchdogSettle{300};
  // A lag beyond a frame's byte times at 57600 Bd shifts the board's replies visibly.
  static constexpr std::chrono::milliseconds kLagWarning{5};

  FirmwareWheelBoardConfig board_config() const {
    FirmwareWheelBoardConfig c;
    c.elf = o_.firmware;
    c.wheels = bench_wheels(o_.wheels, model_profile(o_), o_.process.board.motor_constant_scale);
    c.baud_Bd = o_.process.baud_Bd;
    c.tach_noise_rad_s = o_.process.board.tach_noise_rad_s;
    return c;
  }

  // The wall time spent simulating, the first applied command (a wheel_speed without the
  // zeroed bit) for the session fault clock, and the firmware's board_status changes for the log.
  void account(std::chrono::steady_clock::time_point wall_start,
               const std::vector<protocol::Frame>& out, std::size_t from) {
    simulating_ += std::chrono::steady_clock::now() - wall_start;
    for (std::size_t k = from; k < out.size(); ++k) {
      if (const auto* speeds = std::get_if<protocol::WheelSpeed>(&out[k].message)) {
        if (!first_applied_ && speeds->wheel_count > 0 &&
            (speeds->status[0] & protocol::wheel_flag::kWatchdogZeroed) == 0) {
          first_applied_ = clock_->now();
        }
      } else if (const auto* status = std::get_if<protocol::BoardStatus>(&out[k].message)) {
        if (status->flags != last_flags_) {
          pending_log_.push_back(fmt::format(
              "firmware board_status: {}{}, watchdog trips {} ({:.3f} s after reset); {}",
              (status->flags & protocol::board_flag::kArmed) != 0 ? "armed" : "disarmed",
              (status->flags & protocol::board_flag::kWatchdogActive) != 0 ? ", watchdog active"
                                                                           : "",
              status->watchdog_trips, timing::to_s(board_.simulated()), outputs_text()));
          last_flags_ = status->flags;
        }
      }
    }
  }

  std::string outputs_text() const {
    std::vector<double> duty, volts, speeds;
    for (std::size_t i = 0; i < board_.wheel_count(); ++i) {
      const FirmwareWheel w = board_.wheel(i);
      duty.push_back(100.0 * (w.reverse ? -w.duty : w.duty));
      volts.push_back(w.voltage_V);
      speeds.push_back(w.speed_rad_s);
    }
    return "PWM duty " + listed(duty) + " % (signed by the direction pin), " + listed(volts) +
           " V, wheel speeds " + listed(speeds) + " rad/s";
  }

  void log_start() {
    const ProcessOptions& p = o_.process;
    log_.info(
        "emulate rwa --firmware {}: pty {}, ATmega2560 at 16 MHz in simavr, {} wheels strapped "
        "({} profile physics), seed {}, {} Bd, latency {} ms + jitter {} ms, loss {}, corrupt {}, "
        "tach noise {} rad/s on the ADC, time scale {}, fault clock {}; board id, watchdog, "
        "reports and status are the firmware's",
        o_.firmware, loop_.pty_path(), o_.wheels, o_.profile, p.board.seed, p.baud_Bd,
        p.board.latency_ms, p.board.jitter_ms, p.board.loss, p.board.corrupt,
        p.board.tach_noise_rad_s, p.time_scale, p.fault_clock);
    for (const FaultSpec& f : faults_) log_.info("emulate rwa: fault {}", f.text);
  }

  void log_summary(const std::string& reason, const std::string& at_exit,
                   std::chrono::nanoseconds exit_lag) {
    const protocol::DecoderStats& d = board_.mcu().decoder_stats();
    const double simulated_s = timing::to_s(board_.simulated());
    const double wall_s = std::chrono::duration<double>(simulating_).count();
    log_.info(
        "emulate rwa --firmware: exit ({}): frames tx {}, USART0 bytes rejected {} (crc {}, "
        "framing {}), MCU {} cycles ({:.1f} s simulated), simavr {:.1f} simulated MHz per wall "
        "second ({:.1f} s of wall time simulating), lag behind the clock max {:.2f} ms ({:.3f} s "
        "after reset), at exit {:.2f} ms, {}; at exit {}; {} ms later without a command (the "
        "firmware's watchdog): {}",
        reason, board_.frames_tx(), d.bytes_discarded, d.crc_errors, d.framing_errors,
        board_.mcu().cycle(), simulated_s,
        wall_s > 0.0 ? static_cast<double>(board_.mcu().cycle()) / wall_s / 1e6 : 0.0, wall_s,
        timing::to_ms(max_lag_), max_lag_at_s_, timing::to_ms(exit_lag), loop_.radio_summary(),
        at_exit, kWatchdogSettle.count(), outputs_text());
  }

  const RwaOptions& o_;
  spdlog::logger& log_;
  std::unique_ptr<timing::Clock> clock_;
  timing::TimePoint power_on_ = clock_->now();
  std::mt19937_64 board_rng_;
  std::vector<FaultSpec> faults_;
  FirmwareWheelBoard board_;
  BoardProcessLoop loop_;
  std::optional<timing::TimePoint> first_applied_;
  std::chrono::steady_clock::duration simulating_{};
  std::chrono::nanoseconds last_lag_{0};
  std::chrono::nanoseconds max_lag_{0};
  double max_lag_at_s_ = 0.0;  // MCU time
  timing::TimePoint last_lag_warning_{};
  std::uint64_t last_discarded_ = 0;
  std::uint8_t last_flags_ = 0;
  bool stop_logged_ = false;
  std::vector<std::string> pending_log_;
  std::vector<std::string> pending_warnings_;
};

// Refuses what makes no sense with --firmware, naming it.
void check_firmware_options(const CLI::App& cmd, const RwaOptions& o) {
  for (const char* name : kBoardRuleOptions) {
    if (cmd.count(name) > 0) {
      throw std::invalid_argument(std::string(name) +
                                  ": with --firmware the board's rules and tachometer are the "
                                  "firmware's (firmware/ports/avr/wheel_board_main.c, avr_port.c)");
    }
  }
  if (!(o.process.baud_Bd > 0.0)) {
    throw std::invalid_argument("--baud 0: with --firmware USART0 needs the line's rate");
  }
}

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
  add_process_options(cmd, o.process,
                      {.command_name = "wheel_voltage",
                       .safe_state = "0 V",
                       .fault_kinds = "wheelN:bias=V, wheelN:scale=G, wheelN:fail, wheelN:short, "
                                      "wheelN:stuck, link:loss=P, link:corrupt=P, link:drop, "
                                      "link:latency=MS, board:silent"});
  EmulatorOptions& b = o.process.board;
  cmd.add_option("--tach-quantum-rad-s", b.tach_quantum_rad_s,
                 "Tachometer resolution [rad/s] (0: none)")
      ->check(CLI::Range(0.0, 1e4))
      ->capture_default_str();
  cmd.add_option("--tach-noise-rad-s", b.tach_noise_rad_s,
                 "Tachometer Gaussian noise sigma [rad/s] (0: none)")
      ->check(CLI::Range(0.0, 1e4))
      ->capture_default_str();
  cmd.add_option("--tach-delay-ms", b.tach_delay_ms,
                 "Delay from tachometer measurement to report [ms]")
      ->check(CLI::Range(0.0, 10000.0))
      ->capture_default_str();
  cmd.add_option("--motor-constant-scale", b.motor_constant_scale,
                 "Torque and back-EMF constants of every wheel times this (1: Table 4.1)")
      ->check(CLI::Range(0.1, 10.0))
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
  cmd.add_option("--firmware", o.firmware,
                 "Run this ATmega2560 ELF (build/firmware/avr/wheel_board.elf) in simavr as the "
                 "board instead of the C++ board: its USART0 on the radio, its PWM driving the "
                 "wheels, its ADC reading them (docs/firmware.md); --board-id, --watchdog-ms, "
                 "--report-hz, --status-hz, --physics-hz, --tach-quantum-rad-s and --tach-delay-ms "
                 "are then refused");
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
  add_emulate_safe_command(*emulate, exit_code);
  rwa->callback([options, rwa, &exit_code] {
    run_emulator(options->process, "rwa", exit_code, [&options, rwa](spdlog::logger& log) {
      if (!options->firmware.empty()) {
        check_firmware_options(*rwa, *options);
        RwaFirmwareEmulator emulator(*options, log);
        return emulator.run();
      }
      RwaEmulator emulator(*options, log);
      return emulator.run();
    });
  });
}

}  // namespace hilstation::daemon
