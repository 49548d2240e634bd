#pragma once
// The SAFE world (thesis §3.3) that the emulator process (`hilstation emulate safe`) and the
// offline SAFE session both run: the valve board (daemon/emulator/valve_board_emulator.hpp), the
// platform on the table (sim::SafePlatformModel, Eqs. 3.57-3.63 in the table frame) and the
// tether noise, stepped together in lock-step at the board's physics rate, lazily up to `now`.
//
// Each physics step [t, t + period) integrates the platform (one RK4 step) with the valves the
// board holds open over that step and the tether noise sample held since its last draw, then
// steps the board. The noise is redrawn every 1/tether_noise_rate_Hz from an engine seeded with
// `seed`, so a run follows from its seed and the host's frame timing.
//
// Every call that takes `now` first advances the platform and the board to `now`, so frames
// reach a board whose valves have acted on the platform up to that instant. A ring of the
// states after each step (at least 2 s) serves state_at() for a camera with latency.
// Not thread-safe (callers lock).

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <random>
#include <span>
#include <vector>

#include "daemon/emulator/valve_board_emulator.hpp"
#include "protocol/messages.hpp"
#include "sim/safe/safe_platform.hpp"
#include "timing/clock.hpp"

namespace hilstation::daemon {

struct SafeBenchConfig {
  ValveBoardConfig board;
  sim::SafePlatformParams platform;  // must pass sim::check_params (asserted)
  Eigen::Vector2d start_I_m{0.06, -0.08};  // §3.3.3: both tests start at (0.06, -0.08) m
  double start_theta_rad = 0.0;
  double spin_rate_rad_s = 0.0033;  // §3.3.3 design spin rate
  double tether_noise_rate_Hz = 10.0;  // 0: the noise force stays zero
  std::uint64_t seed = 1;
};

class SafeBench {
 public:
  // The ring of past states covers at least this long.
  static constexpr std::chrono::seconds kHistory{2};

  SafeBench(SafeBenchConfig config, timing::TimePoint power_on);

  // Forwarded to the board after advancing the platform to `now`.
  void receive(std::span<const std::byte> bytes, timing::TimePoint now, std::vector<protocol::Frame>& out);
  void receive_whole(const protocol::Frame& frame, timing::TimePoint now, std::vector<protocol::Frame>& out);
  void on_frame(const protocol::Frame& frame, timing::TimePoint now, std::vector<protocol::Frame>& out);
  void tick(timing::TimePoint now, std::vector<protocol::Frame>& out);
  void host_lost(timing::TimePoint now);
  [[nodiscard]] std::optional<timing::TimePoint> next_deadline() const noexcept {
    return board_.next_deadline();
  }
  // Time zero of the board's fault clock (the radio's and the camera's faults count from it).
  [[nodiscard]] std::optional<timing::TimePoint> fault_origin() const noexcept {
    return board_.fault_origin();
  }

  // Platform and board to `now`, in whole physics steps.
  void advance_to(timing::TimePoint now);

  // At physics_time() of the board.
  [[nodiscard]] sim::SafeState state() const noexcept { return state_; }
  // The state at t, linearly interpolated between the two steps around it; nullopt when t is
  // after physics_time() or older than the ring.
  [[nodiscard]] std::optional<sim::SafeState> state_at(timing::TimePoint t) const noexcept;

  [[nodiscard]] const ValveBoardEmulator& board() const noexcept { return board_; }
  [[nodiscard]] const sim::SafePlatformModel& model() const noexcept { return model_; }
  [[nodiscard]] double gas_used_kg() const noexcept;
  // Total time each valve was open, valve 1 (Lt) first.
  [[nodiscard]] std::array<double, sim::kSafeThrusterCount> valve_open_time_s() const noexcept {
    return open_time_s_;
  }
  // The tether noise force held over the current step.
  [[nodiscard]] Eigen::Vector2d tether_noise_I_N() const noexcept { return noise_I_N_; }

 private:
  void step();
  void record(const sim::SafeState& x) noexcept;

  SafeBenchConfig config_;
  timing::TimePoint power_on_;
  ValveBoardEmulator board_;
  sim::SafePlatformModel model_;
  std::mt19937_64 rng_;
  std::chrono::nanoseconds noise_period_;
  timing::TimePoint next_noise_;
  Eigen::Vector2d noise_I_N_ = Eigen::Vector2d::Zero();
  sim::SafeState state_;
  double initial_gas_kg_;
  std::array<double, sim::kSafeThrusterCount> open_time_s_{};

  // States after each step, ring-indexed by step number; history_steps_ were recorded.
  std::vector<sim::SafeState> history_;
  std::uint64_t history_steps_ = 0;
};

}  // namespace hilstation::daemon
