#include "daemon/session/safe/safe_session.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "daemon/config/vision_config.hpp"
#include "daemon/results/summary_json.hpp"
#include "daemon/session/safe/safe_metrics.hpp"
#include "daemon/session/safe/safe_plots.hpp"

namespace hilstation::daemon {

namespace {

using namespace std::chrono_literals;
using nlohmann::ordered_json;

std::string fmt(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", v);
  return text;
}

bool safe_host_fault_applies(const FaultSpec& f, int valves) {
  return (f.target == FaultTarget::Valve && f.channel >= 1 && f.channel <= valves &&
          (f.kind == FaultKind::Fail || f.kind == FaultKind::Stuck)) ||
         (f.target == FaultTarget::Camera && f.kind == FaultKind::Drop) ||
         (f.target == FaultTarget::Link && (f.kind == FaultKind::Loss || f.kind == FaultKind::Drop)) ||
         (f.target == FaultTarget::Board && f.kind == FaultKind::Silent);
}

const SafeRunRequest& checked(const SafeRunRequest& request) {
  validate_safe_host_faults(request.host_faults);
  return request;
}

controllers::SafeControlProfile checked_profile(const SafeConfig& c) {
  controllers::SafeControlProfile profile = c.control_profile();
  if (const auto problem = controllers::check_gains(profile.gains)) {
    throw std::runtime_error("SAFE gains: " + std::string(controllers::to_string(*problem)));
  }
  return profile;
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
  const SafeEmulatorOptions& b = c.bench;
  EmulatorArguments args("safe", c.board_id, c.baud_Bd, c.emulator);
  args.add("--valve-open-ms", b.valve_open_ms)
      .add("--valve-close-ms", b.valve_close_ms)
      .add("--valve-min-on-ms", b.valve_min_on_ms)
      .add("--start-x-m", profile.start_I_m.x())
      .add("--start-y-m", profile.start_I_m.y())
      .add("--start-theta-rad", c.start_theta_rad)
      .add("--spin-rad-s", profile.design_spin_rate_rad_s)
      .add("--thrust-n", b.thrust_N)
      .add("--tether-stiffness-n-m", b.tether_stiffness_N_m)
      .add("--tether-noise-n", b.tether_noise_N)
      .add("--tilt-rad", b.tilt_rad)
      .add("--tilt-azimuth-rad", b.tilt_azimuth_rad)
      .add("--camera-hz", b.camera_rate_Hz)
      .add("--camera-latency-ms", b.camera_latency_ms)
      .add("--camera-noise-dn", b.camera_noise_DN)
      .add("--camera-blur-px", b.camera_blur_px)
      .add("--truth-csv", truth_csv.string());
  if (!c.calibration.empty()) args.add("--calib", c.calibration.string());
  if (!c.marker.empty()) args.add("--marker", c.marker.string());
  return args.with_faults(r.board_faults);
}

BoardSessionSetup board_session_setup(const SafeRunRequest& r) {
  const SafeConfig& c = r.config;
  SafeConfig as_run = c;
  as_run.host_faults = fault_texts(r.host_faults);
  as_run.board_faults = r.board_faults;
  if (r.start_emulator) as_run.link = as_run.camera = "emulate";  // what --emulate does
  return {.kind = "safe",
          .name = c.name,
          .out_dir = c.out_dir,
          .source = c.source,
          .effective_config = safe_config_toml(as_run),
          .mode = r.mode,
          .period = timing::from_s(1.0 / c.rate_Hz),
          .seed = c.emulator.seed,
          .output = c.output,
          .duration_s = c.duration_s,
          .acknowledged = ", all valves closed, acknowledged by the board",
          .not_acknowledged = ", closing not acknowledged: the board watchdog closes the valves"};
}

}  // namespace

void validate_safe_host_faults(const std::vector<FaultSpec>& faults) {
  check_host_faults(faults, {.session = "a SAFE session",
                             .takes = "host side: valveN:fail, valveN:stuck with N 1..8, "
                                      "camera:drop, link:loss, link:drop, board:silent; link "
                                      "latency and corruption belong on the board: [faults] "
                                      "board or `hilstation emulate safe --fault`",
                             .applies = safe_host_fault_applies,
                             .channels = 8});
}

int run_safe_session(const SafeRunRequest& request) { return SafeSession(request).run(); }

SafeSession::SafeSession(const SafeRunRequest& request)
    : BoardSession(board_session_setup(checked(request)), request.host_faults),
      request_(request),
      cfg_(request.config),
      profile_(checked_profile(cfg_)),
      target_I_m_(profile_.target_I_m) {
  events_.write(EventLevel::Info, "session",
                "SAFE session " + cfg_.name + ", " + std::string(configuration_name(cfg_.configuration)) +
                    ", profile " + std::string(controllers::to_string(cfg_.profile)) + ", mode " +
                    (simulate() ? "simulate" : "hil") + ", start (" + fmt(profile_.start_I_m.x()) +
                    ", " + fmt(profile_.start_I_m.y()) + ") m, target (" +
                    fmt(profile_.target_I_m.x()) + ", " + fmt(profile_.target_I_m.y()) + ") m");
}

int SafeSession::run() {
  return execute({.period = period_,
                  .overrun = cfg_.overrun,
                  .max_duration = timing::from_s(cfg_.duration_s),
                  .publish_every_cycles = static_cast<std::uint64_t>(cfg_.rate_Hz),
                  .spin_margin = std::chrono::microseconds{cfg_.spin_margin_us}},
                 cfg_.realtime_priority, request_.progress);
}

void SafeSession::close() {
  if (camera_) {
    camera_stats_ = camera_->stats();
    camera_frame_errors_ = camera_->frame_errors();
  }
  camera_.reset();
}

void SafeSession::open() {
  feed_ = std::make_unique<SafePoseFeed>(
      vision::LedTracker(calibration_of(cfg_), marker_of(cfg_)),
      value_or_throw(controllers::SafePoseEstimator::make(profile_.estimator_bandwidth_Hz,
                                                          1.0 / profile_.camera_rate_Hz),
                     "pose estimator"),
      profile_.camera_rate_Hz, timing::from_s(1e-3 * camera_latency_ms()),
      timing::from_s(cfg_.pose_timeout_s));
  if (simulate()) {
    open_bench();
  } else {
    open_link_and_camera();
  }
}

void SafeSession::open_bench() {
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
                  .latency = timing::from_s(1e-3 * cfg_.bench.camera_latency_ms),
                  .faults = board},
      radio_link_config(cfg_.emulator, cfg_.baud_Bd, board), cfg_.emulator.seed, clock_.now());
  bench_ = port.get();
  port_ = std::move(port);
  link_name_ = camera_name_ = "in-process";
}

