// `hilstation emulate rwa`: the reaction-wheel board behind an emulated serial radio, on a pty
// (design.md §6-7, docs/emulator.md). The board logic is WheelBoardEmulator; the pty, the radio
// and the one ppoll loop are BoardProcessLoop, shared with every emulated board.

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
#include "daemon/emulator/wheel_board_emulator.hpp"
#include "sim/attitude/wheel_motor.hpp"
#include "timing/clock.hpp"

namespace hilstation::daemon {
namespace {

struct RwaOptions {
  int wheels = 3;
  int board_id = 1;
  std::string profile = "lab";
  ProcessOptions process;  // radio, watchdog, seed, faults, run (tachometer in process.board)
  double physics_Hz = 1000.0;
  double report_Hz = 0.0;
  double status_Hz = 1.0;
};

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

std::string speeds_text(const WheelBoardEmulator& board) {
  std::string text = "[";
  for (std::size_t i = 0; i < board.wheel_count(); ++i) {
    if (i > 0) text += ", ";
    text += fmt::format("{:.1f}", board.wheel(i).speed_rad_s);
  }
  return text + "] rad/s";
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
    std::printf("pty %s\n", loop_.pty_path().c_str());  // the one machine-readable line
    std::fflush(stdout);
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
    WheelBoardConfig c = wheel_board_config(
        o_.wheels, o_.profile == "thesis" ? sim::ModelProfile::Thesis : sim::ModelProfile::Lab,
        o_.process.board, faults_);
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
  rwa->callback([options, &exit_code] {
    run_emulator(options->process, "rwa", exit_code, [&options](spdlog::logger& log) {
      RwaEmulator emulator(*options, log);
      return emulator.run();
    });
  });
}

}  // namespace hilstation::daemon
