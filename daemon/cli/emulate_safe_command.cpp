// `hilstation emulate safe` (issue 4, "Emulator"; docs/emulator.md): the SAFE valve board and
// the platform on the table (SafeBench) behind the emulated radio on a pty, run by
// BoardProcessLoop, and the overhead camera (SafeCameraFeed) on an MJPEG stream. The camera's
// thread and the loop share the bench under one mutex; the bench is lazy and deterministic, so
// whoever comes first advances it to `now`.

#include <array>
#include <cstdio>
#include <fstream>
#include <memory>
#include <mutex>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

#include <spdlog/fmt/fmt.h>
#include <spdlog/logger.h>

#include "daemon/cli/commands.hpp"
#include "daemon/cli/emulate_process.hpp"
#include "daemon/config/config_error.hpp"
#include "daemon/config/vision_config.hpp"
#include "daemon/core/fault_spec.hpp"
#include "daemon/emulator/board_process_loop.hpp"
#include "daemon/emulator/safe_bench.hpp"
#include "daemon/emulator/safe_camera_feed.hpp"
#include "daemon/emulator/valve_board_emulator.hpp"
#include "timing/clock.hpp"

namespace hilstation::daemon {
namespace {

constexpr auto kTruthPeriod = std::chrono::milliseconds(20);  // --truth-csv at 50 Hz

struct SafeOptions {
  int board_id = 2;
  ProcessOptions process;
  double valve_open_ms = 10.0, valve_close_ms = 10.0, valve_min_on_ms = 20.0;
  double start_x_m = 0.06, start_y_m = -0.08, start_theta_rad = 0.0, spin_rad_s = 0.0033;
  double thrust_N = 0.05;
  double tether_stiffness_N_m = 0.01, tether_noise_N = 2e-4;
  double tilt_rad = 2e-6, tilt_azimuth_rad = 0.8;  // the lab table (safe_acquisition_test)
  int camera_port = 0;
  double camera_Hz = 20.0, camera_latency_ms = 30.0;
  std::string calib_file, marker_file;
  double camera_noise_DN = 3.0, camera_blur_px = 0.0, camera_gain = 1.0;
  std::string truth_csv;
};

// Refuses faults that do not belong on the valve board and its camera, naming them (the parser
// has checked valve numbers and kinds).
std::vector<FaultSpec> safe_faults(const SafeOptions& o) {
  auto faults = parse_fault_specs(o.process.faults);
  for (const FaultSpec& f : faults) {
    if (f.target == FaultTarget::Wheel || f.target == FaultTarget::Thruster) {
      throw std::invalid_argument("fault \"" + f.text +
                                  "\": wheel and thruster faults do not apply to the valve board");
    }
  }
  return faults;
}

SafeBenchConfig bench_config(const SafeOptions& o, const std::vector<FaultSpec>& faults) {
  SafeBenchConfig c;
  c.board = valve_board_config(o.process.board,
                               sim::ValveTiming{.open_delay_s = 1e-3 * o.valve_open_ms,
                                                .close_delay_s = 1e-3 * o.valve_close_ms,
                                                .min_on_time_s = 1e-3 * o.valve_min_on_ms},
                               faults);
  c.board.board_id = static_cast<std::uint8_t>(o.board_id);
  c.board.fault_clock = fault_clock(o.process);
  c.platform.nominal_thrust_N = o.thrust_N;
  c.platform.tether.stiffness_N_m = o.tether_stiffness_N_m;  // anchored at the target (0, 0)
  c.platform.tether.noise_std_N = o.tether_noise_N;
  c.platform.table_tilt_rad = o.tilt_rad;
  c.platform.tilt_azimuth_rad = o.tilt_azimuth_rad;
  c.start_I_m = {o.start_x_m, o.start_y_m};
  c.start_theta_rad = o.start_theta_rad;
  c.spin_rate_rad_s = o.spin_rad_s;
  c.seed = o.process.board.seed;
  return c;
}

SafeCameraConfig camera_config(const SafeOptions& o, const std::vector<FaultSpec>& faults) {
  SafeCameraConfig c;
  c.port = static_cast<std::uint16_t>(o.camera_port);
  c.rate_Hz = o.camera_Hz;
  c.latency = std::chrono::nanoseconds{static_cast<std::int64_t>(o.camera_latency_ms * 1e6)};
  try {
    if (!o.calib_file.empty()) c.calibration = load_table_calibration(o.calib_file);
    if (!o.marker_file.empty()) c.marker = load_led_marker(o.marker_file);
  } catch (const ConfigError& e) {
    throw std::invalid_argument(e.what());  // FILE:LINE: what; a bad option, exit code 2
  }
  c.scene.noise_sigma_DN = o.camera_noise_DN;
  c.scene.blur_length_px = o.camera_blur_px;
  c.scene.gain = o.camera_gain;
  c.scene.seed = o.process.board.seed << 32;  // apart from the bench's and the radio's streams
  c.faults = faults;
  return c;
}

std::string mask_text(const sim::ValveMask& mask) { return mask.to_string(); }  // valve 8 first

class SafeEmulator final : public EmulatedBoard, public PoseSource {
 public:
  SafeEmulator(const SafeOptions& o, spdlog::logger& log)
      : o_(o),
        log_(log),
        clock_(make_emulator_clock(o.process.time_scale)),
        start_time_(clock_->now()),
        faults_(safe_faults(o)),
        bench_(bench_config(o, faults_), start_time_),
        loop_(o.process, faults_, *clock_, log),
        next_truth_(start_time_) {
    if (!o.truth_csv.empty()) open_truth();
    camera_ = std::make_unique<SafeCameraFeed>(camera_config(o, faults_), *clock_, *this);
  }

