#include "daemon/session/rwa/rwa_session.hpp"


#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <stdexcept>
#include <thread>
#include <variant>

#include <spdlog/spdlog.h>

#include <Eigen/SVD>

#include "controllers/common/alpha_beta_estimator.hpp"
#include "controllers/rwa/controllability.hpp"
#include "controllers/rwa/gain_profiles.hpp"
#include "controllers/rwa/wheel_offset_observer.hpp"
#include "daemon/core/realtime.hpp"
#include "daemon/core/scheduler.hpp"
#include "daemon/emulator/wheel_board_emulator.hpp"
#include "daemon/session/board_link.hpp"
#include "daemon/session/emulator_process.hpp"
#include "daemon/session/rwa/rwa_metrics.hpp"
#include "daemon/session/rwa/rwa_model.hpp"
#include "daemon/session/rwa/rwa_plots.hpp"
#include "daemon/session/rwa/rwa_telemetry.hpp"
#include "daemon/session/session_support.hpp"
#include "daemon/telemetry/events_log.hpp"
#include "daemon/telemetry/telemetry_recorder.hpp"
#include "drivers/link_config.hpp"
#include "drivers/wheel_board_client.hpp"
#include "protocol/frame_encoder.hpp"
#include "sim/attitude/spacecraft.hpp"
#include "sim/common/quaternion.hpp"
#include "timing/clock.hpp"

namespace hilstation::daemon {

namespace {

using namespace std::chrono_literals;
using controllers::GainProfile;
using drivers::Versioned;
using drivers::WheelReport;
using nlohmann::ordered_json;

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

std::int64_t to_ns(timing::TimePoint t) { return t.time_since_epoch().count(); }

// ---------------------------------------------------------------------------------------------
// What the control cycle needs from the wheels: send voltages, read the newest speed report,
// and bring them to a safe 0 V at the end. Two implementations: the board behind a link (HIL,
// emulator process) and the board emulated in process (simulate).
class WheelPort {
 public:
  virtual ~WheelPort() = default;
  virtual void command(std::span<const double> voltage_V, timing::TimePoint now) noexcept = 0;
  virtual std::optional<Versioned<WheelReport>> latest(timing::TimePoint now) noexcept = 0;
  // Sequence number of the newest command sent (a report's ack_seq names the one it answers).
  [[nodiscard]] virtual std::uint16_t last_command_seq() const noexcept = 0;
  [[nodiscard]] virtual drivers::LinkStats link_stats() const noexcept = 0;
  [[nodiscard]] virtual bool failed() const noexcept = 0;
  [[nodiscard]] virtual std::string failure() const = 0;
  virtual drivers::DeactivateResult safe_stop() = 0;
};

class BoardLinkPort final : public WheelPort {
 public:
  BoardLinkPort(const drivers::LinkConfig& link, std::uint8_t board_id, int wheel_count,
                double handshake_timeout_s, spdlog::logger& logger)
      : link_(link, logger), client_(link_.framed(), board_id, wheel_count, logger) {
    const auto timeout = std::chrono::milliseconds(static_cast<long>(handshake_timeout_s * 1000.0));
    try {
      info_ = client_.configure(timeout);
      client_.activate(timeout);
    } catch (...) {
      link_.shutdown();
      throw;
    }
  }
  // The I/O thread calls into client_: it stops before client_ goes.
  ~BoardLinkPort() override { link_.shutdown(); }

  void command(std::span<const double> voltage_V, timing::TimePoint) noexcept override {
    (void)client_.command_voltages(voltage_V);
  }
  std::optional<Versioned<WheelReport>> latest(timing::TimePoint) noexcept override {
    return client_.latest_report();
  }
  std::uint16_t last_command_seq() const noexcept override { return client_.last_command_seq(); }
  drivers::LinkStats link_stats() const noexcept override { return link_.stats(); }
  bool failed() const noexcept override { return client_.link_failed(); }
  std::string failure() const override { return client_.link_error(); }
  drivers::DeactivateResult safe_stop() override {
    auto result = client_.deactivate(1000ms);
    link_.drain_tx(200ms);  // the disarm frame leaves before the transport closes
    return result;
  }
  [[nodiscard]] const drivers::BoardInfo& info() const noexcept { return info_; }

 private:
  BoardLink link_;
  drivers::WheelBoardClient client_;
  drivers::BoardInfo info_;
};

// The wheel board of the emulator, driven frame by frame from the control thread on the
// session's manual clock: same board rules, same wheel physics, no bytes and no radio.
class InProcessBoardPort final : public WheelPort {
 public:
  InProcessBoardPort(WheelBoardConfig config, std::uint64_t seed, timing::TimePoint now)
      : rng_(seed), board_(std::move(config), rng_, now) {
    out_.reserve(16);
    deliver(protocol::Hello{.board_kind = protocol::BoardKind::Host}, now);
    deliver(protocol::Arm{.armed = true}, now);
  }

