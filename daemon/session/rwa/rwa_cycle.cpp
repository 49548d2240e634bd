// The control cycle of the RWA session (design.md §3), in the scheduler's three phases; the
// session's set-up and summary are in rwa_session.cpp.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <variant>

#include "controllers/rwa/reaction_torque.hpp"
#include "daemon/session/rwa/rwa_session.hpp"
#include "sim/attitude/wheel_motor.hpp"
#include "sim/common/units.hpp"

namespace hilstation::daemon {

// Read: the newest tachometer report -> smoothed speed and acceleration -> reaction torque, then
// the simulated spacecraft over the period with it (Eqs. 4.4, 4.7): what the law sees.
CycleResult RwaSession::read(const CycleTick& tick) noexcept {
  const double t = std::chrono::duration<double>(tick.now - start_).count();
  const double dt = std::chrono::duration<double>(tick.period).count();
  rec_ = RwaTelemetry{};
  rec_.t_s = std::chrono::duration<double>(tick.index * period_).count();
  rec_.wheel_count = n_;
  live_.take_commands([this](const SessionCommand& c) { apply_command(c); });
  faults_ = active_host_faults(live_.faults(), rec_.t_s, host_rng_);
  rec_.fault_flags = faults_.flags;
  read_report((faults_.link_drop || faults_.board_silent) ? std::nullopt : port_->latest(tick.now));

  sim::SpacecraftInput input;
  input.drive = sim::WheelDrive::ReactionTorque;
  for (int i = 0; i < n_; ++i) {
    x_.wheel_speed_rad_s[i] = estimators_[i].value();
    const double tau = controllers::reaction_torque_Nm(model_.wheel_inertia_kg_m2()[i],
                                                       estimators_[i].rate(), A_.matrix().col(i),
                                                       omega_dot_prev_);  // Eq. S-1
    input.reaction_torque_Nm[i] = faults_.failed[i] ? 0.0 : faults_.scale[i] * tau;
    rec_.wheel_speed_rad_s[i] = estimators_[i].value();
    rec_.reaction_torque_Nm[i] = input.reaction_torque_Nm[i];
  }
  const Eigen::Vector3d omega_before = x_.omega_BI_B_rad_s;
  const double h = dt / substeps_;
  x_ = model_.steps(t, x_, input, h, substeps_);
  omega_dot_prev_ = (x_.omega_BI_B_rad_s - omega_before) / dt;
  const Eigen::Vector3d torque_B = A_.matrix().leftCols(n_) * input.reaction_torque_Nm.head(n_);
  for (int k = 0; k < 3; ++k) rec_.torque_B_Nm[k] = torque_B[k];
  return CycleResult::Ok;
}

void RwaSession::read_report(
    const std::optional<drivers::Versioned<drivers::WheelReport>>& report) noexcept {
  if (!report || report->generation == last_generation_) {
    ++stale_cycles_;
    rec_.status_flags |= rwa_status::kReportStale;
    for (int i = 0; i < n_; ++i) estimators_[i].coast();
    return;
  }
  last_generation_ = report->generation;
  last_report_s_ = rec_.t_s;
  // Periods between this sample and the previous one; 0 when either command is not known (the
  // spin-up's, one sent before an outage): then one period, as a report read on time.
  const SentCommand& sent = sent_commands_[report->value.ack_seq % sent_commands_.size()];
  const bool known = sent.valid && sent.seq == report->value.ack_seq;
  constexpr std::uint64_t kMaxSpan = 8;
  const std::uint64_t span =
      known && last_sample_cycle_ && sent.cycle > *last_sample_cycle_ &&
              sent.cycle - *last_sample_cycle_ <= kMaxSpan
          ? sent.cycle - *last_sample_cycle_
          : 0;
  last_sample_cycle_ = known ? std::optional<std::uint64_t>(sent.cycle) : std::nullopt;
  for (int i = 0; i < n_; ++i) {
    if (span > 0) {
      estimators_[i].update_spanning(report->value.speed_rad_s[i], static_cast<int>(span));
    } else {
      estimators_[i].update(report->value.speed_rad_s[i]);
    }
    offset_observers_[i].correct(report->value.speed_rad_s[i], report->value.ack_seq);
    const std::uint8_t s = report->value.status[i];
    board_reports_failed_[i] = (s & protocol::wheel_flag::kFailed) != 0;
    if (s & protocol::wheel_flag::kWatchdogZeroed) rec_.status_flags |= rwa_status::kWatchdogActive;
    if (s & protocol::wheel_flag::kVoltageLimited) rec_.status_flags |= rwa_status::kVoltageLimited;
    if (s & protocol::wheel_flag::kSpeedLimited) rec_.status_flags |= rwa_status::kSpeedLimited;
  }
}

// Update: the attitude law (Eqs. 4.29, 4.39, 4.40 or 4.60) and its voltages (Eq. 4.28), for the
// wheels believed healthy.
CycleResult RwaSession::update(const CycleTick& tick) noexcept {
  check_controllability();
  check_wheel_speeds();
  const Eigen::Vector3d omega_LI_B = sim::orbit_rate_B_rad_s(x_.q_BL, params_.orbit_rate_rad_s);
  const controllers::SlewReference ref = guidance_ ? guidance_->at(rec_.t_s - guidance_start_s_)
                                                  : controllers::SlewReference{.q_DL = target_q_};
  for (int k = 0; k < 4; ++k) rec_.target_q_DL[k] = ref.q_DL[k];
  error_ = controllers::make_attitude_error(x_.q_BL, model_.omega_BL_B_rad_s(x_), omega_LI_B,
                                            ref.q_DL, ref.omega_DL_D_rad_s);
  error_.feedforward_torque_B_Nm =
      model_.total_inertia_B_kg_m2() * (error_.C_e_BBd * ref.omega_dot_DL_D_rad_s2);
  controllers::WheelVector speeds(n_);
  for (int i = 0; i < n_; ++i) speeds[i] = estimators_[i].value();
  const double dt = std::chrono::duration<double>(tick.period).count();
  command_ = std::visit([&](auto& law) { return law.update(error_, speeds, dt); }, law_);
  if (const auto* smc = std::get_if<controllers::SlidingModeAttitudeController>(&law_)) {
    const auto& st = smc->status();
    for (int k = 0; k < 3; ++k) rec_.sigma_B_rad_s[k] = st.sigma_B_rad_s[k];
    rec_.rho = st.rho;
  }
  return CycleResult::Ok;
}

void RwaSession::check_controllability() noexcept {
  controllers::WheelMask healthy;
  for (int i = 0; i < n_; ++i) healthy.set(i, !faults_.failed[i] && !board_reports_failed_[i]);
  if (healthy != believed_healthy_) {
    believed_healthy_ = healthy;
    controllability_ = controllers::analyze_controllability(A_, healthy);
    controllability_rank_.store(controllability_.rank, std::memory_order_relaxed);
    if (auto* smc = std::get_if<controllers::SlidingModeAttitudeController>(&law_)) {
      if (cfg_.profile == controllers::GainProfile::lab) {
        smc->set_wheel_effectiveness(controllers::effectiveness_from_mask(healthy, n_));
      }
    }
    if (controllability_.rank < worst_controllability_.rank) {
      worst_controllability_ = controllability_;
      worst_controllability_t_s_ = rec_.t_s;
    }
    const bool lost = controllability_.rank < 3;
    recorder_.post_event(
        {.t_s = rec_.t_s,
         .level = lost ? EventLevel::Warn : EventLevel::Info,
         .text = lost ? "controllability lost: healthy wheels span fewer than 3 axes, rank"
                      : "healthy wheel set changed, rank",
         .value = static_cast<double>(controllability_.rank)});
  }
  if (controllability_.rank < 3) rec_.status_flags |= rwa_status::kUncontrollable;
}

void RwaSession::check_wheel_speeds() noexcept {
  // A zone is left when the speed has been clear of its band, with a margin, for kLeave_s: a
  // wheel driven in pulses swings by tens of rad/s from one cycle to the next.
  constexpr double kDeadZoneMargin_V = 0.01;  // the compensator's edge margin
  constexpr double kDeadZoneLeave_V = 0.15;
  constexpr double kNearLimit = 0.9, kLimitLeave = 0.85;  // of the speed limit
  constexpr double kLeave_s = 2.0;
  for (int i = 0; i < n_; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (faults_.failed[k] || board_reports_failed_[k]) continue;
    const sim::WheelMotorParams& m = motors_[k];
    const double speed = std::abs(estimators_[k].value());
    // Eqs. 4.22, 4.25, 4.28 with no reaction torque: the voltage that holds the speed.
    const double hold_V = m.back_emf_constant_V_s_rad * speed +
                          m.armature_resistance_ohm / m.torque_constant_Nm_A *
                              sim::friction_torque_Nm(m, speed, 0.0);
    const bool in_dead_zone = m.dead_zone_V > 0.0 && hold_V < m.dead_zone_V + kDeadZoneMargin_V;
    const bool clear_of_dead_zone = m.dead_zone_V <= 0.0 || hold_V > m.dead_zone_V + kDeadZoneLeave_V;
    const bool near_limit = speed >= kNearLimit * m.speed_limit_rad_s;
    const bool clear_of_limit = speed < kLimitLeave * m.speed_limit_rad_s;
    if (!(clear_of_dead_zone && clear_of_limit)) clear_since_s_[k] = rec_.t_s;
    const bool left = rec_.t_s - clear_since_s_[k] >= kLeave_s;
    const SpeedZone was = speed_zone_[k];
    SpeedZone zone = was;
    if (near_limit) {
      zone = SpeedZone::NearLimit;
    } else if (in_dead_zone && was != SpeedZone::Unknown) {
      zone = SpeedZone::DeadZone;
    } else if (left || (was == SpeedZone::Unknown && clear_of_dead_zone && clear_of_limit)) {
      zone = SpeedZone::Clear;
    }
    speed_zone_[k] = zone;
    if (zone == was || (was == SpeedZone::Unknown && zone == SpeedZone::Clear)) continue;
    const char* text =
        zone == SpeedZone::DeadZone
            ? "wheel speed so low that the voltage holding it is inside the driver's dead zone "
              "(torque in pulses only), wheel"
        : zone == SpeedZone::NearLimit ? "wheel speed at 90 % of its limit, wheel"
                                       : "wheel speed clear of the dead zone and of its limit again, wheel";
    recorder_.post_event({.t_s = rec_.t_s,
                          .level = zone == SpeedZone::Clear ? EventLevel::Info : EventLevel::Warn,
                          .text = text,
                          .value = static_cast<double>(i + 1)});
  }
}

// Write: offset compensation and host faults on the voltages, the safe command, send; then the
// telemetry row and the checks that end the session.
CycleResult RwaSession::write(const CycleTick& tick) noexcept {
  std::array<double, sim::kMaxWheels> volts{}, intended_V{};
  for (int i = 0; i < n_; ++i) {
    const double offset_V = offset_observers_[i].offset_V();
    rec_.offset_estimate_V[i] = offset_V;
    double v = command_.valid ? command_.wheel_voltage_V[i] - offset_V : 0.0;
    intended_V[i] = v;
    offset_max_abs_V_[i] = std::max(offset_max_abs_V_[i], std::abs(offset_V));
    if (offset_reported_[i] != (std::abs(offset_V) > (offset_reported_[i] ? 0.025 : 0.05))) {
      offset_reported_[i] = !offset_reported_[i];
      recorder_.post_event({.t_s = rec_.t_s,
                            .level = offset_reported_[i] ? EventLevel::Warn : EventLevel::Info,
                            .text = offset_reported_[i]
                                        ? "voltage offset estimated on a wheel (compensated), wheel"
                                        : "wheel voltage offset back below 25 mV, wheel",
                            .value = static_cast<double>(i + 1)});
    }
    v += faults_.bias[i];
    if (faults_.failed[i]) v = 0.0;
    if (faults_.stuck[i] && !was_stuck_[i]) held_V_[i] = last_V_[i];
    if (faults_.stuck[i]) v = held_V_[i];
    was_stuck_[i] = faults_.stuck[i];
    volts[i] = v;
  }
  const auto sent = drivers::WheelCommand::make(volts, n_, voltage_limit_V_);
  for (int i = 0; i < n_; ++i) last_V_[i] = rec_.voltage_cmd_V[i] = sent.voltage_V()[i];
  if (!faults_.link_drop && !faults_.lose_command) {
    port_->command(sent, tick.now);
    const std::uint16_t seq = port_->last_command_seq();
    sent_commands_[seq % sent_commands_.size()] = {.seq = seq, .cycle = tick.index, .valid = true};
  }
  // The observers predict with what the controller meant: the faults act downstream.
  const auto intended = drivers::WheelCommand::make(intended_V, n_, voltage_limit_V_);
  for (int i = 0; i < n_; ++i) {
    offset_observers_[i].predict(intended.voltage_V()[i], port_->last_command_seq());
  }

  // A state that went non-finite is recorded as NaN, not as the identity the quaternion
  // normalisation makes of it.
  const bool state_finite = x_.q_BL.allFinite() && x_.omega_BI_B_rad_s.allFinite();
  for (int k = 0; k < 4; ++k) rec_.q_BL[k] = state_finite ? x_.q_BL[k] : std::nan("");
  const Eigen::Vector3d euler = state_finite
                                    ? Eigen::Vector3d(sim::euler321_from_quat(x_.q_BL) * sim::kRadToDeg)
                                    : Eigen::Vector3d::Constant(std::nan(""));
  for (int k = 0; k < 3; ++k) {
    rec_.euler321_deg[k] = euler[k];
    rec_.omega_e_B_rad_s[k] = error_.omega_e_B_rad_s[k];
  }
  const bool finite = command_.valid && state_finite && sent.non_finite() == 0;
  const CycleResult result = check_safety(finite);
  publish(rec_, tick, 25);
  return result;
}

// Anything wrong ends the session in its safe state.
CycleResult RwaSession::check_safety(bool finite) noexcept {
  double max_speed = 0.0;
  for (int i = 0; i < n_; ++i) max_speed = std::max(max_speed, std::abs(rec_.wheel_speed_rad_s[i]));
  if (operator_stop_ && stop_reason_ == "completed") stop_reason_ = "operator";
  if (!finite) {
    stop_reason_ = "non_finite";
  } else if (port_->failed()) {
    stop_reason_ = "link_failed";
  } else if (rec_.t_s - last_report_s_ > cfg_.report_timeout_s) {
    stop_reason_ = "link_lost";
  } else if (max_speed > cfg_.overspeed_rad_s) {
    stop_reason_ = "overspeed";
  }
  if (stop_reason_ == "completed") return CycleResult::Ok;
  rec_.status_flags |= rwa_status::kSafeStop;
  return CycleResult::Error;
}

}  // namespace hilstation::daemon
