#include "daemon/emulator/wheel_board_emulator.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <utility>
#include <variant>

namespace hilstation::daemon {

WheelBoardEmulator::WheelBoardEmulator(WheelBoardConfig config, std::mt19937_64& rng,
                                       timing::TimePoint power_on)
    : BoardCore(core_config_of(config), power_on),
      config_(std::move(config)),
      rng_(rng),
      physics_period_(period_of(config_.physics_rate_Hz)),
      physics_dt_s_(timing::to_s(physics_period_)),
      physics_time_(power_on),
      has_wheel_faults_(std::any_of(config_.faults.begin(), config_.faults.end(),
                                    [](const FaultSpec& f) { return f.target == FaultTarget::Wheel; })) {
  assert(!config_.wheels.empty() && config_.wheels.size() <= protocol::kMaxWheels);
  assert(config_.physics_rate_Hz > 0.0);
  assert(config_.tach_delay.count() >= 0);
  wheels_.reserve(config_.wheels.size());
  for (const auto& params : config_.wheels) {
    wheels_.emplace_back(params, physics_dt_s_);
  }
  const auto delay_steps = static_cast<std::size_t>(config_.tach_delay / physics_period_);
  history_.assign(delay_steps + 2, std::array<double, protocol::kMaxWheels>{});
}

void WheelBoardEmulator::update_faults(timing::TimePoint t) {
  // Every physics step comes here; without a wheel fault there is no window to look up.
  const auto t_s = has_wheel_faults_ ? fault_time_s(t) : std::nullopt;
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
  if (wheel.stuck_V) return *wheel.stuck_V;  // a stuck driver ignores the firmware
  if (!following_commands()) return 0.0;     // disarmed or watchdog: 0 V
  return wheel.command_V + wheel.bias_V;     // wheelN:bias adds to the command
}

void WheelBoardEmulator::step_physics(timing::TimePoint now) {
  const timing::TimePoint t0 = physics_time_;
  check_watchdog(t0);
  update_faults(t0);
  // The steps from here see the same voltages, failures and scales until the next watchdog or
  // fault event: as the bench wheel is solved exactly, they are one step of their total length
  // (the speeds of one step at a time, to rounding). It ends one step short of the event (for
  // the rounding of the fault times) and leaves the samples a delayed tachometer can read, the
  // last history_.size() - 1 steps before `now`, to single steps.
  const auto delayed = config_.tach_delay.count() == 0 ? 0 : static_cast<std::int64_t>(history_.size() - 1);
  std::int64_t steps = (now - t0) / physics_period_ - delayed;
  if (const auto change = next_input_change()) {
    steps = std::min(steps, (*change - t0) / physics_period_ - 1);
  }
  steps = std::max<std::int64_t>(steps, 1);
  const double t_s = physics_dt_s_ * static_cast<double>(steps);
  auto& sample = history_[(physics_steps_ + static_cast<std::uint64_t>(steps)) % history_.size()];
  for (std::size_t i = 0; i < wheels_.size(); ++i) {
    Wheel& wheel = wheels_[i];
    wheel.applied_V = voltage_of(wheel);
    if (wheel.scale != wheel.bench_scale) {  // a scale fault's edge
      sim::WheelMotorParams params = wheel.params;
      params.torque_constant_Nm_A *= wheel.scale;  // wheelN:scale: G times the motor torque
      wheel.bench = sim::WheelBenchStep(params, physics_dt_s_);
      wheel.bench_scale = wheel.scale;
    }
    wheel.speed_rad_s = steps == 1 ? wheel.bench(wheel.failure, wheel.speed_rad_s, wheel.applied_V)
                                   : wheel.bench.after(wheel.failure, wheel.speed_rad_s, wheel.applied_V, t_s);
    sample[i] = wheel.speed_rad_s;
  }
  physics_time_ = t0 + steps * physics_period_;
  physics_steps_ += static_cast<std::uint64_t>(steps);
}

std::optional<timing::TimePoint> WheelBoardEmulator::next_input_change() const noexcept {
  std::optional<timing::TimePoint> next = next_deadline();  // the watchdog (and the reports)
  const auto origin = fault_origin();
  if (!has_wheel_faults_ || !origin) return next;
  const auto consider = [&](double t_s) {
    const timing::TimePoint t = *origin + timing::from_s(t_s);
    if (t > physics_time_ && (!next || t < *next)) next = t;
  };
  for (const FaultSpec& f : config_.faults) {
    if (f.target != FaultTarget::Wheel) continue;
    consider(f.start_s);
    if (f.end_s) consider(*f.end_s);
  }
  return next;
}

bool WheelBoardEmulator::quiescent() const noexcept {
  // Nothing can move before the next frame: 0 V is held by the board (disarmed or watchdog) and
  // every wheel is at rest, so any fault edge in between (bias, scale, fail, short, stuck at
  // 0 V) leaves every wheel at exactly 0 (the stiction rule of sim::WheelBenchStep).
  if (following_commands()) return false;
  return std::all_of(wheels_.begin(), wheels_.end(), [](const Wheel& w) {
    return w.speed_rad_s == 0.0 && (!w.stuck_V || *w.stuck_V == 0.0);
  });
}

void WheelBoardEmulator::advance_to(timing::TimePoint now) {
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
  while (physics_time_ + physics_period_ <= now) step_physics(now);
  check_watchdog(now);
  update_faults(now);
}

std::uint8_t WheelBoardEmulator::wheel_status(const Wheel& wheel) const noexcept {
  std::uint8_t status = 0;
  const bool zeroed = !wheel.stuck_V && !following_commands();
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

bool WheelBoardEmulator::fault_present() const noexcept {
  return std::any_of(wheels_.begin(), wheels_.end(),
                     [](const Wheel& w) { return w.failure != sim::WheelFailure::Healthy; });
}

float WheelBoardEmulator::tach_reading(std::size_t wheel, timing::TimePoint now) {
  // The sample taken tach_delay before `now`: the last physics step at or before that instant.
  const auto since_power_on = (now - config_.tach_delay) - power_on();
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

void WheelBoardEmulator::send_report(timing::TimePoint now, std::vector<protocol::Frame>& out) {
  protocol::WheelSpeed report;
  report.ack_seq = ack_seq();
  report.wheel_count = static_cast<std::uint8_t>(wheels_.size());
  for (std::size_t i = 0; i < wheels_.size(); ++i) {
    report.speed_rad_s[i] = tach_reading(i, now);
    report.status[i] = wheel_status(wheels_[i]);
  }
  send_report_message(report, now, out);
}

protocol::Hello WheelBoardEmulator::hello() const noexcept {
  return protocol::Hello{.board_kind = protocol::BoardKind::WheelBoard,
                         .channel_count = static_cast<std::uint8_t>(wheels_.size()),
                         .firmware_version = config_.firmware_version};
}

void WheelBoardEmulator::forget_command(timing::TimePoint now) {
  for (auto& wheel : wheels_) wheel.command_V = 0.0;
  update_faults(now);
}

// Board-to-host and valve messages are not for a wheel board: received, no action.
void WheelBoardEmulator::on_board_message(const protocol::Frame& frame, timing::TimePoint now,
                                          std::vector<protocol::Frame>& out) {
  if (const auto* command = std::get_if<protocol::WheelVoltage>(&frame.message)) {
    on_wheel_voltage(frame, *command, now, out);
  }
}

void WheelBoardEmulator::on_wheel_voltage(const protocol::Frame& frame,
                                          const protocol::WheelVoltage& command, timing::TimePoint now,
                                          std::vector<protocol::Frame>& out) {
  if (command.wheel_count != wheels_.size()) {
    count_refused();
    return;
  }
  for (std::size_t i = 0; i < wheels_.size(); ++i) {
    if (!std::isfinite(command.voltage_V[i])) {  // the decoder refuses these already
      count_refused();
      return;
    }
  }
  if (accept_command(frame, now)) {
    for (std::size_t i = 0; i < wheels_.size(); ++i) {
      wheels_[i].command_V = static_cast<double>(command.voltage_V[i]);
    }
  } else {
    for (auto& wheel : wheels_) wheel.command_V = 0.0;
  }
  update_faults(now);
  send_report(now, out);
}

WheelBoardWheel WheelBoardEmulator::wheel(std::size_t index) const {
  assert(index < wheels_.size());
  const Wheel& w = wheels_[index];
  return WheelBoardWheel{
      .speed_rad_s = w.speed_rad_s, .voltage_cmd_V = voltage_of(w), .status = wheel_status(w)};
}

std::vector<sim::WheelMotorParams> bench_wheels(int wheel_count, sim::ModelProfile profile,
                                                double motor_constant_scale) {
  std::vector<sim::WheelMotorParams> wheels;
  for (int i = 1; i <= wheel_count; ++i) {
    sim::WheelMotorParams wheel = sim::wheel_motor_params(i, profile);
    wheel.torque_constant_Nm_A *= motor_constant_scale;
    wheel.back_emf_constant_V_s_rad *= motor_constant_scale;
    wheels.push_back(wheel);
  }
  return wheels;
}

WheelBoardConfig wheel_board_config(int wheel_count, sim::ModelProfile profile,
                                    const EmulatorOptions& options, std::vector<FaultSpec> faults) {
  WheelBoardConfig c;
  c.wheels = bench_wheels(wheel_count, profile, options.motor_constant_scale);
  c.watchdog_timeout = timing::from_ms(options.watchdog_ms);
  c.tach_quantum_rad_s = options.tach_quantum_rad_s;
  c.tach_noise_rad_s = options.tach_noise_rad_s;
  c.tach_delay = timing::from_ms(options.tach_delay_ms);
  c.faults = std::move(faults);
  return c;
}

}  // namespace hilstation::daemon