  int run() {
    std::printf("pty %s\ncamera %s\n", loop_.pty_path().c_str(), camera_->url().c_str());
    std::fflush(stdout);  // both machine-readable lines at once
    log_start();
    const std::string reason = loop_.run(*this);
    const timing::TimePoint now = clock_->now();
    {
      const std::lock_guard lock(mutex_);
      bench_.host_lost(now);  // all valves commanded closed
    }
    camera_stats_ = camera_->stats();
    camera_.reset();
    log_summary(reason, now);
    return 0;
  }

  void receive(std::span<const std::byte> bytes, timing::TimePoint at,
               std::vector<protocol::Frame>& out) override {
    const std::lock_guard lock(mutex_);
    bench_.receive(bytes, at, out);
  }
  void tick(timing::TimePoint now, std::vector<protocol::Frame>& out) override {
    const std::lock_guard lock(mutex_);
    bench_.tick(now, out);
    write_truth(now);
  }
  std::optional<timing::TimePoint> next_deadline() const override {
    const std::lock_guard lock(mutex_);
    auto deadline = bench_.next_deadline();
    if (truth_) {
      const timing::TimePoint truth_due = next_truth_ + bench_.board().physics_period();
      if (!deadline || truth_due < *deadline) deadline = truth_due;
    }
    return deadline;
  }
  std::optional<timing::TimePoint> fault_origin() const override {  // the radio's and the camera's
    const std::lock_guard lock(mutex_);
    return bench_.board().fault_origin();
  }
  std::string host_lost(timing::TimePoint now) override {
    const std::lock_guard lock(mutex_);
    bench_.host_lost(now);
    return "all valves commanded closed, " + pose_text(bench_.state());
  }
  void log_events() override;

  vision::PlanarPose pose_at(timing::TimePoint now, timing::TimePoint seen) override {
    const std::lock_guard lock(mutex_);
    bench_.advance_to(now);
    const sim::SafeState s = bench_.state_at(seen).value_or(bench_.state());
    return {s.position_I_m.x(), s.position_I_m.y(), s.theta_rad};
  }

 private:
  static std::string pose_text(const sim::SafeState& s) {
    return fmt::format("pose ({:.4f}, {:.4f}) m {:.4f} rad", s.position_I_m.x(),
                       s.position_I_m.y(), s.theta_rad);
  }

  void open_truth() {
    truth_ = std::make_unique<std::ofstream>(o_.truth_csv);
    if (!*truth_) throw std::runtime_error("cannot write --truth-csv " + o_.truth_csv);
    *truth_ << "t_s,X_m,Y_m,theta_rad,vx_m_s,vy_m_s,theta_rate_rad_s,valves_open,gas_kg,monotonic_s\n";
  }

  // One row per 20 ms of the bench's time, written once the bench has passed it.
  void write_truth(timing::TimePoint now) {
    if (!truth_) return;
    while (next_truth_ + bench_.board().physics_period() <= now) {
      bench_.advance_to(now);
      const sim::SafeState s = bench_.state_at(next_truth_).value_or(bench_.state());
      // monotonic_s: the clock's own time, CLOCK_MONOTONIC at --time-scale 1, so that a
      // session's telemetry (summary.json session_start_monotonic_s) lines up with it.
      *truth_ << fmt::format("{:.3f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{},{:.6f},{:.6f}\n",
                             timing::to_s(next_truth_ - start_time_), s.position_I_m.x(),
                             s.position_I_m.y(), s.theta_rad, s.velocity_I_m_s.x(),
                             s.velocity_I_m_s.y(), s.theta_rate_rad_s,
                             bench_.board().valves_open().to_ulong(), s.gas_mass_kg,
                             timing::to_s(next_truth_.time_since_epoch()));
      next_truth_ += kTruthPeriod;
    }
    truth_->flush();
  }

