// The control cycle of the SAFE session (design.md §3), in the scheduler's three phases; the
// session's set-up and summary are in safe_session.cpp.

#include <cmath>
#include <limits>

#include "controllers/safe/safe_thruster_firing.hpp"
#include "daemon/session/safe/safe_session.hpp"

namespace hilstation::daemon {

namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

double ms_between(std::int64_t from_ns, timing::TimePoint to) {
  return 1e-6 * static_cast<double>(to.time_since_epoch().count() - from_ns);
}

std::uint32_t report_status_flags(std::uint8_t status) {
  std::uint32_t flags = 0;
  if (status & protocol::valve_flag::kWatchdogClosed) flags |= safe_status::kWatchdogClosed;
  if (status & protocol::valve_flag::kInterlock) flags |= safe_status::kInterlock;
  if (status & protocol::valve_flag::kFault) flags |= safe_status::kValveFault;
  return flags;
}

std::uint8_t valve_mask(const std::bitset<kMaxFaultChannels>& valves) {
  return static_cast<std::uint8_t>(valves.to_ulong());
}

}  // namespace

// Read: the host faults of this instant, the newest pose (and whether it is recent enough to fire
// on), the newest valve report.
CycleResult SafeSession::read(const CycleTick& tick) noexcept {
  const timing::TimePoint now = tick.now;
  rec_ = SafeTelemetry{};
  rec_.t_s = timing::to_s(tick.index * period_);
  live_.take_commands([this](const SessionCommand& c) {
    if (c.kind == CommandKind::Stop) operator_stop_ = true;
    if (c.kind == CommandKind::Target) target_I_m_ = {c.target[0], c.target[1]};
  });
  rec_.target_m = {target_I_m_.x(), target_I_m_.y()};
  faults_ = active_host_faults(live_.faults(), rec_.t_s, host_rng_);
  rec_.fault_flags = faults_.flags;
  feed_->set_ignoring(faults_.camera_drop);
  if (bench_ != nullptr) bench_->capture_until(now, *feed_);

  // A read that lost the race with the camera thread keeps the previous estimate.
  if (const auto estimate = feed_->latest()) last_estimate_ = estimate->value;
  const PoseEstimate& e = last_estimate_;
  rec_.camera_frames = e.frames;
  rec_.leds = static_cast<double>(e.leds);
  rec_.pose_measured = e.measured;
  if (e.frames > 0 && e.status != vision::TrackStatus::ok) rec_.status_flags |= safe_status::kNoPose;
  if (camera_ && camera_->state() != vision::CaptureState::running) {
    rec_.status_flags |= safe_status::kCameraStalled;
  }
  rec_.pose_age_ms = e.valid ? ms_between(e.pose_time_ns, now) : kNan;
  pose_fresh_ = e.valid && rec_.pose_age_ms <= 1e3 * cfg_.pose_timeout_s;
  pose_ = e.valid ? extrapolate(e, now) : controllers::SafePose{kNan, kNan, kNan};
  rec_.pose_estimate = {pose_.X_m, pose_.Y_m, pose_.theta_rad};
  rec_.rate_estimate = {e.rate.X_dot_m_s, e.rate.Y_dot_m_s, e.rate.theta_rate_rad_s};
  rec_.error_I_m = {pose_.X_m - target_I_m_.x(), pose_.Y_m - target_I_m_.y()};

  const auto report =
      (faults_.board_silent || faults_.link_drop) ? std::nullopt : port_->latest(now);
  if (report && report->generation != last_report_generation_) {
    last_report_generation_ = report->generation;
    last_report_at_ = now;
    applied_mask_ = report->value.applied_mask;
    report_flags_ = report_status_flags(report->value.status);
  } else {
    ++stale_cycles_;
    rec_.status_flags |= safe_status::kReportStale;
  }
  rec_.status_flags |= report_flags_;
  rec_.valves_applied = applied_mask_;
  return CycleResult::Ok;
}

// Update: the law on a fresh pose (Eqs. 3.64-3.73) and the firing table (spec §10.6); otherwise
// every valve closed in this very cycle.
CycleResult SafeSession::update(const CycleTick&) noexcept {
  rec_.error_B = {kNan, kNan, kNan, kNan};
  if (!pose_fresh_) {
    rec_.status_flags |= safe_status::kPoseStale | safe_status::kSafetyHold;
    return CycleResult::Ok;
  }
  const controllers::SafePoseRate& rate = last_estimate_.rate;
  const controllers::SafeBodyError error = body_frame_error(pose_, rate, target_I_m_);
  const controllers::SafeSpin spin{rate.theta_rate_rad_s, 0.0};
  const controllers::SafeForceCommand command =
      controllers::safe_control_law(cfg_.configuration, error, spin, profile_.gains);
  rec_.error_B = {error.x_m, error.y_m, error.x_dot_m_s, error.y_dot_m_s};
  rec_.surface_m_s = {command.surface_x_m_s, command.surface_y_m_s};
  rec_.force_B_N = {command.force_B_N.x(), command.force_B_N.y()};
  rec_.valves_commanded = static_cast<std::uint32_t>(controllers::valve_command(command).to_ulong());
  return CycleResult::Ok;
}

// Write: host valve faults, the interlock as the last stage, then the checks that end the
// session before the send (a stopping cycle fires nothing, and neither does a stale one, whatever
// a host valve fault says), the send and the telemetry row.
CycleResult SafeSession::write(const CycleTick& tick) noexcept {
  const std::uint8_t stuck = valve_mask(faults_.stuck);
  const std::uint8_t newly_stuck = stuck & ~stuck_valves_;
  stuck_mask_ = static_cast<std::uint8_t>((stuck_mask_ & ~newly_stuck) | (sent_mask_ & newly_stuck));
  stuck_valves_ = stuck;
  auto mask = static_cast<std::uint8_t>(rec_.valves_commanded);
  mask = static_cast<std::uint8_t>((mask & ~stuck) | (stuck_mask_ & stuck));
  mask = static_cast<std::uint8_t>(mask & ~valve_mask(faults_.failed));
  mask = static_cast<std::uint8_t>(controllers::interlock(sim::ValveMask(mask)).to_ulong());
  stop_reason_ = stop_check(tick.now);
  CycleResult result = CycleResult::Ok;
  if (stop_reason_ != "completed") {
    rec_.status_flags |= safe_status::kSafeStop;
    result = CycleResult::Error;
  }
  if (!pose_fresh_ || result != CycleResult::Ok) mask = 0;
  rec_.valves_commanded = mask;
  if (!faults_.link_drop && !faults_.lose_command) {
    port_->command(mask, tick.now);
    sent_mask_ = mask;
  }

  publish(rec_, tick, 10);
  return result;
}

std::string SafeSession::stop_check(timing::TimePoint now) const noexcept {
  const bool finite = std::isfinite(rec_.pose_estimate[0]) && std::isfinite(rec_.pose_estimate[1]);
  if (port_->failed()) return "link_failed";
  if (now - last_report_at_ > timing::from_s(cfg_.report_timeout_s)) return "link_lost";
  if (!(rec_.pose_age_ms <= 1e3 * cfg_.camera_lost_s)) return "camera_lost";  // NaN: never a pose
  if (!finite) return "non_finite";
  if (std::abs(rec_.pose_estimate[0]) > kTableHalfX_m ||
      std::abs(rec_.pose_estimate[1]) > kTableHalfY_m) {
    return "off_table";
  }
  return operator_stop_ ? "operator" : "completed";
}

}  // namespace hilstation::daemon
