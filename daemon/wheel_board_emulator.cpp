#include "daemon/wheel_board_emulator.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <type_traits>
#include <utility>
#include <variant>

namespace hilstation::daemon {
namespace {

std::chrono::nanoseconds period_of(double rate_Hz) noexcept {
  if (!(rate_Hz > 0.0)) return std::chrono::nanoseconds{0};
  const auto ns = static_cast<std::int64_t>(std::llround(1e9 / rate_Hz));
  return std::chrono::nanoseconds{std::max<std::int64_t>(ns, 1)};
}

std::uint16_t saturate_u16(std::uint64_t value) noexcept {
  return static_cast<std::uint16_t>(
      std::min<std::uint64_t>(value, std::numeric_limits<std::uint16_t>::max()));
}

}  // namespace

WheelBoardEmulator::WheelBoardEmulator(WheelBoardConfig config, std::mt19937_64& rng,
                                       TimePoint power_on)
    : config_(std::move(config)),
      rng_(rng),
      power_on_(power_on),
      physics_period_(period_of(config_.physics_rate_Hz)),
      physics_dt_s_(to_s(physics_period_)),
      physics_time_(power_on) {
  assert(!config_.wheels.empty() && config_.wheels.size() <= protocol::kMaxWheels);
  assert(config_.physics_rate_Hz > 0.0);
  assert(config_.tach_delay.count() >= 0);
  wheels_.reserve(config_.wheels.size());
  for (const auto& params : config_.wheels) {
    Wheel wheel;
    wheel.params = params;
    wheels_.push_back(wheel);
  }
  const auto delay_steps = static_cast<std::size_t>(config_.tach_delay / physics_period_);
  history_.assign(delay_steps + 2, std::array<double, protocol::kMaxWheels>{});
  status_period_ = period_of(config_.status_rate_Hz);
  report_period_ = period_of(config_.report_rate_Hz);
}

std::optional<TimePoint> WheelBoardEmulator::fault_origin() const noexcept {
  if (config_.fault_clock == FaultClock::Start) return power_on_;
  return session_start_;
}

std::optional<double> WheelBoardEmulator::fault_time_s(TimePoint t) const noexcept {
  const auto origin = fault_origin();
  if (!origin) return std::nullopt;
  return to_s(t - *origin);
}

bool WheelBoardEmulator::silent_at(TimePoint t) const noexcept {
  const auto t_s = fault_time_s(t);
  if (!t_s) return false;
  return std::any_of(config_.faults.begin(), config_.faults.end(), [&](const FaultSpec& f) {
    return f.target == FaultTarget::Board && f.kind == FaultKind::Silent && f.active_at(*t_s);
  });
}

void WheelBoardEmulator::update_faults(TimePoint t) {
  const auto t_s = fault_time_s(t);
  for (std::size_t i = 0; i < wheels_.size(); ++i) {
    Wheel& wheel = wheels_[i];
    wheel.failure = sim::WheelFailure::Healthy;
    wheel.scale = 1.0;
    wheel.bias_V = 0.0;
    bool stuck = false;
    if (t_s) {
      for (const FaultSpec& f : config_.faults) {
        if (f.target != FaultTarget::Wheel || f.channel != static_cast<int>(i + 1) ||
            !f.active_at(*t_s)) {
          continue;
        }
        switch (f.kind) {
          case FaultKind::Bias:
            wheel.bias_V += f.value;
            break;
          case FaultKind::Scale:
            wheel.scale *= f.value;
            break;
          case FaultKind::Fail:  // open windings; a short wins over an open circuit
            if (wheel.failure == sim::WheelFailure::Healthy) {
              wheel.failure = sim::WheelFailure::Coasting;
            }
            break;
          case FaultKind::Short:
            wheel.failure = sim::WheelFailure::Shorted;
            break;
          case FaultKind::Stuck:
            stuck = true;
            break;
          default:
            break;
        }
      }
    }
    if (stuck && !wheel.stuck_V) wheel.stuck_V = wheel.applied_V;  // holds what it had
    if (!stuck) wheel.stuck_V.reset();
  }
}

double WheelBoardEmulator::voltage_of(const Wheel& wheel) const noexcept {
  if (wheel.stuck_V) return *wheel.stuck_V;     // a stuck driver ignores the firmware
  if (!armed_ || watchdog_active_) return 0.0;  // disarmed or watchdog: 0 V
  return wheel.command_V + wheel.bias_V;        // wheelN:bias adds to the command
}

void WheelBoardEmulator::check_watchdog(TimePoint t) noexcept {
  if (armed_ && !watchdog_active_ && watchdog_deadline_ && t >= *watchdog_deadline_) {
    watchdog_active_ = true;
    watchdog_deadline_.reset();
    ++stats_.watchdog_trips;
  }
}

void WheelBoardEmulator::step_physics() {
  const TimePoint t0 = physics_time_;
  check_watchdog(t0);
  update_faults(t0);
  auto& sample = history_[(physics_steps_ + 1) % history_.size()];
  for (std::size_t i = 0; i < wheels_.size(); ++i) {
    Wheel& wheel = wheels_[i];
    wheel.applied_V = voltage_of(wheel);
    sim::WheelMotorParams params = wheel.params;
    params.torque_constant_Nm_A *= wheel.scale;  // wheelN:scale: G times the motor torque
    wheel.speed_rad_s = sim::wheel_bench_step(params, wheel.failure, wheel.speed_rad_s,
                                              wheel.applied_V, physics_dt_s_);
    sample[i] = wheel.speed_rad_s;
  }
  physics_time_ = t0 + physics_period_;
  ++physics_steps_;
}

bool WheelBoardEmulator::quiescent() const noexcept {
  // Nothing can move before the next frame: 0 V is held by the board (disarmed or watchdog) and
  // every wheel is at rest, so any fault edge in between (bias, scale, fail, short, stuck at
  // 0 V) leaves every wheel at exactly 0 (the stiction rule of sim::wheel_bench_step).
  if (armed_ && !watchdog_active_) return false;
  return std::all_of(wheels_.begin(), wheels_.end(), [](const Wheel& w) {
    return w.speed_rad_s == 0.0 && (!w.stuck_V || *w.stuck_V == 0.0);
  });
}

void WheelBoardEmulator::advance_to(TimePoint now) {
  if (quiescent() && now > physics_time_) {  // skip idle time in one jump, same result
    const std::int64_t steps = (now - physics_time_) / physics_period_;
    const auto fill = std::min<std::int64_t>(steps, static_cast<std::int64_t>(history_.size()));
    for (std::int64_t k = 1; k <= fill; ++k) {
      history_[(physics_steps_ + static_cast<std::uint64_t>(k)) % history_.size()] = {};
    }
    physics_time_ += steps * physics_period_;
    physics_steps_ += static_cast<std::uint64_t>(steps);
    for (auto& wheel : wheels_) wheel.applied_V = voltage_of(wheel);
  }
  while (physics_time_ + physics_period_ <= now) step_physics();
  check_watchdog(now);
  update_faults(now);
}

std::uint8_t WheelBoardEmulator::wheel_status(const Wheel& wheel) const noexcept {
  std::uint8_t status = 0;
  const bool zeroed = !wheel.stuck_V && (!armed_ || watchdog_active_);
  if (zeroed) status |= protocol::wheel_flag::kWatchdogZeroed;
  if (wheel.failure == sim::WheelFailure::Healthy &&
      std::abs(voltage_of(wheel)) > wheel.params.voltage_limit_V) {
    status |= protocol::wheel_flag::kVoltageLimited;
  }
  if (std::abs(wheel.speed_rad_s) >= wheel.params.speed_limit_rad_s) {
    status |= protocol::wheel_flag::kSpeedLimited;
  }
  if (wheel.failure != sim::WheelFailure::Healthy) status |= protocol::wheel_flag::kFailed;
  return status;
}

std::uint8_t WheelBoardEmulator::board_flags() const noexcept {
  std::uint8_t flags = 0;
  if (armed_) flags |= protocol::board_flag::kArmed;
  if (armed_ && watchdog_active_) flags |= protocol::board_flag::kWatchdogActive;
  if (std::any_of(wheels_.begin(), wheels_.end(),
                  [](const Wheel& w) { return w.failure != sim::WheelFailure::Healthy; })) {
    flags |= protocol::board_flag::kFault;
  }
  return flags;
}

float WheelBoardEmulator::tach_reading(std::size_t wheel, TimePoint now) {
  // The sample taken tach_delay before `now`: the last physics step at or before that instant.
  const auto since_power_on = (now - config_.tach_delay) - power_on_;
  std::int64_t step = since_power_on.count() < 0 ? 0 : since_power_on / physics_period_;
  const auto newest = static_cast<std::int64_t>(physics_steps_);
  const auto oldest =
      std::max<std::int64_t>(0, newest - static_cast<std::int64_t>(history_.size()) + 1);
  step = std::clamp(step, oldest, newest);
  double measured = history_[static_cast<std::size_t>(step) % history_.size()][wheel];
  if (config_.tach_noise_rad_s > 0.0) {
    measured += std::normal_distribution<double>(0.0, config_.tach_noise_rad_s)(rng_);
  }
  if (config_.tach_quantum_rad_s > 0.0) {
    measured = config_.tach_quantum_rad_s * std::round(measured / config_.tach_quantum_rad_s);
  }
  return static_cast<float>(measured);
}

void WheelBoardEmulator::send(protocol::Message message, TimePoint now,
                              std::vector<protocol::Frame>& out) {
  if (silent_at(now)) {
    ++stats_.frames_suppressed;
    return;
  }
  out.push_back(protocol::Frame{
      .board_id = config_.board_id, .seq = tx_seq_++, .message = std::move(message)});
  ++stats_.frames_tx;
}

void WheelBoardEmulator::send_wheel_speed(TimePoint now, std::vector<protocol::Frame>& out) {
  protocol::WheelSpeed report;
  report.ack_seq = ack_seq_;
  report.wheel_count = static_cast<std::uint8_t>(wheels_.size());
  for (std::size_t i = 0; i < wheels_.size(); ++i) {
    report.speed_rad_s[i] = tach_reading(i, now);
    report.status[i] = wheel_status(wheels_[i]);
  }
  send(report, now, out);
  if (report_period_.count() > 0) next_report_ = now + report_period_;
}

void WheelBoardEmulator::send_board_status(TimePoint now, std::vector<protocol::Frame>& out) {
  protocol::BoardStatus status;
  status.flags = board_flags();
  status.watchdog_trips = saturate_u16(stats_.watchdog_trips);
  status.crc_errors = saturate_u16(stats_.decoder.crc_errors);
  status.frames_rx = static_cast<std::uint32_t>(stats_.frames_rx);
  send(status, now, out);
  if (status_period_.count() > 0) next_status_ = now + status_period_;
}

void WheelBoardEmulator::receive(std::span<const std::byte> bytes, TimePoint now,
                                 std::vector<protocol::Frame>& out) {
  protocol::Frame frame;
  for (const std::byte b : bytes) {
    if (decoder_.push(b, frame) == protocol::DecodeStatus::Frame) {
      stats_.decoder = decoder_.stats();
      on_frame(frame, now, out);
    }
  }
  stats_.decoder = decoder_.stats();
}

void WheelBoardEmulator::on_frame(const protocol::Frame& frame, TimePoint now,
                                  std::vector<protocol::Frame>& out) {
  advance_to(now);
  const bool hello_to_any = std::holds_alternative<protocol::Hello>(frame.message) &&
                            frame.board_id == protocol::kHostBoardId;  // "who is there?"
  if (frame.board_id != config_.board_id && frame.board_id != protocol::kBroadcastBoardId &&
      !hello_to_any) {
    ++stats_.frames_ignored;
    return;
  }
  ++stats_.frames_rx;
  if (!talking_) {
    talking_ = true;
    if (status_period_.count() > 0) next_status_ = now + status_period_;
    if (report_period_.count() > 0) next_report_ = now + report_period_;
  }
  std::visit(
      [&](const auto& message) {
        using T = std::decay_t<decltype(message)>;
        if constexpr (std::is_same_v<T, protocol::Hello>) {
          send(protocol::Hello{.board_kind = protocol::BoardKind::WheelBoard,
                               .channel_count = static_cast<std::uint8_t>(wheels_.size()),
                               .firmware_version = config_.firmware_version},
               now, out);
        } else if constexpr (std::is_same_v<T, protocol::Heartbeat>) {
          const auto uptime_ms =
              std::chrono::duration_cast<std::chrono::milliseconds>(now - power_on_);
          send(protocol::Heartbeat{.uptime_ms = static_cast<std::uint32_t>(uptime_ms.count())}, now,
               out);
        } else if constexpr (std::is_same_v<T, protocol::Arm>) {
          armed_ = message.armed;
          for (auto& wheel : wheels_) wheel.command_V = 0.0;  // no stale command on re-arm
          watchdog_active_ = false;
          watchdog_deadline_.reset();
          if (armed_) watchdog_deadline_ = now + config_.watchdog_timeout;  // Arm feeds it
          update_faults(now);
          send_board_status(now, out);  // the host sees the armed flag at once
        } else if constexpr (std::is_same_v<T, protocol::WheelVoltage>) {
          on_wheel_voltage(frame, message, now, out);
        }
        // Board-to-host and valve messages are not for a wheel board: received, no action.
      },
      frame.message);
}

void WheelBoardEmulator::on_wheel_voltage(const protocol::Frame& frame,
                                          const protocol::WheelVoltage& command, TimePoint now,
                                          std::vector<protocol::Frame>& out) {
  if (command.wheel_count != wheels_.size()) {
    ++stats_.commands_refused;
    return;
  }
  for (std::size_t i = 0; i < wheels_.size(); ++i) {
    if (!std::isfinite(command.voltage_V[i])) {  // the decoder refuses these already
      ++stats_.commands_refused;
      return;
    }
  }
  if (!session_start_) session_start_ = now;
  ack_seq_ = frame.seq;
  if (armed_) {
    for (std::size_t i = 0; i < wheels_.size(); ++i) {
      wheels_[i].command_V = static_cast<double>(command.voltage_V[i]);
    }
    watchdog_active_ = false;
    watchdog_deadline_ = now + config_.watchdog_timeout;
    ++stats_.commands_applied;
  } else {
    for (auto& wheel : wheels_) wheel.command_V = 0.0;
    ++stats_.commands_disarmed;
  }
  update_faults(now);
  send_wheel_speed(now, out);
}

void WheelBoardEmulator::tick(TimePoint now, std::vector<protocol::Frame>& out) {
  advance_to(now);
  if (!talking_) return;
  if (next_status_ && now >= *next_status_) send_board_status(now, out);
  if (next_report_ && now >= *next_report_) send_wheel_speed(now, out);
}

std::optional<TimePoint> WheelBoardEmulator::next_deadline() const noexcept {
  std::optional<TimePoint> next;
  const auto consider = [&next](const std::optional<TimePoint>& t) {
    if (t && (!next || *t < *next)) next = t;
  };
  if (armed_ && !watchdog_active_) consider(watchdog_deadline_);
  if (talking_) {
    consider(next_status_);
    consider(next_report_);
  }
  return next;
}

void WheelBoardEmulator::host_lost(TimePoint now) {
  advance_to(now);
  armed_ = false;
  watchdog_active_ = false;
  watchdog_deadline_.reset();
  for (auto& wheel : wheels_) wheel.command_V = 0.0;
  talking_ = false;
  next_status_.reset();
  next_report_.reset();
  session_start_.reset();
  update_faults(now);
}

WheelBoardWheel WheelBoardEmulator::wheel(std::size_t index) const {
  assert(index < wheels_.size());
  const Wheel& w = wheels_[index];
  return WheelBoardWheel{
      .speed_rad_s = w.speed_rad_s, .voltage_cmd_V = voltage_of(w), .status = wheel_status(w)};
}

WheelBoardConfig wheel_board_config(int wheel_count, sim::ModelProfile profile,
                                    const EmulatorOptions& options, std::vector<FaultSpec> faults) {
  const auto from_ms = [](double ms) {
    return std::chrono::nanoseconds{static_cast<std::int64_t>(std::llround(ms * 1e6))};
  };
  WheelBoardConfig c;
  c.wheels.clear();
  for (int i = 1; i <= wheel_count; ++i) c.wheels.push_back(sim::wheel_motor_params(i, profile));
  c.watchdog_timeout = from_ms(options.watchdog_ms);
  c.tach_quantum_rad_s = options.tach_quantum_rad_s;
  c.tach_noise_rad_s = options.tach_noise_rad_s;
  c.tach_delay = from_ms(options.tach_delay_ms);
  c.faults = std::move(faults);
  return c;
}

}  // namespace hilstation::daemon