void SafeSession::open_link_and_camera() {
  std::string camera = cfg_.camera;
  if (request_.start_emulator || cfg_.link == "emulate" || cfg_.camera == "emulate") {
    emulator_ = std::make_unique<EmulatorProcess>(
        request_.hilstation_binary, emulator_arguments(request_, profile_, dir_ / "truth.csv"),
        dir_ / "emulator.log", 10s);
    events_.write(EventLevel::Info, "emulator",
                  "started on " + emulator_->pty_path() + ", camera " + emulator_->camera_url());
  }
  const drivers::LinkConfig link =
      link_config(cfg_.link, request_.start_emulator || cfg_.link == "emulate");
  if (emulator_ && (request_.start_emulator || camera == "emulate")) camera = emulator_->camera_url();
  camera_name_ = camera;
  // The camera first: a source that will not open fails the start before the board is armed.
  camera_ = std::make_unique<CameraThread>(
      camera, *feed_, std::chrono::milliseconds(std::llround(1e3 * cfg_.pose_timeout_s)));
  port_ = std::make_unique<LinkValvePort>(
      link, clock_, std::chrono::milliseconds(std::llround(1e3 * cfg_.handshake_timeout_s)),
      *logger_, cfg_.board_id);
}

// Before the loop starts: the camera's first pose (FFmpeg needs a moment to open a stream),
// every valve commanded closed meanwhile (it keeps the board's watchdog fed).
bool SafeSession::prepare() {
  const timing::TimePoint begin = clock_.now();
  while (!StopSignals::flag().load()) {
    const timing::TimePoint now = clock_.now();
    if (bench_ != nullptr) bench_->capture_until(now, *feed_);
    if (const auto e = feed_->latest(); e && e->value.valid) {
      events_.write(EventLevel::Info, "camera",
                    "first pose after " + fmt(timing::to_s(now - begin)) + " s: (" +
                        fmt(e->value.pose.X_m) + ", " + fmt(e->value.pose.Y_m) + ") m, " +
                        fmt(e->value.pose.theta_rad) + " rad");
      last_report_at_ = clock_.now();
      return true;
    }
    if (now - begin > timing::from_s(cfg_.camera_lost_s) || port_->failed()) break;
    port_->command(0, now);
    clock_.sleep_until(now + period_);
  }
  if (StopSignals::flag().load()) return false;
  const auto e = feed_->latest();
  events_.write(EventLevel::Error, "camera",
                "no pose within camera.lost_s = " + fmt(cfg_.camera_lost_s) + " s of the start (" +
                    (e ? std::to_string(e->value.frames) + " frames tracked, the last: " +
                             std::string(vision::track_status_text(e->value.status))
                       : std::string("no frame from ") + camera_name_) +
                    ")");
  return false;
}

std::string SafeSession::prepare_failure() const {
  return port_->failed() ? "link_failed" : "camera_lost";
}

void SafeSession::status_identity(nlohmann::ordered_json& s) const {
  s["configuration"] = configuration_name(cfg_.configuration);
  s["profile"] = controllers::to_string(cfg_.profile);
  s["mode"] = simulate() ? "simulate" : "hil";
}

void SafeSession::status_extra(nlohmann::ordered_json& s, bool opened) const {
  s["table_m"] = {2.0 * kTableHalfX_m, 2.0 * kTableHalfY_m};
  if (opened && camera_name_.starts_with("http")) s["camera_url"] = camera_name_;
}

