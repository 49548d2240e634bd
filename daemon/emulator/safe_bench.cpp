#include "daemon/emulator/safe_bench.hpp"

#include <utility>

namespace hilstation::daemon {
namespace {

sim::SafeState lerp(const sim::SafeState& a, const sim::SafeState& b, double w) noexcept {
  const auto mix = [w](const auto& x, const auto& y) { return x + w * (y - x); };
  return sim::SafeState{.position_I_m = mix(a.position_I_m, b.position_I_m),
                        .theta_rad = mix(a.theta_rad, b.theta_rad),
                        .velocity_I_m_s = mix(a.velocity_I_m_s, b.velocity_I_m_s),
                        .theta_rate_rad_s = mix(a.theta_rate_rad_s, b.theta_rate_rad_s),
                        .gas_mass_kg = mix(a.gas_mass_kg, b.gas_mass_kg)};
}

}  // namespace

SafeBench::SafeBench(SafeBenchConfig config, timing::TimePoint power_on)
    : config_(std::move(config)),
      power_on_(power_on),
      board_(config_.board, power_on),
      model_(config_.platform),
      rng_(config_.seed),
      noise_period_(period_of(config_.tether_noise_rate_Hz)),
      next_noise_(power_on),
      state_(model_.initial_state(config_.start_I_m, config_.start_theta_rad)),
      initial_gas_kg_(state_.gas_mass_kg) {
  state_.theta_rate_rad_s = config_.spin_rate_rad_s;
  const auto steps = static_cast<std::size_t>(
      std::chrono::nanoseconds{kHistory} / board_.physics_period());
  history_.resize(steps + 2);
  record(state_);
}

void SafeBench::record(const sim::SafeState& x) noexcept {
  history_[history_steps_ % history_.size()] = x;
  ++history_steps_;
}

void SafeBench::step() {
  const timing::TimePoint t = board_.physics_time();
  const std::chrono::nanoseconds period = board_.physics_period();
  if (noise_period_.count() > 0 && t >= next_noise_) {
    noise_I_N_ = sim::sample_tether_noise_I_N(config_.platform.tether, rng_);
    next_noise_ += noise_period_;
  }
  const sim::SafePlatformInput input{.valve_open = board_.valves_open(),
                                     .extra_force_I_N = noise_I_N_};
  const double dt_s = timing::to_s(period);
  state_ = model_.step(timing::to_s(t - power_on_), state_, input, dt_s);  // Eqs. 3.57-3.63
  for (std::size_t i = 0; i < open_time_s_.size(); ++i) {
    if (input.valve_open[i]) open_time_s_[i] += dt_s;
  }
  board_.advance_to(t + period);
  record(state_);
}

void SafeBench::advance_to(timing::TimePoint now) {
  while (board_.physics_time() + board_.physics_period() <= now) step();
  board_.advance_to(now);  // the watchdog and fault edges inside the current step
}

void SafeBench::receive(std::span<const std::byte> bytes, timing::TimePoint now,
                        std::vector<protocol::Frame>& out) {
  advance_to(now);
  board_.receive(bytes, now, out);
}

void SafeBench::receive_whole(const protocol::Frame& frame, timing::TimePoint now,
                              std::vector<protocol::Frame>& out) {
  advance_to(now);
  board_.receive_whole(frame, now, out);
}

void SafeBench::on_frame(const protocol::Frame& frame, timing::TimePoint now,
                         std::vector<protocol::Frame>& out) {
  advance_to(now);
  board_.on_frame(frame, now, out);
}

void SafeBench::tick(timing::TimePoint now, std::vector<protocol::Frame>& out) {
  advance_to(now);
  board_.tick(now, out);
}

void SafeBench::host_lost(timing::TimePoint now) {
  advance_to(now);
  board_.host_lost(now);
}

std::optional<sim::SafeState> SafeBench::state_at(timing::TimePoint t) const noexcept {
  if (t < power_on_) return std::nullopt;
  const std::chrono::nanoseconds period = board_.physics_period();
  const auto since = t - power_on_;
  const auto step = static_cast<std::uint64_t>(since / period);
  const auto rest = since - static_cast<std::int64_t>(step) * period;
  const std::uint64_t newest = history_steps_ - 1;
  const std::uint64_t kept = history_.size() - 1;  // the ring holds steps newest - kept..newest
  const std::uint64_t oldest = newest > kept ? newest - kept : 0;
  if (step < oldest || step > newest || (step == newest && rest.count() > 0)) return std::nullopt;
  const sim::SafeState& a = history_[step % history_.size()];
  if (rest.count() == 0) return a;
  const sim::SafeState& b = history_[(step + 1) % history_.size()];
  return lerp(a, b, static_cast<double>(rest.count()) / static_cast<double>(period.count()));
}

double SafeBench::gas_used_kg() const noexcept { return initial_gas_kg_ - state_.gas_mass_kg; }

}  // namespace hilstation::daemon