  void log_start() {
    const ProcessOptions& p = o_.process;
    log_.info(
        "emulate safe: pty {}, camera {}, board id {}, seed {}, {} Bd, latency {} ms + jitter {} "
        "ms, loss {}, corrupt {}, watchdog {} ms, valves open {} ms close {} ms min on {} ms, "
        "thrust {} N, start ({}, {}) m {} rad spin {} rad/s, tether {} N/m noise {} N, tilt {} "
        "rad at {} rad, camera {} Hz latency {} ms noise {} DN blur {} px, time scale {}, fault "
        "clock {}",
        loop_.pty_path(), camera_->url(), o_.board_id, p.board.seed, p.baud_Bd,
        p.board.latency_ms, p.board.jitter_ms, p.board.loss, p.board.corrupt,
        p.board.watchdog_ms, o_.valve_open_ms, o_.valve_close_ms, o_.valve_min_on_ms,
        o_.thrust_N, o_.start_x_m, o_.start_y_m, o_.start_theta_rad, o_.spin_rad_s,
        o_.tether_stiffness_N_m, o_.tether_noise_N, o_.tilt_rad, o_.tilt_azimuth_rad,
        o_.camera_Hz, o_.camera_latency_ms, o_.camera_noise_DN, o_.camera_blur_px, p.time_scale,
        p.fault_clock);
    for (const FaultSpec& f : faults_) log_.info("emulate safe: fault {}", f.text);
  }

  void log_summary(const std::string& reason, timing::TimePoint now);