  void command(std::span<const double> voltage_V, timing::TimePoint now) noexcept override {
    protocol::WheelVoltage cmd;
    cmd.wheel_count = static_cast<std::uint8_t>(board_.wheel_count());
    for (std::size_t i = 0; i < board_.wheel_count(); ++i) {
      cmd.voltage_V[i] = std::isfinite(voltage_V[i]) ? static_cast<float>(voltage_V[i]) : 0.0F;
    }
    last_cmd_seq_ = seq_;
    deliver(cmd, now);
  }
  std::optional<Versioned<WheelReport>> latest(timing::TimePoint now) noexcept override {
    out_.clear();
    board_.tick(now, out_);
    absorb(now);
    if (generation_ == 0) return std::nullopt;
    return Versioned<WheelReport>{report_, generation_};
  }
  std::uint16_t last_command_seq() const noexcept override { return last_cmd_seq_; }
  drivers::LinkStats link_stats() const noexcept override {
    drivers::LinkStats s;
    s.frames_tx = board_.stats().frames_rx;
    s.frames_rx = board_.stats().frames_tx;
    return s;
  }
  bool failed() const noexcept override { return false; }
  std::string failure() const override { return {}; }
  drivers::DeactivateResult safe_stop() override {
    const std::array<double, protocol::kMaxWheels> zero{};
    command(zero, last_now_);
    return drivers::DeactivateResult{.acknowledged = report_.ack_seq == last_cmd_seq_,
                                     .waited = 0ms};
  }

 private:
  void deliver(protocol::Message message, timing::TimePoint now) {
    out_.clear();
    board_.tick(now, out_);
    board_.on_frame(protocol::Frame{.board_id = 1, .seq = seq_++, .message = std::move(message)},
                    now, out_);
    absorb(now);
  }
  void absorb(timing::TimePoint now) {
    last_now_ = now;
    for (const auto& frame : out_) {
      if (const auto* s = std::get_if<protocol::WheelSpeed>(&frame.message)) {
        report_ = WheelReport{.wheel_count = s->wheel_count,
                              .speed_rad_s = s->speed_rad_s,
                              .status = s->status,
                              .ack_seq = s->ack_seq,
                              .t_rx_ns = to_ns(now)};
        ++generation_;
      }
    }
  }

