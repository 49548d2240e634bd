#include "daemon/session/safe/safe_session.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <memory>
#include <optional>
#include <random>
#include <stdexcept>
#include <thread>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "controllers/safe/safe_thruster_firing.hpp"
#include "daemon/config/vision_config.hpp"
#include "daemon/core/realtime.hpp"
#include "daemon/core/scheduler.hpp"
#include "daemon/session/emulator_process.hpp"
#include "daemon/session/safe/safe_metrics.hpp"
#include "daemon/session/safe/safe_plots.hpp"
#include "daemon/session/safe/safe_ports.hpp"
#include "daemon/session/safe/safe_telemetry.hpp"
#include "daemon/telemetry/events_log.hpp"
#include "daemon/telemetry/telemetry_recorder.hpp"

namespace hilstation::daemon {

namespace {

using namespace std::chrono_literals;
using nlohmann::ordered_json;

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
// The 3 m x 2 m glass table, centred on the origin (docs/vision.md): a pose estimate beyond
// it is a tracking failure or a platform about to fall off; either way the session stops.
constexpr double kTableHalfX_m = 1.5;
constexpr double kTableHalfY_m = 1.0;


std::chrono::nanoseconds from_s(double s) {
  return std::chrono::nanoseconds(std::llround(s * 1e9));
}

double ms_between(std::int64_t from_ns, timing::TimePoint to) {
  return 1e-6 * static_cast<double>(to.time_since_epoch().count() - from_ns);
}

std::string fmt(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", v);
  return text;
}

vision::TableCalibration calibration_of(const SafeConfig& c) {
  return c.calibration.empty() ? vision::nominal_safe_calibration()
                               : load_table_calibration(c.calibration);
}

vision::LedMarker marker_of(const SafeConfig& c) {
  return c.marker.empty() ? vision::default_led_marker() : load_led_marker(c.marker);
}

sim::ValveTiming valve_timing(const SafeEmulatorOptions& b) {
  return sim::ValveTiming{.open_delay_s = 1e-3 * b.valve_open_ms,
                          .close_delay_s = 1e-3 * b.valve_close_ms,
                          .min_on_time_s = 1e-3 * b.valve_min_on_ms};
}

// The emulated table (in process, or `emulate safe`) as the session file describes it.
SafeBenchConfig bench_config(const SafeConfig& c, const controllers::SafeControlProfile& profile,
                             std::vector<FaultSpec> board_faults) {
  SafeBenchConfig b;
  b.board = valve_board_config(c.emulator, valve_timing(c.bench), std::move(board_faults));
  b.board.board_id = c.board_id;
  b.platform.nominal_thrust_N = c.bench.thrust_N;
  b.platform.tether.anchor_I_m = profile.target_I_m;
  b.platform.tether.stiffness_N_m = c.bench.tether_stiffness_N_m;
  b.platform.tether.noise_std_N = c.bench.tether_noise_N;
  b.platform.table_tilt_rad = c.bench.tilt_rad;
  b.platform.tilt_azimuth_rad = c.bench.tilt_azimuth_rad;
  b.start_I_m = profile.start_I_m;
  b.start_theta_rad = c.start_theta_rad;
  b.spin_rate_rad_s = profile.design_spin_rate_rad_s;
  b.tether_noise_rate_Hz = c.rate_Hz;
  b.seed = c.emulator.seed;
  return b;
}

std::vector<std::string> emulator_arguments(const SafeRunRequest& r,
                                            const controllers::SafeControlProfile& profile,
                                            const std::filesystem::path& truth_csv) {
  const SafeConfig& c = r.config;
  const RadioOptions& e = c.emulator;
  const SafeEmulatorOptions& b = c.bench;
  std::vector<std::string> args = {
      "emulate", "safe",
      "--board-id", std::to_string(c.board_id),
      "--baud", std::to_string(c.baud_Bd),
      "--latency-ms", fmt(e.latency_ms),
      "--jitter-ms", fmt(e.jitter_ms),
      "--loss", fmt(e.loss),
      "--corrupt", fmt(e.corrupt),
      "--watchdog-ms", fmt(e.watchdog_ms),
      "--seed", std::to_string(e.seed),
      "--valve-open-ms", fmt(b.valve_open_ms),
      "--valve-close-ms", fmt(b.valve_close_ms),
      "--valve-min-on-ms", fmt(b.valve_min_on_ms),
      "--start-x-m", fmt(profile.start_I_m.x()),
      "--start-y-m", fmt(profile.start_I_m.y()),
      "--start-theta-rad", fmt(c.start_theta_rad),
      "--spin-rad-s", fmt(profile.design_spin_rate_rad_s),
      "--thrust-n", fmt(b.thrust_N),
      "--tether-stiffness-n-m", fmt(b.tether_stiffness_N_m),
      "--tether-noise-n", fmt(b.tether_noise_N),
      "--tilt-rad", fmt(b.tilt_rad),
      "--tilt-azimuth-rad", fmt(b.tilt_azimuth_rad),
      "--camera-hz", fmt(b.camera_rate_Hz),
      "--camera-latency-ms", fmt(b.camera_latency_ms),
      "--camera-noise-dn", fmt(b.camera_noise_DN),
      "--camera-blur-px", fmt(b.camera_blur_px),
      "--truth-csv", truth_csv.string()};
  if (!c.calibration.empty()) args.insert(args.end(), {"--calib", c.calibration.string()});
  if (!c.marker.empty()) args.insert(args.end(), {"--marker", c.marker.string()});
  for (const auto& f : r.board_faults) args.insert(args.end(), {"--fault", f});
  return args;
}

// Host faults active at one session time, folded into what the cycle does with them.
struct HostFaults {
  std::uint32_t flags = 0;
  bool camera_drop = false;
  bool link_drop = false;
  bool board_silent = false;
  bool lose_command = false;
  std::uint8_t failed_valves = 0;
  std::uint8_t stuck_valves = 0;
};

HostFaults active_faults(const std::vector<FaultSpec>& faults, double t_s, std::mt19937_64& rng) {
  HostFaults h;
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  for (std::size_t k = 0; k < faults.size(); ++k) {
    const FaultSpec& f = faults[k];
    if (!f.active_at(t_s)) continue;
    h.flags |= 1u << k;
    const auto valve_bit = static_cast<std::uint8_t>(1u << (f.channel - 1));
    switch (f.kind) {
      case FaultKind::Drop: (f.target == FaultTarget::Camera ? h.camera_drop : h.link_drop) = true; break;
      case FaultKind::Silent: h.board_silent = true; break;
      case FaultKind::Loss: h.lose_command = h.lose_command || uniform(rng) < f.value; break;
      case FaultKind::Fail: h.failed_valves |= valve_bit; break;
      case FaultKind::Stuck: h.stuck_valves |= valve_bit; break;
      default: break;
    }
  }
  return h;
}

std::uint32_t report_status_flags(std::uint8_t status) {
  std::uint32_t flags = 0;
  if (status & protocol::valve_flag::kWatchdogClosed) flags |= safe_status::kWatchdogClosed;
  if (status & protocol::valve_flag::kInterlock) flags |= safe_status::kInterlock;
  if (status & protocol::valve_flag::kFault) flags |= safe_status::kValveFault;
  return flags;
}

class SafeSession {
 public:
  explicit SafeSession(const SafeRunRequest& request)
      : request_(request),
        cfg_(request.config),
        profile_(cfg_.control_profile()),
        dir_(prepare_run_directory(cfg_.out_dir, cfg_.name, cfg_.source)),
        logger_(make_session_logger(dir_)),
        clock_(simulate() ? static_cast<timing::Clock&>(manual_clock_) : static_cast<timing::Clock&>(steady_clock_)),
        events_(dir_ / "events.log", clock_),
        period_(from_s(1.0 / cfg_.rate_Hz)),
        host_rng_(cfg_.emulator.seed ^ 0x9E3779B97F4A7C15ULL) {
    if (const auto problem = controllers::check_gains(profile_.gains)) {
      throw std::runtime_error("SAFE gains: " + std::string(controllers::to_string(*problem)));
    }
    events_.write(EventLevel::Info, "session",
                  "SAFE session " + cfg_.name + ", " + std::string(configuration_name(cfg_.configuration)) +
                      ", profile " + std::string(controllers::to_string(cfg_.profile)) + ", mode " +
                      (simulate() ? "simulate" : "hil") + ", start (" + fmt(profile_.start_I_m.x()) +
                      ", " + fmt(profile_.start_I_m.y()) + ") m, target (" +
                      fmt(profile_.target_I_m.x()) + ", " + fmt(profile_.target_I_m.y()) + ") m");
  }