  const SafeOptions& o_;
  spdlog::logger& log_;
  std::unique_ptr<timing::Clock> clock_;
  timing::TimePoint start_time_;
  std::vector<FaultSpec> faults_;
  mutable std::mutex mutex_;  // guards bench_, next_truth_ and truth_ (camera thread, loop)
  SafeBench bench_;
  BoardProcessLoop loop_;
  timing::TimePoint next_truth_;
  std::unique_ptr<std::ofstream> truth_;
  std::unique_ptr<SafeCameraFeed> camera_;  // last: its thread calls pose_at()
  SafeCameraStats camera_stats_;            // at exit
  ValveBoardStats last_;
  bool last_armed_ = false;
  bool last_watchdog_active_ = false;
};

// Logs what changed in the board since the last look (the board itself does not log).
void SafeEmulator::log_events() {
  const std::lock_guard lock(mutex_);
  const ValveBoardEmulator& board = bench_.board();
  const ValveBoardStats& s = board.stats();
  if (s.watchdog_trips != last_.watchdog_trips) {
    log_.warn("watchdog: no valid valve_command for {} ms: all valves commanded closed (trip {})",
              o_.process.board.watchdog_ms, s.watchdog_trips);
  }
  if (last_watchdog_active_ && !board.watchdog_active()) {
    log_.info("watchdog {}",
              board.armed() ? "cleared by a valid valve_command" : "released: board disarmed");
  }
  if (board.armed() != last_armed_) log_.info("board {}", board.armed() ? "armed" : "disarmed");
  if (s.commands_interlocked != last_.commands_interlocked) {
    log_.warn("interlock: a valve_command opened both sides of an axis; that axis closed ({} so "
              "far)",
              s.commands_interlocked);
  }
  if (s.commands_disarmed > 0 && last_.commands_disarmed == 0) {
    log_.warn("valve_command received while disarmed: all valves held closed (send arm first)");
  }
  if (s.frames_suppressed > 0 && last_.frames_suppressed == 0) {
    log_.warn("board:silent: the board stops transmitting");
  }
  last_ = s;
  last_armed_ = board.armed();
  last_watchdog_active_ = board.watchdog_active();
}

void SafeEmulator::log_summary(const std::string& reason, timing::TimePoint now) {
  const std::lock_guard lock(mutex_);
  const ValveBoardStats& s = bench_.board().stats();
  const auto open_s = bench_.valve_open_time_s();
  const SafeCameraStats& c = camera_stats_;
  log_.info(
      "emulate safe: exit ({}): frames rx {} tx {} (suppressed {}), commands applied {} disarmed "
      "{} interlocked {}, watchdog trips {}, crc errors {}, {}, valve open time [{:.3f}] s "
      "(total {:.3f} s), gas used {:.6f} kg, camera frames rendered {} sent {} dropped {}, final "
      "{}, valves {} at exit (all commanded closed), {:.1f} s",
      reason, s.frames_rx, s.frames_tx, s.frames_suppressed, s.commands_applied,
      s.commands_disarmed, s.commands_interlocked, s.watchdog_trips, s.decoder.crc_errors,
      loop_.radio_summary(), fmt::join(open_s, ", "),
      std::accumulate(open_s.begin(), open_s.end(), 0.0), bench_.gas_used_kg(),
      c.frames_rendered, c.frames_sent, c.frames_dropped, pose_text(bench_.state()),
      mask_text(bench_.board().valves_open()), timing::to_s(now - start_time_));
}

template <typename T>
void add_number(CLI::App& cmd, const std::string& name, T& value, const std::string& help,
                double low, double high) {
  cmd.add_option(name, value, help)->check(CLI::Range(low, high))->capture_default_str();
}

void add_platform_options(CLI::App& cmd, SafeOptions& o) {
  add_number(cmd, "--start-x-m", o.start_x_m, "Start X on the table [m]", -1.5, 1.5);
  add_number(cmd, "--start-y-m", o.start_y_m, "Start Y on the table [m]", -1.0, 1.0);
  add_number(cmd, "--start-theta-rad", o.start_theta_rad, "Start heading [rad]", -10.0, 10.0);
  add_number(cmd, "--spin-rad-s", o.spin_rad_s, "Start spin rate [rad/s]", -10.0, 10.0);
  add_number(cmd, "--thrust-n", o.thrust_N, "Thrust of one valve at regulator pressure [N]",
             1e-4, 10.0);
  add_number(cmd, "--tether-stiffness-n-m", o.tether_stiffness_N_m,
             "Air-hose tether spring toward the target (0, 0) [N/m]", 0.0, 100.0);
  add_number(cmd, "--tether-noise-n", o.tether_noise_N,
             "Tether random force sigma per table axis, redrawn at 10 Hz [N]", 0.0, 1.0);
  add_number(cmd, "--tilt-rad", o.tilt_rad, "Residual table tilt [rad]", 0.0, 0.01);
  add_number(cmd, "--tilt-azimuth-rad", o.tilt_azimuth_rad,
             "Downhill direction in the table frame [rad]", -10.0, 10.0);
  add_number(cmd, "--valve-open-ms", o.valve_open_ms, "Valve opening delay [ms]", 0.0, 1000.0);
  add_number(cmd, "--valve-close-ms", o.valve_close_ms, "Valve closing delay [ms]", 0.0, 1000.0);
  add_number(cmd, "--valve-min-on-ms", o.valve_min_on_ms, "Minimum coil on-time [ms]", 0.0,
             1000.0);
}

void add_camera_options(CLI::App& cmd, SafeOptions& o) {
  add_number(cmd, "--camera-port", o.camera_port, "Camera MJPEG port on 127.0.0.1 (0: any free)",
             0, 65535);
  add_number(cmd, "--camera-hz", o.camera_Hz, "Camera frame rate [Hz]", 0.1, 200.0);
  add_number(cmd, "--camera-latency-ms", o.camera_latency_ms,
             "A frame shows the platform this long before it is sent [ms]", 0.0, 1000.0);
  cmd.add_option("--calib", o.calib_file,
                 "Table calibration TOML (default: the nominal camera of config/safe_camera.toml)")
      ->check(CLI::ExistingFile);
  cmd.add_option("--marker", o.marker_file, "LED marker TOML (default: the 3-LED marker)")
      ->check(CLI::ExistingFile);
  add_number(cmd, "--camera-noise-dn", o.camera_noise_DN, "Sensor noise sigma [DN]", 0.0, 50.0);
  add_number(cmd, "--camera-blur-px", o.camera_blur_px, "Motion blur length [px] (0: none)", 0.0,
             30.0);
  add_number(cmd, "--camera-gain", o.camera_gain, "Exposure x gain on the whole signal", 0.05,
             20.0);
}

void add_safe_options(CLI::App& cmd, SafeOptions& o) {
  add_number(cmd, "--board-id", o.board_id, "Board id the board answers to (1..254)", 1, 254);
  add_process_options(cmd, o.process,
                      {.command_name = "valve_command",
                       .safe_state = "all valves closed",
                       .fault_kinds = "valveN:stuck, valveN:fail, link:loss=P, link:corrupt=P, "
                                      "link:drop, link:latency=MS, board:silent, camera:drop"});
  add_platform_options(cmd, o);
  add_camera_options(cmd, o);
  cmd.add_option("--truth-csv", o.truth_csv,
                 "Write the true platform state at 50 Hz (t_s, X_m, Y_m, theta_rad, vx_m_s, "
                 "vy_m_s, theta_rate_rad_s, valves_open mask, gas_kg, monotonic_s)");
}

}  // namespace

void add_emulate_safe_command(CLI::App& emulate, int& exit_code) {
  auto options = std::make_shared<SafeOptions>();
  auto* safe = emulate.add_subcommand(
      "safe", "SAFE valve board, platform physics and overhead camera (prints \"pty /dev/pts/N\" "
              "then \"camera URL\")");
  add_safe_options(*safe, *options);
  safe->callback([options, &exit_code] {
    run_emulator(options->process, "safe", exit_code, [&options](spdlog::logger& log) {
      SafeEmulator emulator(*options, log);
      return emulator.run();
    });
  });
}

}  // namespace hilstation::daemon