  std::mt19937_64 rng_;
  WheelBoardEmulator board_;
  std::vector<protocol::Frame> out_;
  WheelReport report_;
  std::uint64_t generation_ = 0;
  std::uint16_t seq_ = 0;
  std::uint16_t last_cmd_seq_ = 0;
  timing::TimePoint last_now_{};
};

// Wire bytes of one command and one report for n wheels, from the encoder itself.
std::size_t cycle_wire_bytes(int wheels) {
  protocol::WheelVoltage cmd{.wheel_count = static_cast<std::uint8_t>(wheels)};
  protocol::WheelSpeed rep{.wheel_count = static_cast<std::uint8_t>(wheels)};
  return protocol::encode({.message = cmd})->size + protocol::encode({.message = rep})->size;
}

void check_link_budget(const RwaConfig& c) {
  const double cycle_bytes = static_cast<double>(cycle_wire_bytes(c.wheel_count()));
  const double status_bytes_s = 19.0;  // board_status at 1 Hz
  const double needed_B_s = c.rate_Hz * cycle_bytes + status_bytes_s;
  const double channel_B_s = c.baud_Bd / 10.0;  // 8N1; half-duplex radio: both directions
  if (needed_B_s > c.max_link_utilisation * channel_B_s) {
    char text[512];
    std::snprintf(text, sizeof text,
                  "link budget exceeded: %.0f Hz x %.0f bytes per cycle (command + report) + "
                  "%.0f B/s status = %.0f B/s, but %u Bd carries %.0f B/s and link.max_utilisation"
                  " = %.2f allows %.0f B/s; lower loop.rate_hz to %.0f Hz or raise the baud rate",
                  c.rate_Hz, cycle_bytes, status_bytes_s, needed_B_s, c.baud_Bd, channel_B_s,
                  c.max_link_utilisation, c.max_link_utilisation * channel_B_s,
                  std::floor((c.max_link_utilisation * channel_B_s - status_bytes_s) / cycle_bytes));
    throw std::runtime_error(text);
  }
}

std::vector<std::string> emulator_arguments(const RwaRunRequest& r) {
  const RwaConfig& c = r.config;
  const EmulatorOptions& e = c.emulator;
  std::vector<std::string> args = {
      "emulate", "rwa",
      "--wheels", std::to_string(c.wheel_count()),
      "--board-id", std::to_string(c.board_id),
      "--profile", std::string(controllers::to_string(c.profile)),
      "--baud", std::to_string(c.baud_Bd),
      "--latency-ms", std::to_string(e.latency_ms),
      "--jitter-ms", std::to_string(e.jitter_ms),
      "--loss", std::to_string(e.loss),
      "--corrupt", std::to_string(e.corrupt),
      "--tach-quantum-rad-s", std::to_string(e.tach_quantum_rad_s),
      "--tach-noise-rad-s", std::to_string(e.tach_noise_rad_s),
      "--tach-delay-ms", std::to_string(e.tach_delay_ms),
      "--watchdog-ms", std::to_string(e.watchdog_ms),
      "--seed", std::to_string(e.seed)};
  for (const auto& f : r.board_faults) {
    args.push_back("--fault");
    args.push_back(f);
  }
  return args;
}

void validate_host_faults(const std::vector<FaultSpec>& faults, int wheels) {
  if (faults.size() > 32) {
    throw std::runtime_error(std::to_string(faults.size()) +
                             " host faults given; a session takes at most 32 (one telemetry bit each)");
  }
  for (const auto& f : faults) {
    const bool ok =
        (f.target == FaultTarget::Wheel && f.channel <= wheels && f.kind != FaultKind::Short) ||
        (f.target == FaultTarget::Link &&
         (f.kind == FaultKind::Loss || f.kind == FaultKind::Drop)) ||
        (f.target == FaultTarget::Board && f.kind == FaultKind::Silent);
    if (!ok) {
      throw std::runtime_error(
          "fault \"" + f.text +
          "\" cannot be applied by the daemon in an RWA session with " + std::to_string(wheels) +
          " wheels (host side: wheelN bias/scale/fail/stuck, link loss/drop, board:silent; "
          "shorted windings, link latency and corruption belong on the board: [faults] board "
          "or `hilstation emulate --fault`)");
    }
  }
}

// Wheel bias (RwaConfig::wheel_bias_rad_s). Above the speed where the back-EMF equals the dead
// band (band/Kb, about 134 rad/s) every small torque of either sign is reachable with a voltage
// outside the band (regenerative braking below Kb*Omega, drive above it); below it small
// accelerating torques fall into the gap. Each wheel gets at least 1.4 x band/Kb, room for the
// momentum it trades with the body. With a redundant wheel the bias lies along the null space
// of A Jw, so it stores no momentum and a slew does not move it between wheels; with three
// wheels it is a momentum bias (all wheels the same way).
controllers::WheelVector wheel_bias(const RwaConfig& cfg, const controllers::WheelDistribution& A,
                                    const std::vector<sim::WheelMotorParams>& motors) {
  constexpr double kBiasOverBandSpeed = 1.4;
  const int n = cfg.wheel_count();
  controllers::WheelVector floor_rad_s(n);
  for (int i = 0; i < n; ++i) {
    floor_rad_s[i] = cfg.wheel_bias_rad_s ? *cfg.wheel_bias_rad_s
                     : cfg.profile == GainProfile::lab
                         ? kBiasOverBandSpeed * motors[i].dead_zone_V /
                               motors[i].back_emf_constant_V_s_rad
                         : 0.0;
  }
  if (n <= 3 || floor_rad_s.maxCoeff() == 0.0) return floor_rad_s;
  Eigen::Matrix<double, 3, Eigen::Dynamic> AJw = A.matrix().leftCols(n);
  for (int i = 0; i < n; ++i) AJw.col(i) *= motors[i].rotor_inertia_kg_m2;
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(AJw, Eigen::ComputeFullV);
  const Eigen::VectorXd null = svd.matrixV().col(n - 1);
  double scale = 0.0;
  for (int i = 0; i < n; ++i) {
    if (std::abs(null[i]) < 1e-9) return floor_rad_s;  // a wheel outside the null space
    scale = std::max(scale, floor_rad_s[i] / std::abs(null[i]));
  }
  controllers::WheelVector bias(n);
  for (int i = 0; i < n; ++i) bias[i] = scale * null[i];
  return bias;
}

struct SpinUp {
  bool ran = false;
  bool reached = true;
  double time_s = 0.0;
};

// Before the session starts (the simulated body is not integrated yet) the wheels are brought
// to their bias speed with a feed-forward of the back-EMF and friction plus a proportional term.
SpinUp spin_up(WheelPort& port, timing::Clock& clock, const controllers::WheelVector& bias_rad_s,
               const std::vector<sim::WheelMotorParams>& motors, std::chrono::nanoseconds period) {
  SpinUp result;
  if (bias_rad_s.cwiseAbs().maxCoeff() == 0.0) return result;
  result.ran = true;
  result.reached = false;
  const int n = static_cast<int>(bias_rad_s.size());
  const timing::TimePoint start = clock.now();
  timing::TimePoint deadline = start;
  std::uint64_t generation = 0;
  int settled_reports = 0;
  // The last command is repeated every period (it keeps the board's watchdog fed through a
  // lost frame) and recomputed whenever a fresh report arrives.
  std::array<double, sim::kMaxWheels> volts{};
  while (clock.now() - start < 10s && !StopSignals::flag().load() && !port.failed()) {
    const timing::TimePoint now = clock.now();
    if (const auto report = port.latest(now); report && report->generation != generation) {
      generation = report->generation;
      bool settled = true;
      for (int i = 0; i < n; ++i) {
        const auto& m = motors[i];
        const double speed = report->value.speed_rad_s[i];
        const double target = bias_rad_s[i];
        const double friction_V = m.armature_resistance_ohm / m.torque_constant_Nm_A *
                                  (m.coulomb_friction_Nm + m.viscous_friction_Nm_s_rad * std::abs(target));
        volts[i] = std::clamp(m.back_emf_constant_V_s_rad * target +
                                  std::copysign(friction_V, target) + 0.02 * (target - speed),
                              -m.voltage_limit_V, m.voltage_limit_V);
        settled = settled && std::abs(speed - target) < 5.0;
      }
      settled_reports = settled ? settled_reports + 1 : 0;
      if (settled_reports >= 10) {
        result.reached = true;
        break;
      }
    }
    port.command(volts, now);
    deadline += period;
    clock.sleep_until(deadline);
  }
  result.time_s = std::chrono::duration<double>(clock.now() - start).count();
  return result;
}

}  // namespace

int run_rwa_session(const RwaRunRequest& request) {
  const RwaConfig& cfg = request.config;
  const int n = cfg.wheel_count();
  validate_host_faults(request.host_faults, n);
  check_link_budget(cfg);

  const std::filesystem::path dir = prepare_run_directory(cfg.out_dir, cfg.name, cfg.source);
  const auto session_logger = make_session_logger(dir);
  spdlog::logger& logger = *session_logger;

  // ---- Models and control law ----------------------------------------------------------
  const auto A = controllers::WheelDistribution::of(cfg.configuration);
  const sim::SpacecraftParams params = spacecraft_params_of(cfg, A);
  if (const auto status = sim::check_params(params); status != sim::SpacecraftParamsStatus::Ok) {
    throw std::runtime_error("spacecraft model for " + std::string(configuration_name(cfg.configuration)) +
                             " with the " + std::string(controllers::to_string(cfg.profile)) +
                             " profile: " + sim::to_string(status) +
                             (status == sim::SpacecraftParamsStatus::InertiaNotPositiveDefinite
                                  ? "; use --profile lab"
                                  : ""));
  }
  const sim::SpacecraftModel model(params);
  std::vector<sim::WheelMotorParams> motors(params.wheels.begin(), params.wheels.begin() + n);

  const controllers::WheelVector bias_rad_s = wheel_bias(cfg, A, motors);
  auto profile = controllers::control_profile(cfg.profile);
  profile.null_space_target_rad_s = bias_rad_s;
  AttitudeLawVariant law = make_attitude_law(cfg.law, profile, A, params, model);
  const double voltage_limit_V = motors[0].voltage_limit_V;
  // Lab: each wheel's voltage offset is estimated from its tachometer and taken off its
  // commands (controllers/wheel_offset_observer.hpp); thesis: off, the law alone copes.
  const double offset_observer_Hz =
      cfg.offset_observer_Hz.value_or(cfg.profile == GainProfile::lab ? 5.0 : 0.0);
  std::vector<controllers::WheelOffsetObserver> offset_observers;
  for (int i = 0; i < n; ++i) {
    offset_observers.push_back(value_or_throw(
        controllers::WheelOffsetObserver::make(motors[i], {.bandwidth_Hz = offset_observer_Hz},
                                               1.0 / cfg.rate_Hz),
        "wheel offset observer"));
  }
  std::array<bool, sim::kMaxWheels> offset_reported{};
  std::array<double, sim::kMaxWheels> offset_max_abs_V{};

  // ---- Clock, board, recorder ----------------------------------------------------------
  timing::SteadyClock steady_clock;
  timing::ManualClock manual_clock;
  timing::Clock& clock = request.mode == SessionMode::Simulate ? static_cast<timing::Clock&>(manual_clock)
                                                       : static_cast<timing::Clock&>(steady_clock);
  EventsLog events(dir / "events.log", clock);
  events.write(EventLevel::Info, "session",
               "RWA session " + cfg.name + ", configuration " +
                   std::string(configuration_name(cfg.configuration)) + ", profile " +
                   std::string(controllers::to_string(cfg.profile)) + ", mode " +
                   (request.mode == SessionMode::Simulate ? "simulate" : "hil"));

  std::unique_ptr<EmulatorProcess> emulator;
  std::unique_ptr<WheelPort> port;
  std::string link_name;
  if (request.mode == SessionMode::Simulate) {
    port = std::make_unique<InProcessBoardPort>(wheel_board_config(n, model_profile(cfg.profile), cfg.emulator,
                                                                   parse_fault_specs(request.board_faults)),
                                                cfg.emulator.seed, clock.now());
    link_name = "in-process";
  } else {
    drivers::LinkConfig link;
    if (request.start_emulator || cfg.link == "emulate") {
      emulator = std::make_unique<EmulatorProcess>(request.hilstation_binary,
                                                   emulator_arguments(request),
                                                   dir / "emulator.log", 10s);
      events.write(EventLevel::Info, "emulator", "started on " + emulator->pty_path());
      link = drivers::PtyLink{.path = emulator->pty_path(), .baud_rate_Bd = std::nullopt};
      link_name = "pty:" + emulator->pty_path();
    } else {
      auto parsed = drivers::parse_link_spec(cfg.link);
      if (!parsed) throw std::runtime_error("link.device: " + parsed.error());
      link = parsed.value();
      link_name = cfg.link;
    }
    port = std::make_unique<BoardLinkPort>(link, cfg.board_id, n, cfg.handshake_timeout_s, logger);
  }

  RecorderOptions recorder_options;
  recorder_options.csv_path = dir / "telemetry.csv";
  recorder_options.channel_count = n;
  recorder_options.events = &events;
  for (const auto& f : request.host_faults) recorder_options.fault_labels.push_back(f.text);
  RwaTelemetryRecorder recorder(recorder_options);
  recorder.start();

  // ---- Real-time setup ------------------------------------------------------------------
  RealtimeSetup rt;
  if (request.mode == SessionMode::Hil && cfg.realtime_priority > 0) {
    rt = try_realtime(cfg.realtime_priority);
    if (!rt.fully_realtime()) logger.warn("real-time setup incomplete: {}", rt.summary());
    events.write(rt.fully_realtime() ? EventLevel::Info : EventLevel::Warn, "realtime", rt.summary());
  }

  std::optional<StopSignals> stop_signals(std::in_place);

  // ---- The control cycle (design.md §3) -------------------------------------------------
  const auto period = std::chrono::nanoseconds(static_cast<long>(1e9 / cfg.rate_Hz));
  const double period_s = 1.0 / cfg.rate_Hz;
  // Tachometer speed -> smoothed speed and acceleration (thesis §4.3: "smoothed and
  // differentiated"), a critically damped alpha-beta tracker per wheel.
  std::vector<controllers::AlphaBetaEstimator> estimators;
  for (int i = 0; i < n; ++i) {
    estimators.push_back(value_or_throw(
        controllers::AlphaBetaEstimator::make(cfg.speed_filter_Hz, period_s), "speed estimator"));
  }
  const int substeps = std::max(1, static_cast<int>(std::ceil(period_s / 0.002)));

  const Eigen::Vector3d qv0(cfg.q0_vector[0], cfg.q0_vector[1], cfg.q0_vector[2]);
  sim::SpacecraftState x =
      model.state_held_in_lvlh(sim::Quaternion(qv0.x(), qv0.y(), qv0.z(),
                                               std::sqrt(std::max(0.0, 1.0 - qv0.squaredNorm()))));
  Eigen::Vector3d omega_dot_prev = Eigen::Vector3d::Zero();
  std::array<double, sim::kMaxWheels> held_V{};
  std::array<double, sim::kMaxWheels> last_V{};
  std::array<bool, sim::kMaxWheels> was_stuck{};
  std::mt19937_64 host_rng(cfg.emulator.seed ^ 0x9E3779B97F4A7C15ULL);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::uint64_t last_generation = 0;
  double last_report_s = 0.0;
  std::string stop_reason = "completed";
  controllers::WheelMask believed_healthy;
  for (int i = 0; i < n; ++i) believed_healthy.set(i);
  auto controllability = controllers::analyze_controllability(A, believed_healthy);
  auto worst_controllability = controllability;
  double worst_controllability_t_s = 0.0;
  std::uint64_t stale_cycles = 0;
  std::array<bool, sim::kMaxWheels> board_reports_failed{};  // from the newest fresh report
  drivers::LatestValue<RwaTelemetry> live;

  timing::TimePoint start{};
  bool started = false;
  LoopTiming timing{.period = period,
                    .overrun = cfg.overrun,
                    .max_duration = std::chrono::nanoseconds(static_cast<long>(cfg.duration_s * 1e9)),
                    .publish_every_cycles = static_cast<std::uint64_t>(cfg.rate_Hz)};
  Scheduler scheduler(clock, timing, &StopSignals::flag());

  std::optional<ProgressLine> progress;
  if (request.progress) {
    progress.emplace([&live, &cfg](std::string& text, double& t_s) {
      const auto rec = live.try_get();
      if (!rec) return false;
      const RwaTelemetry& r = rec->value;
      t_s = r.t_s;
      char line[256];
      int used = std::snprintf(line, sizeof line,
                               "[%6.1f/%.0f s] euler [%+7.3f %+7.3f %+7.3f] deg  rho %.3f  wheels [",
                               r.t_s, cfg.duration_s, r.euler321_deg[0], r.euler321_deg[1],
                               r.euler321_deg[2], r.rho);
      for (int i = 0; i < r.wheel_count && used > 0 && used < 200; ++i) {
        used += std::snprintf(line + used, sizeof line - static_cast<std::size_t>(used), "%s%+6.0f",
                              i ? " " : "", r.wheel_speed_rad_s[i]);
      }
      text = line;
      text += "] rad/s  overruns " + std::to_string(r.overruns);
      return true;
    });
  }

  const SpinUp spin = spin_up(*port, clock, bias_rad_s, motors, period);
  if (spin.ran) {
    events.write(spin.reached ? EventLevel::Info : EventLevel::Warn, "spin_up",
                 spin.reached ? "wheels at their bias speed after " + std::to_string(spin.time_s) + " s"
                              : "wheels did not reach their bias speed within the spin-up time");
  }
  if (!spin.reached) {
    StopSignals::request();  // the session does not start; the safe stop below runs
  }

  std::uint64_t overruns_seen = 0;
  std::uint64_t link_rx_frames = 0;
  const auto cycle = [&](timing::TimePoint now, std::chrono::nanoseconds tick_period,
                         std::uint64_t index) noexcept -> CycleResult {
    if (!started) {
      start = now - index * period;
      started = true;
      events.set_session_start(start);
    }
    const double t = std::chrono::duration<double>(now - start).count();
    const double dt = std::chrono::duration<double>(tick_period).count();
    RwaTelemetry rec;
    rec.t_s = std::chrono::duration<double>(index * period).count();
    rec.wheel_count = n;

    // Faults active this cycle (host side).
    std::uint32_t fault_flags = 0;
    bool link_drop = false, board_silent = false, drop_command = false;
    std::array<double, sim::kMaxWheels> bias_V{}, scale{1, 1, 1, 1};
    std::array<bool, sim::kMaxWheels> failed{}, stuck{};
    for (std::size_t k = 0; k < request.host_faults.size(); ++k) {
      const FaultSpec& f = request.host_faults[k];
      if (!f.active_at(rec.t_s)) continue;
      fault_flags |= 1u << k;
      const int w = f.channel - 1;
      switch (f.kind) {
        case FaultKind::Bias: bias_V[w] += f.value; break;
        case FaultKind::Scale: scale[w] *= f.value; break;
        case FaultKind::Fail: failed[w] = true; break;
        case FaultKind::Stuck: stuck[w] = true; break;
        case FaultKind::Loss: drop_command = drop_command || uniform(host_rng) < f.value; break;
        case FaultKind::Drop: link_drop = true; break;
        case FaultKind::Silent: board_silent = true; break;
        default: break;
      }
    }
    rec.fault_flags = fault_flags;

    // 1. Newest tachometer speeds -> smoothed speed and acceleration -> reaction torque.
    const auto report = (link_drop || board_silent) ? std::nullopt : port->latest(now);
    const bool fresh = report && report->generation != last_generation;
    if (fresh) {
      last_generation = report->generation;
      last_report_s = rec.t_s;
      for (int i = 0; i < n; ++i) {
        estimators[i].update(report->value.speed_rad_s[i]);
        offset_observers[i].correct(report->value.speed_rad_s[i], report->value.ack_seq);
      }
      for (int i = 0; i < n; ++i) {
        const std::uint8_t s = report->value.status[i];
        board_reports_failed[i] = (s & protocol::wheel_flag::kFailed) != 0;
        if (s & protocol::wheel_flag::kWatchdogZeroed) rec.status_flags |= rwa_status::kWatchdogActive;
        if (s & protocol::wheel_flag::kVoltageLimited) rec.status_flags |= rwa_status::kVoltageLimited;
        if (s & protocol::wheel_flag::kSpeedLimited) rec.status_flags |= rwa_status::kSpeedLimited;
      }
    } else {
      ++stale_cycles;
      rec.status_flags |= rwa_status::kReportStale;
      for (int i = 0; i < n; ++i) estimators[i].coast();
    }
    sim::SpacecraftInput input;
    input.drive = sim::WheelDrive::ReactionTorque;
    for (int i = 0; i < n; ++i) {
      x.wheel_speed_rad_s[i] = estimators[i].value();
      // S-1 (FLAG-1): tau_rw = -Jw (dOmega/dt + a_i^T domega_BI/dt), previous step's domega.
      const double tau = -model.wheel_inertia_kg_m2()[i] *
                         (estimators[i].rate() + A.matrix().col(i).dot(omega_dot_prev));
      input.reaction_torque_Nm[i] = failed[i] ? 0.0 : scale[i] * tau;
      rec.wheel_speed_rad_s[i] = estimators[i].value();
      rec.reaction_torque_Nm[i] = input.reaction_torque_Nm[i];
    }

    // 2. Integrate the spacecraft over the period (Eqs. 4.4, 4.7) with A tau_rw + tau_e.
    const Eigen::Vector3d omega_before = x.omega_BI_B_rad_s;
    const double h = dt / substeps;
    for (int s = 0; s < substeps; ++s) x = model.step(t + s * h, x, input, h);
    omega_dot_prev = (x.omega_BI_B_rad_s - omega_before) / dt;
    const Eigen::Vector3d torque_B = A.matrix().leftCols(n) * input.reaction_torque_Nm.head(n);

    // 3. Controllability of the wheels believed healthy.
    controllers::WheelMask healthy;
    for (int i = 0; i < n; ++i) {
      healthy.set(i, !failed[i] && !board_reports_failed[i]);
    }
    if (healthy != believed_healthy) {
      believed_healthy = healthy;
      controllability = controllers::analyze_controllability(A, healthy);
      if (auto* smc = std::get_if<controllers::SlidingModeAttitudeController>(&law)) {
        if (cfg.profile == GainProfile::lab) {
          smc->set_wheel_effectiveness(controllers::effectiveness_from_mask(healthy, n));
        }
      }
      if (controllability.rank < worst_controllability.rank) {
        worst_controllability = controllability;
        worst_controllability_t_s = rec.t_s;
      }
      recorder.post_event({.t_s = rec.t_s,
                           .level = controllability.rank < 3 ? EventLevel::Warn : EventLevel::Info,
                           .text = controllability.rank < 3
                                       ? "controllability lost: healthy wheels span fewer than 3 axes, rank"
                                       : "healthy wheel set changed, rank",
                           .value = static_cast<double>(controllability.rank)});
    }
    if (controllability.rank < 3) rec.status_flags |= rwa_status::kUncontrollable;

    // 4. Attitude law (Eqs. 4.29, 4.39, 4.40 or 4.60) and voltages (Eq. 4.28).
    const Eigen::Vector3d omega_LI_B = sim::orbit_rate_B_rad_s(x.q_BL, params.orbit_rate_rad_s);
    const auto error = controllers::make_attitude_error(x.q_BL, model.omega_BL_B_rad_s(x), omega_LI_B);
    controllers::WheelVector speeds(n);
    for (int i = 0; i < n; ++i) speeds[i] = estimators[i].value();
    const controllers::AttitudeCommand command =
        std::visit([&](auto& l) { return l.update(error, speeds, dt); }, law);
    if (const auto* smc = std::get_if<controllers::SlidingModeAttitudeController>(&law)) {
      const auto& st = smc->status();
      for (int k = 0; k < 3; ++k) rec.sigma_B_rad_s[k] = st.sigma_B_rad_s[k];
      rec.rho = st.rho;
    }

    // 5. Host-side faults on the voltages, clamp, send.
    std::array<double, sim::kMaxWheels> volts{}, intended_V{};
    bool finite = command.valid && x.q_BL.allFinite() && x.omega_BI_B_rad_s.allFinite();
    for (int i = 0; i < n; ++i) {
      const double offset_V = offset_observers[i].offset_V();
      double v = command.valid ? command.wheel_voltage_V[i] - offset_V : 0.0;
      intended_V[i] = std::clamp(v, -voltage_limit_V, voltage_limit_V);
      offset_max_abs_V[i] = std::max(offset_max_abs_V[i], std::abs(offset_V));
      if (offset_reported[i] != (std::abs(offset_V) > (offset_reported[i] ? 0.025 : 0.05))) {
        offset_reported[i] = !offset_reported[i];
        recorder.post_event({.t_s = rec.t_s,
                             .level = offset_reported[i] ? EventLevel::Warn : EventLevel::Info,
                             .text = offset_reported[i]
                                         ? "voltage offset estimated on a wheel (compensated), wheel"
                                         : "wheel voltage offset back below 25 mV, wheel",
                             .value = static_cast<double>(i + 1)});
      }
      v += bias_V[i];
      if (failed[i]) v = 0.0;
      if (stuck[i] && !was_stuck[i]) held_V[i] = last_V[i];
      if (stuck[i]) v = held_V[i];
      was_stuck[i] = stuck[i];
      v = std::clamp(v, -voltage_limit_V, voltage_limit_V);
      finite = finite && std::isfinite(v);
      volts[i] = std::isfinite(v) ? v : 0.0;
      last_V[i] = volts[i];
      rec.voltage_cmd_V[i] = volts[i];
    }
    if (!link_drop && !drop_command) port->command(volts, now);
    // The observers predict with what the controller meant: the faults act downstream.
    for (int i = 0; i < n; ++i) offset_observers[i].predict(intended_V[i], port->last_command_seq());

    // 6. Telemetry.
    // A state that went non-finite is recorded as NaN, not as the identity the quaternion
    // normalisation makes of it.
    const bool state_finite = x.q_BL.allFinite() && x.omega_BI_B_rad_s.allFinite();
    for (int k = 0; k < 4; ++k) rec.q_BL[k] = state_finite ? x.q_BL[k] : std::nan("");
    const Eigen::Vector3d euler = state_finite ? Eigen::Vector3d(sim::euler321_from_quat(x.q_BL) * kRadToDeg)
                                               : Eigen::Vector3d::Constant(std::nan(""));
    for (int k = 0; k < 3; ++k) {
      rec.euler321_deg[k] = euler[k];
      rec.omega_e_B_rad_s[k] = error.omega_e_B_rad_s[k];
      rec.torque_B_Nm[k] = torque_B[k];
    }
    if (const auto snap = scheduler.live().try_get()) {
      overruns_seen = snap->value.overruns;
      rec.exec_time_us = snap->value.execution.max_us;
    }
    rec.wake_latency_us = std::chrono::duration<double, std::micro>(now - (start + index * period)).count();
    rec.overruns = overruns_seen;
    if (index % 25 == 0) link_rx_frames = port->link_stats().frames_rx;  // a histogram pass
    rec.link_rx_frames = link_rx_frames;

    // 7. Safety: anything wrong ends the session in its safe state.
    double max_speed = 0.0;
    for (int i = 0; i < n; ++i) max_speed = std::max(max_speed, std::abs(rec.wheel_speed_rad_s[i]));
    CycleResult result = CycleResult::Ok;
    if (!finite) {
      stop_reason = "non_finite";
    } else if (port->failed()) {
      stop_reason = "link_failed";
    } else if (rec.t_s - last_report_s > cfg.report_timeout_s) {
      stop_reason = "link_lost";
    } else if (max_speed > cfg.overspeed_rad_s) {
      stop_reason = "overspeed";
    }
    if (stop_reason != "completed") {
      rec.status_flags |= rwa_status::kSafeStop;
      result = CycleResult::Error;
    }
    (void)recorder.try_push(rec);
    live.set(rec);
    return result;
  };

  const TimingSnapshot loop = scheduler.run(cycle);
  if (!spin.reached && StopSignals::signal_number() == 0) {
    stop_reason = port->failed() ? "link_failed" : "spin_up_failed";
  } else if (loop.stop_reason == StopReason::StopRequested && stop_reason == "completed") {
    stop_reason = "signal";
  }
  const int stop_signal = StopSignals::signal_number();
  stop_signals.reset();

  // ---- Safe stop: 0 V acknowledged by the board (or its watchdog takes over) -------------
  const auto safe = port->safe_stop();
  events.write(stop_reason == "completed" ? EventLevel::Info : EventLevel::Error, "safe_stop",
               "reason " + stop_reason + (safe.acknowledged ? ", 0 V acknowledged by the board"
                                                            : ", 0 V not acknowledged: the board "
                                                              "watchdog zeroes the wheels"));
  if (port->failed()) events.write(EventLevel::Error, "link", port->failure());
  const drivers::LinkStats link = port->link_stats();
  port.reset();
  progress.reset();
  recorder.stop();
  const std::vector<RwaTelemetry>& records = recorder.records();

  // ---- Summary and plots ----------------------------------------------------------------
  ordered_json summary;
  summary["kind"] = "rwa";
  summary["config"] = cfg.name;
  summary["configuration"] = configuration_name(cfg.configuration);
  summary["profile"] = controllers::to_string(cfg.profile);
  summary["law"] = cfg.law == AttitudeLaw::Pd ? "pd" : "smc";
  summary["mode"] = request.mode == SessionMode::Simulate ? "simulate" : "hil";
  summary["scenario"] = request.scenario.empty() ? ordered_json(nullptr) : ordered_json(request.scenario);
  summary["duration_s"] = records.empty() ? 0.0 : records.back().t_s;
  const RwaRunMetrics metrics = compute_rwa_metrics(records, cfg.settle_band_deg, 10.0);
  summary["attitude"] = {
      {"band_deg", cfg.settle_band_deg},
      {"settling_time_s", optional_json(metrics.settling_time_s)},
      {"max_abs_euler_deg_tail", metrics.max_abs_euler_tail_deg},
      {"rms_euler_deg_tail", metrics.rms_euler_tail_deg},
  };
  summary["loop"] = loop_summary_json(loop, cfg.rate_Hz, cfg.overrun, rt,
                                      request.mode == SessionMode::Simulate, stale_cycles);
  summary["link"] = link_summary_json(link, link_name);
  ordered_json faults = ordered_json::array();
  for (const auto& f : request.host_faults) faults.push_back({{"spec", f.text}, {"side", "host"}});
  for (const auto& f : request.board_faults) faults.push_back({{"spec", f}, {"side", "board"}});
  summary["faults"] = faults;
  ordered_json offsets = ordered_json::array(), offset_peaks = ordered_json::array();
  for (int i = 0; i < n; ++i) {
    offsets.push_back(offset_observers[i].offset_V());
    offset_peaks.push_back(offset_max_abs_V[i]);
  }
  summary["wheels"] = {{"offset_observer_hz", offset_observer_Hz},
                       {"offset_estimate_V_final", offsets},
                       {"offset_estimate_V_max_abs", offset_peaks}};
  ordered_json axis = nullptr;
  if (worst_controllability.rank < 3) {
    const Eigen::Vector3d a = worst_controllability.uncontrollable_axes_B[0];
    axis = {a.x(), a.y(), a.z()};
  }
  summary["controllability"] = {{"rank", worst_controllability.rank},
                                {"uncontrolled_axis", axis},
                                {"since_s", worst_controllability.rank < 3
                                                ? ordered_json(worst_controllability_t_s)
                                                : ordered_json(nullptr)},
                                {"converged_claim_valid", worst_controllability.rank == 3}};
  summary["safe_stop"] = {{"reason", stop_reason}, {"acknowledged", safe.acknowledged}};
  nlohmann::json metrics_json;
  to_json(metrics_json, metrics);
  summary["metrics"] = ordered_json::parse(metrics_json.dump());
  summary["recorder"] = {{"records", recorder.stats().pushed},
                         {"dropped", recorder.stats().dropped}};
  std::ofstream(dir / "summary.json") << summary.dump(2) << '\n';
  const auto plots = write_rwa_plots(dir, records, std::string(controllers::to_string(cfg.profile)),
                                     cfg.name);
  for (const auto& error : plots.errors) events.write(EventLevel::Warn, "plots", error);
  if (emulator) emulator.reset();

  std::fprintf(stderr, "run directory: %s\n", dir.string().c_str());
  const auto& settling = metrics.settling_time_s;
  std::fprintf(stderr, "settling (±%.2f deg): %s, tail max |euler| %.3f deg, safe stop: %s%s\n",
               cfg.settle_band_deg, settling ? (std::to_string(*settling) + " s").c_str() : "never",
               metrics.max_abs_euler_tail_deg, stop_reason.c_str(),
               safe.acknowledged ? " (0 V acknowledged)" : "");
  if (worst_controllability.rank < 3) {
    const auto& a = worst_controllability.uncontrollable_axes_B[0];
    std::fprintf(stderr,
                 "controllability: rank %d from t = %.1f s; no torque about [%+.4f %+.4f %+.4f]: "
                 "three-axis convergence is not possible\n",
                 worst_controllability.rank, worst_controllability_t_s, a.x(), a.y(), a.z());
  }
  return session_exit_code(stop_reason, stop_signal);
}

}  // namespace hilstation::daemon