  int run();

 private:
  [[nodiscard]] bool simulate() const noexcept { return request_.mode == SessionMode::Simulate; }
  [[nodiscard]] bool camera_emulated() const noexcept {
    return simulate() || request_.start_emulator || cfg_.camera == "emulate";
  }
  [[nodiscard]] double camera_latency_ms() const noexcept {
    return cfg_.camera_latency_ms.value_or(camera_emulated() ? cfg_.bench.camera_latency_ms : 0.0);
  }
  void open_hardware();
  bool wait_for_first_pose();
  CycleResult cycle(timing::TimePoint now, std::uint64_t index) noexcept;
  void command_law(const controllers::SafePose& pose, const controllers::SafePoseRate& rate,
                   SafeTelemetry& rec) noexcept;
  [[nodiscard]] std::string stop_check(const SafeTelemetry& rec, timing::TimePoint now) const noexcept;
  void write_summary(const TimingSnapshot& loop, bool acknowledged, const drivers::LinkStats& link);

  const SafeRunRequest& request_;
  const SafeConfig& cfg_;
  const controllers::SafeControlProfile profile_;
  const std::filesystem::path dir_;
  std::shared_ptr<spdlog::logger> logger_;
  timing::SteadyClock steady_clock_;
  timing::ManualClock manual_clock_;
  timing::Clock& clock_;
  EventsLog events_;
  const std::chrono::nanoseconds period_;
  std::mt19937_64 host_rng_;