void SafeSession::check_host_faults_of(std::span<const FaultSpec> faults) const {
  validate_safe_host_faults({faults.begin(), faults.end()});
}

std::optional<std::string> SafeSession::check_target(const SessionCommand& c) const {
  if (c.target_form != TargetForm::PositionM) {
    return "a SAFE session takes `target X Y`: a position on the table in metres";
  }
  const double x = c.target[0], y = c.target[1];
  if (!std::isfinite(x) || !std::isfinite(y) || std::abs(x) > kTableHalfX_m - kTargetEdgeMargin_m ||
      std::abs(y) > kTableHalfY_m - kTargetEdgeMargin_m) {
    return "target (" + fmt(x) + ", " + fmt(y) + ") m is not on the table: |X| <= " +
           fmt(kTableHalfX_m - kTargetEdgeMargin_m) + " m, |Y| <= " +
           fmt(kTableHalfY_m - kTargetEdgeMargin_m) + " m";
  }
  return std::nullopt;
}

void SafeSession::on_start(timing::TimePoint start,
                           const drivers::LatestValue<TimingSnapshot>& loop) {
  BoardSession::on_start(start, loop);
  last_report_at_ = start;
}

std::string SafeSession::progress_text(const SafeTelemetry& r) const {
  char line[200];
  std::snprintf(line, sizeof line,
                "[%6.1f/%.0f s] pose (%+.4f, %+.4f) m  error %.4f m  valves %02X  pose age %.0f ms",
                r.t_s, cfg_.duration_s, r.pose_estimate[0], r.pose_estimate[1],
                std::hypot(r.error_I_m[0], r.error_I_m[1]), r.valves_applied, r.pose_age_ms);
  return line;
}

void SafeSession::write_summary(const SessionOutcome& outcome, const drivers::LinkStats& link) {
  const std::vector<SafeTelemetry>& records = recorder_.records();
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
  ordered_json openings = ordered_json::array();
  for (const double f : m.valve_openings_per_s) openings.push_back(f);
  summary["valves"] = {{"open_time_s", per_valve},
                       {"open_time_total_s", m.valve_open_time_total_s},
                       {"openings_per_s", openings},
                       {"openings_per_s_total", m.valve_openings_per_s_total},
                       {"safety_hold_s", m.time_safety_hold_s}};
  const vision::CaptureStats capture = camera_stats_;
  summary["vision"] = {
      {"source", camera_name_},
      {"frames", e.frames},
      {"frames_without_pose", e.frames_without_pose},
      {"tracker_fallbacks", e.tracker_fallbacks},
      {"frames_ignored", e.frames_ignored},
      {"frames_unreadable", camera_frame_errors_},
      {"estimator_restarts", e.restarts},
      {"dropped", simulate() ? e.frames_missing : capture.dropped + e.frames_missing},
      {"latency_ms", {{"p50", m.pose_age_ms_p50}, {"p99", m.pose_age_ms_p99}, {"max", m.pose_age_ms_max}}},
      {"latency_definition", "age of the pose the law used: frame exposure to control cycle"},
      {"camera_latency_ms", camera_latency_ms()}};
  summary["loop"] = loop_summary_json(outcome.loop, cfg_.rate_Hz, cfg_.overrun, outcome.realtime,
                                      simulate(), stale_cycles_);
  summary["link"] = link_summary_json(link, link_name_);
  summary["faults"] = faults_json(request_.host_faults, request_.board_faults);
  summary["safe_stop"] = {{"reason", outcome.stop_reason}, {"acknowledged", outcome.acknowledged}};
  summary["commands"] = live_.commands_json();
  summary["recorder"] = {{"records", recorder_.stats().pushed}, {"dropped", recorder_.stats().dropped}};
  std::ofstream(dir_ / "summary.json") << summary.dump(2) << '\n';

  if (output_.figures) {
    const std::string title = cfg_.name + ", " + std::string(configuration_name(cfg_.configuration)) +
                              ", " + std::string(controllers::to_string(cfg_.profile)) + " profile";
    const auto plots = write_safe_plots(
        dir_, records,
        {.title = title, .band_m = cfg_.settle_band_m, .start_m = cfg_.start_m, .target_m = cfg_.target_m});
    for (const auto& error : plots.errors) events_.write(EventLevel::Warn, "plots", error);
  }

  std::fprintf(stderr, "run directory: %s\n", dir_.string().c_str());
  std::fprintf(stderr,
               "settling (%.3f m): %s, tail max error %.4f m, valves open %.1f s, safe stop: %s%s\n",
               cfg_.settle_band_m,
               m.settling_time_s ? (fmt(*m.settling_time_s) + " s").c_str() : "never",
               m.max_error_m_tail, m.valve_open_time_total_s, outcome.stop_reason.c_str(),
               outcome.acknowledged ? " (valves closed, acknowledged)" : "");
}

}  // namespace hilstation::daemon
