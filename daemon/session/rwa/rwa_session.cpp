#include "daemon/session/rwa/rwa_session.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "controllers/rwa/gain_profiles.hpp"
#include "controllers/rwa/wheel_bias.hpp"
#include "daemon/results/summary_json.hpp"
#include "daemon/session/link_budget.hpp"
#include "daemon/session/rwa/rwa_metrics.hpp"
#include "daemon/session/rwa/rwa_plots.hpp"
#include "sim/common/units.hpp"

namespace hilstation::daemon {

namespace {

using namespace std::chrono_literals;
using controllers::GainProfile;
using nlohmann::ordered_json;

bool rwa_host_fault_applies(const FaultSpec& f, int wheels) {
  return (f.target == FaultTarget::Wheel && f.channel <= wheels && f.kind != FaultKind::Short) ||
         (f.target == FaultTarget::Link && (f.kind == FaultKind::Loss || f.kind == FaultKind::Drop)) ||
         (f.target == FaultTarget::Board && f.kind == FaultKind::Silent);
}

void check_rwa_host_faults(std::span<const FaultSpec> faults, int wheels) {
  const std::string session = "an RWA session with " + std::to_string(wheels) + " wheels";
  check_host_faults(faults,
                    {.session = session,
                     .takes = "host side: wheelN bias/scale/fail/stuck, link loss/drop, "
                              "board:silent; shorted windings, link latency and corruption belong "
                              "on the board: [faults] board or `hilstation emulate --fault`",
                     .applies = rwa_host_fault_applies,
                     .channels = wheels});
}

// The attitude a `target` command names (checked by check_target).
sim::Quaternion target_quaternion(const SessionCommand& c) noexcept {
  if (c.target_form == TargetForm::EulerDeg) {
    return sim::quat_from_euler321(
        Eigen::Vector3d(c.target[0], c.target[1], c.target[2]) * sim::kDegToRad);
  }
  const sim::Quaternion q(c.target[0], c.target[1], c.target[2], c.target[3]);
  return q.normalized();
}

// Everything that can be refused before a file is written: the host faults and the link budget.
const RwaRunRequest& checked(const RwaRunRequest& r) {
  const RwaConfig& c = r.config;
  check_rwa_host_faults(r.host_faults, c.wheel_count());
  check_link_budget({.rate_Hz = c.rate_Hz,
                     .cycle_bytes = wheel_cycle_wire_bytes(c.wheel_count()),
                     .baud_Bd = c.baud_Bd,
                     .max_utilisation = c.max_link_utilisation});
  return r;
}

// Lab: 20 Hz, near-deadbeat at the 50 Hz rate, so the bias edges of 4.68 / 4.69 are met within
// a cycle of the first report that shows them (docs/performance.md, "Control quality": 5 Hz held
// 0.26 deg, 20 Hz 0.13 deg); at most 0.4 of the loop rate, below the Nyquist check of the key.
double default_offset_observer_Hz(const RwaConfig& cfg) {
  return cfg.profile == GainProfile::lab ? std::min(20.0, 0.4 * cfg.rate_Hz) : 0.0;
}

sim::SpacecraftParams checked_params(const RwaConfig& cfg, const controllers::WheelDistribution& A) {
  sim::SpacecraftParams params = spacecraft_params_of(cfg, A);
  params.inertia_B_kg_m2 *= cfg.inertia_scale;  // the body that turns, not the one designed for
  if (const auto status = sim::check_params(params); status != sim::SpacecraftParamsStatus::Ok) {
    throw std::runtime_error(
        "spacecraft model for " + std::string(configuration_name(cfg.configuration)) + " with the " +
        std::string(controllers::to_string(cfg.profile)) + " profile: " + sim::to_string(status) +
        (status == sim::SpacecraftParamsStatus::InertiaNotPositiveDefinite ? "; use --profile lab" : ""));
  }
  return params;
}

BoardSessionSetup board_session_setup(const RwaRunRequest& r) {
  const RwaConfig& c = r.config;
  RwaConfig as_run = c;
  as_run.host_faults = fault_texts(r.host_faults);
  as_run.board_faults = r.board_faults;
  if (r.start_emulator) as_run.link = "emulate";
  return {.kind = "rwa",
          .name = c.name,
          .out_dir = c.out_dir,
          .source = c.source,
          .effective_config = rwa_config_toml(as_run),
          .mode = r.mode,
          .period = std::chrono::nanoseconds(static_cast<long>(1e9 / c.rate_Hz)),
          .channel_count = c.wheel_count(),
          .seed = c.emulator.seed,
          .output = c.output,
          .duration_s = c.duration_s,
          .acknowledged = ", 0 V acknowledged by the board",
          .not_acknowledged = ", 0 V not acknowledged: the board watchdog zeroes the wheels"};
}

}  // namespace

RwaSession::RwaSession(const RwaRunRequest& request)
    : BoardSession(board_session_setup(checked(request)), request.host_faults),
      request_(request),
      cfg_(request.config),
      n_(cfg_.wheel_count()),
      A_(controllers::WheelDistribution::of(cfg_.configuration)),
      params_(checked_params(cfg_, A_)),
      model_(params_),
      motors_(params_.wheels.begin(), params_.wheels.begin() + n_),
      bias_rad_s_(controllers::wheel_bias_rad_s(A_, motors_, cfg_.wheel_bias_rad_s, cfg_.profile)),
      law_([this] {
        auto profile = attitude_control_profile(cfg_);
        profile.null_space_target_rad_s = bias_rad_s_;
        // Designed for spacecraft.inertia_kg_m2 whatever spacecraft.inertia_scale makes the plant.
        const sim::SpacecraftParams nominal = spacecraft_params_of(cfg_, A_);
        return make_attitude_law(cfg_.law, profile, A_, nominal, sim::SpacecraftModel(nominal));
      }()),
      voltage_limit_V_(motors_[0].voltage_limit_V),
      // Lab: each wheel's voltage offset is estimated from its tachometer and taken off its
      // commands (controllers/rwa/wheel_offset_observer.hpp); thesis: off, the law alone copes.
      offset_observer_Hz_(cfg_.offset_observer_Hz.value_or(default_offset_observer_Hz(cfg_))),
      substeps_(std::max(1, static_cast<int>(std::ceil(
                                1.0 / cfg_.rate_Hz /
                                request.spacecraft_step_s.value_or(request.mode == SessionMode::Simulate
                                                                       ? kSpacecraftStep_s
                                                                       : kHilSpacecraftStep_s))))),
      // 10 % of the torque rating about the stiffest axis by default: the feedback keeps the rest.
      slew_limits_{.rate_rad_s = cfg_.guidance.slew_rate_rad_s,
                   .accel_rad_s2 = cfg_.guidance.slew_accel_rad_s2.value_or(
                       0.1 * sim::kRatedTorque_Nm / model_.total_inertia_B_kg_m2().diagonal().maxCoeff())} {
  const double period_s = 1.0 / cfg_.rate_Hz;
  for (int i = 0; i < n_; ++i) {
    offset_observers_.push_back(value_or_throw(
        controllers::WheelOffsetObserver::make(motors_[i], {.bandwidth_Hz = offset_observer_Hz_},
                                               period_s),
        "wheel offset observer"));
    // Tachometer speed -> smoothed speed and acceleration (thesis §4.3: "smoothed and
    // differentiated"), a critically damped alpha-beta tracker per wheel.
    estimators_.push_back(value_or_throw(
        controllers::AlphaBetaEstimator::make(cfg_.speed_filter_Hz, period_s), "speed estimator"));
  }
  const Eigen::Vector3d qv0(cfg_.q0_vector[0], cfg_.q0_vector[1], cfg_.q0_vector[2]);
  x_ = model_.state_held_in_lvlh(sim::Quaternion(
      qv0.x(), qv0.y(), qv0.z(), std::sqrt(std::max(0.0, 1.0 - qv0.squaredNorm()))));  // Eq. 4.59
  if (cfg_.guidance.enabled) guidance_.emplace(x_.q_BL, target_q_, slew_limits_);
  for (int i = 0; i < n_; ++i) believed_healthy_.set(i);
  controllability_ = worst_controllability_ = controllers::analyze_controllability(A_, believed_healthy_);
  events_.write(EventLevel::Info, "session",
                "RWA session " + cfg_.name + ", configuration " +
                    std::string(configuration_name(cfg_.configuration)) + ", profile " +
                    std::string(controllers::to_string(cfg_.profile)) + ", mode " +
                    (simulate() ? "simulate" : "hil"));
}

int run_rwa_session(const RwaRunRequest& request) { return RwaSession(request).run(); }

int RwaSession::run() {
  return execute({.period = period_,
                  .overrun = cfg_.overrun,
                  .max_duration = std::chrono::nanoseconds(static_cast<long>(cfg_.duration_s * 1e9)),
                  .publish_every_cycles = static_cast<std::uint64_t>(cfg_.rate_Hz),
                  .spin_margin = std::chrono::microseconds{cfg_.spin_margin_us}},
                 cfg_.realtime_priority, request_.progress);
}

void RwaSession::open() {
  if (simulate()) {
    if (!cfg_.emulator.firmware.empty()) {
      events_.write(EventLevel::Warn, "emulator",
                    "emulator.firmware is not run by simulate: the C++ wheel board runs in process "
                    "(the firmware runs with `hilstation run --emulate`)");
    }
    const std::vector<FaultSpec> faults = parse_fault_specs(request_.board_faults);
    WheelBoardConfig board = wheel_board_config(n_, model_profile(cfg_.profile), cfg_.emulator, faults);
    board.board_id = cfg_.board_id;
    port_ = std::make_unique<InProcessWheelPort>(
        std::move(board), radio_link_config(cfg_.emulator, cfg_.baud_Bd, faults), cfg_.emulator.seed,
        clock_.now());
    link_name_ = "in-process";
    return;
  }
  const bool emulate = request_.start_emulator || cfg_.link == "emulate";
  if (emulate) {
    emulator_ = std::make_unique<EmulatorProcess>(request_.hilstation_binary,
                                                  wheel_emulator_arguments(cfg_, request_.board_faults),
                                                  dir_ / "emulator.log", 10s);
    events_.write(EventLevel::Info, "emulator", "started on " + emulator_->pty_path());
    if (!cfg_.emulator.firmware.empty()) {
      events_.write(
          EventLevel::Info, "emulator",
          "board: the firmware " + cfg_.emulator.firmware.string() +
              " in simavr; its own board id, watchdog and ADC tachometer (1.02 rad/s a "
              "count) replace emulator.watchdog_ms, tach_quantum_rad_s and tach_delay_ms");
    }
  }
  const drivers::LinkConfig link = link_config(cfg_.link, emulate);
  const auto handshake = std::chrono::milliseconds(static_cast<long>(cfg_.handshake_timeout_s * 1000.0));
  port_ = std::make_unique<LinkWheelPort>(link, clock_, handshake, *logger_, cfg_.board_id, n_);
}

// Before the session starts (the simulated body is not integrated yet) the wheels are brought
// to their bias speed (controllers::spin_up_voltage_V); the last command is repeated every
// period (it keeps the board's watchdog fed through a lost frame) and recomputed whenever a
// fresh report arrives.
bool RwaSession::prepare() {
  if (bias_rad_s_.cwiseAbs().maxCoeff() == 0.0) return true;
  spin_up_reached_ = false;
  const timing::TimePoint begin = clock_.now();
  timing::TimePoint deadline = begin;
  std::uint64_t generation = 0;
  int settled_reports = 0;
  std::array<double, sim::kMaxWheels> volts{};
  while (clock_.now() - begin < 10s && !StopSignals::flag().load() && !port_->failed()) {
    const timing::TimePoint now = clock_.now();
    if (const auto report = port_->latest(now); report && report->generation != generation) {
      generation = report->generation;
      bool settled = true;
      for (int i = 0; i < n_; ++i) {
        const double speed = report->value.speed_rad_s[i];
        volts[i] = controllers::spin_up_voltage_V(motors_[i], bias_rad_s_[i], speed);
        settled = settled && std::abs(speed - bias_rad_s_[i]) < controllers::kSpinUpBand_rad_s;
      }
      settled_reports = settled ? settled_reports + 1 : 0;
      if (settled_reports >= 10) {
        spin_up_reached_ = true;
        break;
      }
    }
    port_->command(drivers::WheelCommand::make(volts, n_, voltage_limit_V_), now);
    deadline += period_;
    clock_.sleep_until(deadline);
  }
  const double time_s = timing::to_s(clock_.now() - begin);
  events_.write(spin_up_reached_ ? EventLevel::Info : EventLevel::Warn, "spin_up",
                spin_up_reached_ ? "wheels at their bias speed after " + std::to_string(time_s) + " s"
                                 : "wheels did not reach their bias speed within the spin-up time");
  return spin_up_reached_;
}

std::string RwaSession::prepare_failure() const {
  return port_->failed() ? "link_failed" : "spin_up_failed";
}

void RwaSession::status_identity(nlohmann::ordered_json& s) const {
  s["configuration"] = configuration_name(cfg_.configuration);
  s["profile"] = controllers::to_string(cfg_.profile);
  s["law"] = cfg_.law == AttitudeLaw::Pd ? "pd" : "smc";
  s["mode"] = simulate() ? "simulate" : "hil";
}

void RwaSession::status_extra(nlohmann::ordered_json& s, bool) const {
  s["controllability_rank"] = controllability_rank_.load();
  ordered_json axes = ordered_json::array();
  for (int i = 0; i < n_; ++i) {
    const Eigen::Vector3d a = A_.matrix().col(i);
    axes.push_back({a.x(), a.y(), a.z()});
  }
  s["wheel_axes_B"] = axes;
}

void RwaSession::check_host_faults_of(std::span<const FaultSpec> faults) const {
  check_rwa_host_faults(faults, n_);
}

std::optional<std::string> RwaSession::check_target(const SessionCommand& c) const {
  for (int k = 0; k < c.target_size; ++k) {
    if (!std::isfinite(c.target[static_cast<std::size_t>(k)])) return "target values must be finite";
  }
  if (c.target_form == TargetForm::EulerDeg) {
    for (int k = 0; k < 3; ++k) {
      if (std::abs(c.target[static_cast<std::size_t>(k)]) > 180.0) {
        return "Euler angles are in degrees within [-180, 180]";
      }
    }
    return std::nullopt;
  }
  if (c.target_form == TargetForm::Quaternion) {
    const double norm = Eigen::Vector4d(c.target[0], c.target[1], c.target[2], c.target[3]).norm();
    if (std::abs(norm - 1.0) > 1e-3) {
      return "not a unit quaternion (norm " + std::to_string(norm) + "; scalar last)";
    }
    return std::nullopt;
  }
  return "an RWA session takes `target euler X Y Z` (degrees) or `target quat Q1 Q2 Q3 Q4`";
}

void RwaSession::apply_command(const SessionCommand& c) noexcept {
  if (c.kind == CommandKind::Stop) operator_stop_ = true;
  if (c.kind != CommandKind::Target) return;
  target_q_ = target_quaternion(c);
  if (guidance_) {
    guidance_.emplace(x_.q_BL, target_q_, slew_limits_);
    guidance_start_s_ = rec_.t_s;
  }
}

std::string RwaSession::progress_text(const RwaTelemetry& r) const {
  char line[256];
  int used = std::snprintf(line, sizeof line,
                           "[%6.1f/%.0f s] euler [%+7.3f %+7.3f %+7.3f] deg  rho %.3f  wheels [",
                           r.t_s, cfg_.duration_s, r.euler321_deg[0], r.euler321_deg[1],
                           r.euler321_deg[2], r.rho);
  for (int i = 0; i < r.wheel_count && used > 0 && used < 200; ++i) {
    used += std::snprintf(line + used, sizeof line - static_cast<std::size_t>(used), "%s%+6.0f",
                          i ? " " : "", r.wheel_speed_rad_s[i]);
  }
  return std::string(line) + "] rad/s  overruns " + std::to_string(r.overruns);
}

void RwaSession::write_summary(const SessionOutcome& outcome, const drivers::LinkStats& link) {
  const std::vector<RwaTelemetry>& records = recorder_.records();
  const RwaRunMetrics metrics = compute_rwa_metrics(records, cfg_.settle_band_deg, 10.0);
  ordered_json summary;
  summary["kind"] = "rwa";
  summary["config"] = cfg_.name;
  summary["configuration"] = configuration_name(cfg_.configuration);
  summary["profile"] = controllers::to_string(cfg_.profile);
  summary["law"] = cfg_.law == AttitudeLaw::Pd ? "pd" : "smc";
  summary["mode"] = simulate() ? "simulate" : "hil";
  summary["scenario"] = request_.scenario.empty() ? ordered_json(nullptr) : ordered_json(request_.scenario);
  summary["duration_s"] = records.empty() ? 0.0 : records.back().t_s;
  summary["attitude"] = {
      {"band_deg", cfg_.settle_band_deg},
      {"settling_time_s", optional_json(metrics.settling_time_s)},
      {"max_abs_euler_deg_tail", metrics.max_abs_euler_tail_deg},
      {"rms_euler_deg_tail", metrics.rms_euler_tail_deg},
      {"chatter_index", finite_json(metrics.chatter.index)},
      {"chatter_torque_rms_Nm", finite_json(metrics.chatter.torque_rms_Nm)},
  };
  summary["loop"] = loop_summary_json(outcome.loop, cfg_.rate_Hz, cfg_.overrun, outcome.realtime,
                                      simulate(), stale_cycles_);
  summary["link"] = link_summary_json(link, link_name_);
  summary["faults"] = faults_json(request_.host_faults, request_.board_faults);
  ordered_json offsets = ordered_json::array(), offset_peaks = ordered_json::array();
  for (int i = 0; i < n_; ++i) {
    offsets.push_back(offset_observers_[i].offset_V());
    offset_peaks.push_back(offset_max_abs_V_[i]);
  }
  summary["wheels"] = {{"offset_observer_hz", offset_observer_Hz_},
                       {"offset_estimate_V_final", offsets},
                       {"offset_estimate_V_max_abs", offset_peaks}};
  const auto& worst = worst_controllability_;
  ordered_json axis = nullptr;
  if (worst.rank < 3) {
    const Eigen::Vector3d a = worst.uncontrollable_axes_B[0];
    axis = {a.x(), a.y(), a.z()};
  }
  summary["controllability"] = {
      {"rank", worst.rank},
      {"uncontrolled_axis", axis},
      {"since_s", worst.rank < 3 ? ordered_json(worst_controllability_t_s_) : ordered_json(nullptr)},
      {"converged_claim_valid", worst.rank == 3}};
  summary["safe_stop"] = {{"reason", outcome.stop_reason}, {"acknowledged", outcome.acknowledged}};
  summary["commands"] = live_.commands_json();
  nlohmann::json metrics_json;
  to_json(metrics_json, metrics);
  summary["metrics"] = ordered_json::parse(metrics_json.dump());
  summary["recorder"] = {{"records", recorder_.stats().pushed}, {"dropped", recorder_.stats().dropped}};
  std::ofstream(dir_ / "summary.json") << summary.dump(2) << '\n';
  if (output_.figures) {
    const auto plots =
        write_rwa_plots(dir_, records, std::string(controllers::to_string(cfg_.profile)), cfg_.name);
    for (const auto& error : plots.errors) events_.write(EventLevel::Warn, "plots", error);
  }

  std::fprintf(stderr, "run directory: %s\n", dir_.string().c_str());
  const auto& settling = metrics.settling_time_s;
  std::fprintf(stderr,
               "settling (±%.2f deg): %s, tail max |euler| %.3f deg, chatter index %.3f, safe stop: "
               "%s%s\n",
               cfg_.settle_band_deg, settling ? (std::to_string(*settling) + " s").c_str() : "never",
               metrics.max_abs_euler_tail_deg, metrics.chatter.index, outcome.stop_reason.c_str(),
               outcome.acknowledged ? " (0 V acknowledged)" : "");
  if (worst.rank < 3) {
    const auto& a = worst.uncontrollable_axes_B[0];
    std::fprintf(stderr,
                 "controllability: rank %d from t = %.1f s; no torque about [%+.4f %+.4f %+.4f]: "
                 "three-axis convergence is not possible\n",
                 worst.rank, worst_controllability_t_s_, a.x(), a.y(), a.z());
  }
}

}  // namespace hilstation::daemon