  std::unique_ptr<EmulatorProcess> emulator_;
  std::unique_ptr<SafePoseFeed> feed_;
  std::unique_ptr<ValvePort> port_;
  BenchValvePort* bench_ = nullptr;  // port_ in simulate
  std::unique_ptr<CameraThread> camera_;
  std::string link_name_;
  std::string camera_name_;
  std::unique_ptr<SafeTelemetryRecorder> recorder_;
  drivers::LatestValue<SafeTelemetry> live_;
  RealtimeSetup rt_;

  // Control-thread state.
  timing::TimePoint start_{};
  std::uint64_t last_report_generation_ = 0;
  timing::TimePoint last_report_at_{};
  std::uint32_t report_flags_ = 0;
  std::uint8_t applied_mask_ = 0;
  std::uint8_t sent_mask_ = 0;
  std::uint8_t stuck_mask_ = 0;       // state of each stuck valve, taken when it stuck
  std::uint8_t stuck_valves_ = 0;
  std::uint64_t stale_cycles_ = 0;
  std::uint64_t overruns_seen_ = 0;
  std::uint64_t link_rx_frames_ = 0;
  PoseEstimate last_estimate_;
  const drivers::LatestValue<TimingSnapshot>* scheduler_live_ = nullptr;
  vision::CaptureStats camera_stats_;  // taken before the camera thread stops
  std::uint64_t camera_frame_errors_ = 0;
  std::string stop_reason_ = "completed";
};

void SafeSession::open_hardware() {
  feed_ = std::make_unique<SafePoseFeed>(
      vision::LedTracker(calibration_of(cfg_), marker_of(cfg_)),
      value_or_throw(controllers::SafePoseEstimator::make(profile_.estimator_bandwidth_Hz,
                                                          1.0 / profile_.camera_rate_Hz),
                     "pose estimator"),
      profile_.camera_rate_Hz, from_s(1e-3 * camera_latency_ms()), from_s(cfg_.pose_timeout_s));
  if (simulate()) {
    vision::SyntheticScene scene;
    scene.noise_sigma_DN = cfg_.bench.camera_noise_DN;
    scene.blur_length_px = cfg_.bench.camera_blur_px;
    scene.seed = cfg_.emulator.seed;
    const std::vector<FaultSpec> board = parse_fault_specs(request_.board_faults);
    auto port = std::make_unique<BenchValvePort>(
        bench_config(cfg_, profile_, board),
        BenchCamera{.calibration = calibration_of(cfg_),
                    .marker = marker_of(cfg_),
                    .scene = scene,
                    .rate_Hz = cfg_.bench.camera_rate_Hz,
                    .latency = from_s(1e-3 * cfg_.bench.camera_latency_ms),
                    .faults = board},
        clock_.now());
    bench_ = port.get();
    port_ = std::move(port);
    link_name_ = camera_name_ = "in-process";
    return;
  }
  drivers::LinkConfig link;
  std::string camera = cfg_.camera;
  if (request_.start_emulator || cfg_.link == "emulate" || cfg_.camera == "emulate") {
    emulator_ = std::make_unique<EmulatorProcess>(
        request_.hilstation_binary, emulator_arguments(request_, profile_, dir_ / "truth.csv"),
        dir_ / "emulator.log", 10s);
    events_.write(EventLevel::Info, "emulator",
                  "started on " + emulator_->pty_path() + ", camera " + emulator_->camera_url());
  }
  if (emulator_ && (request_.start_emulator || cfg_.link == "emulate")) {
    link = drivers::PtyLink{.path = emulator_->pty_path(), .baud_rate_Bd = std::nullopt};
    link_name_ = "pty:" + emulator_->pty_path();
  } else {
    auto parsed = drivers::parse_link_spec(cfg_.link);
    if (!parsed) throw std::runtime_error("link.device: " + parsed.error());
    link = parsed.value();
    link_name_ = cfg_.link;
  }
  if (emulator_ && (request_.start_emulator || camera == "emulate")) camera = emulator_->camera_url();
  camera_name_ = camera;
  // The camera first: a source that will not open fails the start before the board is armed.
  camera_ = std::make_unique<CameraThread>(
      camera, *feed_, std::chrono::milliseconds(std::llround(1e3 * cfg_.pose_timeout_s)));
  port_ = std::make_unique<LinkValvePort>(
      link, cfg_.board_id, std::chrono::milliseconds(std::llround(1e3 * cfg_.handshake_timeout_s)),
      *logger_);
}


// Before the loop starts: the camera's first pose (FFmpeg needs a moment to open a stream).
bool SafeSession::wait_for_first_pose() {
  const timing::TimePoint begin = clock_.now();
  while (!StopSignals::flag().load()) {
    const timing::TimePoint now = clock_.now();
    if (bench_ != nullptr) bench_->capture_until(now, *feed_);
    if (const auto e = feed_->latest(); e && e->value.valid) {
      events_.write(EventLevel::Info, "camera",
                    "first pose after " + fmt(timing::to_s(now - begin)) + " s: (" + fmt(e->value.pose.X_m) +
                        ", " + fmt(e->value.pose.Y_m) + ") m, " + fmt(e->value.pose.theta_rad) + " rad");
      return true;
    }
    if (now - begin > from_s(cfg_.camera_lost_s)) return false;
    if (port_->failed()) return false;
    port_->command(0, now);  // keeps the board's watchdog fed, every valve closed
    clock_.sleep_until(now + period_);
  }
  return false;
}

void SafeSession::command_law(const controllers::SafePose& pose,
                              const controllers::SafePoseRate& rate, SafeTelemetry& rec) noexcept {
  const controllers::SafeBodyError error = body_frame_error(pose, rate, profile_.target_I_m);
  const controllers::SafeSpin spin{rate.theta_rate_rad_s, 0.0};
  const controllers::SafeForceCommand command =
      controllers::safe_control_law(cfg_.configuration, error, spin, profile_.gains);
  rec.error_B = {error.x_m, error.y_m, error.x_dot_m_s, error.y_dot_m_s};
  rec.surface_m_s = {command.surface_x_m_s, command.surface_y_m_s};
  rec.force_B_N = {command.force_B_N.x(), command.force_B_N.y()};
  rec.valves_commanded = static_cast<std::uint32_t>(controllers::valve_command(command).to_ulong());
}

CycleResult SafeSession::cycle(timing::TimePoint now, std::uint64_t index) noexcept {
  SafeTelemetry rec;
  rec.t_s = timing::to_s(index * period_);
  const HostFaults faults = active_faults(request_.host_faults, rec.t_s, host_rng_);
  rec.fault_flags = faults.flags;
  feed_->set_ignoring(faults.camera_drop);
  if (bench_ != nullptr) bench_->capture_until(now, *feed_);

  // 1. The newest pose, and whether it is recent enough to fire on.
  // A read that lost the race with the camera thread keeps the previous estimate.
  if (const auto estimate = feed_->latest()) last_estimate_ = estimate->value;
  const PoseEstimate& e = last_estimate_;
  rec.camera_frames = e.frames;
  rec.leds = static_cast<double>(e.leds);
  rec.pose_measured = e.measured;
  if (e.frames > 0 && e.status != vision::TrackStatus::ok) rec.status_flags |= safe_status::kNoPose;
  if (camera_ && camera_->state() != vision::CaptureState::running) {
    rec.status_flags |= safe_status::kCameraStalled;
  }
  rec.pose_age_ms = e.valid ? ms_between(e.pose_time_ns, now) : kNan;
  const bool pose_fresh = e.valid && rec.pose_age_ms <= 1e3 * cfg_.pose_timeout_s;
  const controllers::SafePose pose = e.valid ? extrapolate(e, now) : controllers::SafePose{kNan, kNan, kNan};
  rec.pose_estimate = {pose.X_m, pose.Y_m, pose.theta_rad};
  rec.rate_estimate = {e.rate.X_dot_m_s, e.rate.Y_dot_m_s, e.rate.theta_rate_rad_s};
  rec.error_I_m = {pose.X_m - profile_.target_I_m.x(), pose.Y_m - profile_.target_I_m.y()};

  // 2. The newest valve report.
  const auto report = (faults.board_silent || faults.link_drop) ? std::nullopt : port_->latest(now);
  if (report && report->generation != last_report_generation_) {
    last_report_generation_ = report->generation;
    last_report_at_ = now;
    applied_mask_ = report->value.applied_mask;
    report_flags_ = report_status_flags(report->value.status);
  } else {
    ++stale_cycles_;
    rec.status_flags |= safe_status::kReportStale;
  }
  rec.status_flags |= report_flags_;
  rec.valves_applied = applied_mask_;

  // 3. The law on a fresh pose (Eqs. 3.64-3.73), firing table and interlock (spec §10.6);
  //    otherwise every valve closed in this very cycle.
  rec.error_B = {kNan, kNan, kNan, kNan};
  if (pose_fresh) {
    command_law(pose, e.rate, rec);
  } else {
    rec.status_flags |= safe_status::kPoseStale | safe_status::kSafetyHold;
  }

  // 4. Host valve faults, the interlock as the last stage, send.
  const std::uint8_t newly_stuck = faults.stuck_valves & ~stuck_valves_;
  stuck_mask_ = static_cast<std::uint8_t>((stuck_mask_ & ~newly_stuck) | (sent_mask_ & newly_stuck));
  stuck_valves_ = faults.stuck_valves;
  auto mask = static_cast<std::uint8_t>(rec.valves_commanded);
  mask = static_cast<std::uint8_t>((mask & ~faults.stuck_valves) | (stuck_mask_ & faults.stuck_valves));
  mask = static_cast<std::uint8_t>(mask & ~faults.failed_valves);
  mask = static_cast<std::uint8_t>(controllers::interlock(sim::ValveMask(mask)).to_ulong());
  // 5. The checks that end the session come before the send: a stopping cycle fires nothing,
  //    and neither does a stale one, whatever a host valve fault says.
  stop_reason_ = stop_check(rec, now);
  CycleResult result = CycleResult::Ok;
  if (stop_reason_ != "completed") {
    rec.status_flags |= safe_status::kSafeStop;
    result = CycleResult::Error;
  }
  if (!pose_fresh || result != CycleResult::Ok) mask = 0;
  rec.valves_commanded = mask;
  if (!faults.link_drop && !faults.lose_command) {
    port_->command(mask, now);
    sent_mask_ = mask;
  }

  // 6. Timing.
  if (const auto snap = scheduler_live_ ? scheduler_live_->try_get() : std::nullopt) {
    overruns_seen_ = snap->value.overruns;
    rec.exec_time_us = snap->value.execution.max_us;
  }
  rec.wake_latency_us =
      1e-3 * static_cast<double>((now - (start_ + static_cast<std::int64_t>(index) * period_)).count());
  rec.overruns = overruns_seen_;
  if (index % 10 == 0) link_rx_frames_ = port_->link_stats().frames_rx;
  rec.link_rx_frames = link_rx_frames_;
  (void)recorder_->try_push(rec);
  live_.set(rec);
  return result;
}

std::string SafeSession::stop_check(const SafeTelemetry& rec, timing::TimePoint now) const noexcept {
  const bool finite = std::isfinite(rec.pose_estimate[0]) && std::isfinite(rec.pose_estimate[1]);
  if (port_->failed()) return "link_failed";
  if (now - last_report_at_ > from_s(cfg_.report_timeout_s)) return "link_lost";
  if (!(rec.pose_age_ms <= 1e3 * cfg_.camera_lost_s)) return "camera_lost";  // NaN: never a pose
  if (!finite) return "non_finite";
  if (std::abs(rec.pose_estimate[0]) > kTableHalfX_m || std::abs(rec.pose_estimate[1]) > kTableHalfY_m) {
    return "off_table";
  }
  return "completed";
}

int SafeSession::run() {
  // Everything that can fail without hardware first, and the signals before the board is armed
  // (a Ctrl-C from here on ends in the safe stop).
  RecorderOptions recorder_options;
  recorder_options.csv_path = dir_ / "telemetry.csv";
  recorder_options.events = &events_;
  for (const auto& f : request_.host_faults) recorder_options.fault_labels.push_back(f.text);
  recorder_ = std::make_unique<SafeTelemetryRecorder>(recorder_options);
  recorder_->start();
  std::optional<StopSignals> stop_signals(std::in_place);
  open_hardware();
  if (!simulate() && cfg_.realtime_priority > 0) {
    rt_ = try_realtime(cfg_.realtime_priority);
    if (!rt_.fully_realtime()) logger_->warn("real-time setup incomplete: {}", rt_.summary());
    events_.write(rt_.fully_realtime() ? EventLevel::Info : EventLevel::Warn, "realtime", rt_.summary());
  }

  LoopTiming timing{.period = period_,
                    .overrun = cfg_.overrun,
                    .max_duration = from_s(cfg_.duration_s),
                    .publish_every_cycles = static_cast<std::uint64_t>(cfg_.rate_Hz)};
  Scheduler scheduler(clock_, timing, &StopSignals::flag());
  scheduler_live_ = &scheduler.live();
  std::optional<ProgressLine> progress;
  if (request_.progress) {
    progress.emplace([this](std::string& text, double& t_s) {
      const auto rec = live_.try_get();
      if (!rec) return false;
      const SafeTelemetry& r = rec->value;
      t_s = r.t_s;
      char line[200];
      std::snprintf(line, sizeof line,
                    "[%6.1f/%.0f s] pose (%+.4f, %+.4f) m  error %.4f m  valves %02X  pose age %.0f ms",
                    r.t_s, cfg_.duration_s, r.pose_estimate[0], r.pose_estimate[1],
                    std::hypot(r.error_I_m[0], r.error_I_m[1]), r.valves_applied, r.pose_age_ms);
      text = line;
      return true;
    });
  }

  TimingSnapshot loop{};
  if (wait_for_first_pose()) {
    bool started = false;
    last_report_at_ = clock_.now();
    loop = scheduler.run([&](timing::TimePoint now, std::chrono::nanoseconds, std::uint64_t index) noexcept {
      if (!started) {
        start_ = now - static_cast<std::int64_t>(index) * period_;
        started = true;
        events_.set_session_start(start_);
        last_report_at_ = now;
      }
      return cycle(now, index);
    });
  } else if (StopSignals::signal_number() == 0) {
    stop_reason_ = port_->failed() ? "link_failed" : "camera_lost";
    const auto e = feed_->latest();
    events_.write(EventLevel::Error, "camera",
                  "no pose within camera.lost_s = " + fmt(cfg_.camera_lost_s) + " s of the start (" +
                      (e ? std::to_string(e->value.frames) + " frames tracked, the last: " +
                               std::string(vision::track_status_text(e->value.status))
                         : std::string("no frame from ") + camera_name_) +
                      ")");
  }
  if (loop.stop_reason == StopReason::StopRequested && stop_reason_ == "completed") {
    stop_reason_ = "signal";
  }
  if (StopSignals::signal_number() != 0 && stop_reason_ == "completed") stop_reason_ = "signal";
  scheduler_live_ = nullptr;

  // ---- Safe stop: every valve closed, acknowledged by the board ----------------------------
  const bool acknowledged = port_->safe_stop();
  const int stop_signal = StopSignals::signal_number();
  stop_signals.reset();
  events_.write(stop_reason_ == "completed" ? EventLevel::Info : EventLevel::Error, "safe_stop",
                "reason " + stop_reason_ +
                    (acknowledged ? ", all valves closed, acknowledged by the board"
                                  : ", closing not acknowledged: the board watchdog closes the valves"));
  if (port_->failed()) events_.write(EventLevel::Error, "link", port_->failure());
  if (camera_) {
    camera_stats_ = camera_->stats();
    camera_frame_errors_ = camera_->frame_errors();
  }
  camera_.reset();
  const drivers::LinkStats link = port_->link_stats();
  progress.reset();
  recorder_->stop();
  write_summary(loop, acknowledged, link);
  port_.reset();
  emulator_.reset();
  return session_exit_code(stop_reason_, stop_signal);
}

void SafeSession::write_summary(const TimingSnapshot& loop, bool acknowledged,
                                const drivers::LinkStats& link) {
  const std::vector<SafeTelemetry>& records = recorder_->records();
  const SafeRunMetrics m = compute_safe_metrics(records, cfg_.settle_band_m, cfg_.tail_window_s);
  // A read that lost the race with the camera thread keeps the previous estimate.
  if (const auto estimate = feed_->latest()) last_estimate_ = estimate->value;
  const PoseEstimate& e = last_estimate_;
  ordered_json summary;
  summary["kind"] = "safe";
  summary["config"] = cfg_.name;
  summary["configuration"] = configuration_name(cfg_.configuration);
  summary["profile"] = controllers::to_string(cfg_.profile);
  summary["mode"] = simulate() ? "simulate" : "hil";
  summary["duration_s"] = records.empty() ? 0.0 : records.back().t_s;
  // Telemetry t_s = 0 on the session clock (CLOCK_MONOTONIC in HIL): lines the rows up with
  // the emulator's truth.csv (its monotonic_s column).
  summary["session_start_monotonic_s"] = timing::to_s(start_.time_since_epoch());
  summary["control"] = {
      {"rate_hz", cfg_.rate_Hz},
      {"spin_rate_rad_s", profile_.design_spin_rate_rad_s},
      {"deadband_m_s", profile_.gains.deadband_m_s},
      {"P", {profile_.gains.P(0), profile_.gains.P(1), profile_.gains.P(2)}},
      {"c", {profile_.gains.c1_1_s, profile_.gains.c2_1_s}},
      {"eta_N", {profile_.gains.eta_x_N, profile_.gains.eta_y_N, profile_.gains.eta_xy_N}},
      {"estimator_bandwidth_hz", profile_.estimator_bandwidth_Hz}};
  summary["position"] = {
      {"start_m", {profile_.start_I_m.x(), profile_.start_I_m.y()}},
      {"target_m", {profile_.target_I_m.x(), profile_.target_I_m.y()}},
      {"band_m", cfg_.settle_band_m},
      {"settling_time_s", optional_json(m.settling_time_s)},
      {"tail_window_s", cfg_.tail_window_s},
      {"max_error_m_tail", m.max_error_m_tail},
      {"rms_error_m_tail", m.rms_error_m_tail},
      {"max_abs_error_m_tail", {m.max_abs_error_m_tail[0], m.max_abs_error_m_tail[1]}},
      {"final_error_m", m.final_error_m}};
  ordered_json per_valve = ordered_json::array();
  for (const double t : m.valve_open_time_s) per_valve.push_back(t);
  summary["valves"] = {{"open_time_s", per_valve},
                       {"open_time_total_s", m.valve_open_time_total_s},
                       {"safety_hold_s", m.time_safety_hold_s}};
  const vision::CaptureStats capture = camera_stats_;
  summary["vision"] = {
      {"source", camera_name_},
      {"frames", e.frames},
      {"frames_without_pose", e.frames_without_pose},
      {"frames_ignored", e.frames_ignored},
      {"frames_unreadable", camera_frame_errors_},
      {"estimator_restarts", e.restarts},
      {"dropped", simulate() ? e.frames_missing : capture.dropped + e.frames_missing},
      {"latency_ms", {{"p50", m.pose_age_ms_p50}, {"p99", m.pose_age_ms_p99}, {"max", m.pose_age_ms_max}}},
      {"latency_definition", "age of the pose the law used: frame exposure to control cycle"},
      {"camera_latency_ms", camera_latency_ms()}};
  summary["loop"] = loop_summary_json(loop, cfg_.rate_Hz, cfg_.overrun, rt_, simulate(), stale_cycles_);
  summary["link"] = link_summary_json(link, link_name_);
  ordered_json faults = ordered_json::array();
  for (const auto& f : request_.host_faults) faults.push_back({{"spec", f.text}, {"side", "host"}});
  for (const auto& f : request_.board_faults) faults.push_back({{"spec", f}, {"side", "board"}});
  summary["faults"] = faults;
  summary["safe_stop"] = {{"reason", stop_reason_}, {"acknowledged", acknowledged}};
  summary["recorder"] = {{"records", recorder_->stats().pushed}, {"dropped", recorder_->stats().dropped}};
  std::ofstream(dir_ / "summary.json") << summary.dump(2) << '\n';

  const std::string title = cfg_.name + ", " + std::string(configuration_name(cfg_.configuration)) +
                            ", " + std::string(controllers::to_string(cfg_.profile)) + " profile";
  const auto plots = write_safe_plots(
      dir_, records,
      {.title = title, .band_m = cfg_.settle_band_m, .start_m = cfg_.start_m, .target_m = cfg_.target_m});
  for (const auto& error : plots.errors) events_.write(EventLevel::Warn, "plots", error);

  std::fprintf(stderr, "run directory: %s\n", dir_.string().c_str());
  std::fprintf(stderr,
               "settling (%.3f m): %s, tail max error %.4f m, valves open %.1f s, safe stop: %s%s\n",
               cfg_.settle_band_m,
               m.settling_time_s ? (fmt(*m.settling_time_s) + " s").c_str() : "never",
               m.max_error_m_tail, m.valve_open_time_total_s, stop_reason_.c_str(),
               acknowledged ? " (valves closed, acknowledged)" : "");
}

}  // namespace

void validate_safe_host_faults(const std::vector<FaultSpec>& faults) {
  if (faults.size() > 32) {
    throw std::runtime_error(std::to_string(faults.size()) +
                             " host faults given; a session takes at most 32 (one telemetry bit each)");
  }
  for (const auto& f : faults) {
    const bool ok = (f.target == FaultTarget::Valve && f.channel >= 1 && f.channel <= 8 &&
                     (f.kind == FaultKind::Fail || f.kind == FaultKind::Stuck)) ||
                    (f.target == FaultTarget::Camera && f.kind == FaultKind::Drop) ||
                    (f.target == FaultTarget::Link && (f.kind == FaultKind::Loss || f.kind == FaultKind::Drop)) ||
                    (f.target == FaultTarget::Board && f.kind == FaultKind::Silent);
    if (!ok) {
      throw std::runtime_error("fault \"" + f.text +
                               "\" cannot be applied by the daemon in a SAFE session (host side: "
                               "valveN:fail, valveN:stuck with N 1..8, camera:drop, link:loss, "
                               "link:drop, board:silent; link latency and corruption belong on the "
                               "board: [faults] board or `hilstation emulate safe --fault`)");
    }
  }
}

int run_safe_session(const SafeRunRequest& request) {
  validate_safe_host_faults(request.host_faults);
  SafeSession session(request);
  return session.run();
}

}  // namespace hilstation::daemon
