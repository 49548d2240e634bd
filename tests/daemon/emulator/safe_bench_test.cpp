// Tests for daemon/emulator/safe_bench.hpp: the valve board and the SAFE platform in lock-step. Analytic
// cases (constant tilt force, tether spring), Delta v = F T / m through the board's valve
// delays, gas and momentum accounting (Tsiolkovsky), determinism, and state_at().
#include "daemon/emulator/safe_bench.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <vector>

namespace hilstation::daemon {
namespace {

using namespace std::chrono_literals;
using protocol::Frame;

constexpr timing::TimePoint kT0{std::chrono::seconds(50)};

// No tether, no tilt, no spin, no noise: a platform that only the valves move.
SafeBenchConfig quiet_config() {
  SafeBenchConfig c;
  c.spin_rate_rad_s = 0.0;
  c.tether_noise_rate_Hz = 0.0;
  return c;
}

class BenchDriver {
 public:
  explicit BenchDriver(SafeBenchConfig config) : bench(std::move(config), kT0) {}
  void send(std::chrono::nanoseconds t, protocol::Message message) {
    bench.on_frame(Frame{.board_id = 2, .seq = seq++, .message = std::move(message)}, kT0 + t,
                   out);
  }
  // Hello and arm at `t`, then `mask` every 100 ms over [t, t + duration), then all closed.
  void fire(std::chrono::nanoseconds t, std::uint8_t mask, std::chrono::nanoseconds duration) {
    send(t, protocol::Hello{});
    send(t, protocol::Arm{.armed = true});
    for (auto k = t; k < t + duration; k += 100ms) send(k, protocol::ValveCommand{.open_mask = mask});
    send(t + duration, protocol::ValveCommand{.open_mask = 0});
  }
  SafeBench bench;
  std::uint16_t seq = 0;
  std::vector<Frame> out;
};

TEST(SafeBench, AtRestWithoutCommandsOnlyTheTableTiltMovesItAtGSinTilt) {
  SafeBenchConfig c = quiet_config();
  c.platform.table_tilt_rad = 1e-4;
  c.platform.tilt_azimuth_rad = 0.7;
  c.spin_rate_rad_s = 0.0033;
  SafeBench bench(c, kT0);
  bench.advance_to(kT0 + 3s);
  const double a = c.platform.gravity_m_s2 * std::sin(c.platform.table_tilt_rad);
  const Eigen::Vector2d downhill(std::cos(0.7), std::sin(0.7));
  const Eigen::Vector2d expected = c.start_I_m + 0.5 * a * 9.0 * downhill;  // RK4: exact
  EXPECT_LT((bench.state().position_I_m - expected).norm(), 1e-12);
  EXPECT_LT((bench.state().velocity_I_m_s - 3.0 * a * downhill).norm(), 1e-12);
  EXPECT_NEAR(bench.state().theta_rad, 3.0 * 0.0033, 1e-12);
  EXPECT_EQ(bench.gas_used_kg(), 0.0);
}

TEST(SafeBench, TetherSpringAloneOscillatesAboutTheAnchorAndKeepsItsEnergy) {
  SafeBenchConfig c = quiet_config();
  c.platform.tether.stiffness_N_m = 0.5;
  SafeBench bench(c, kT0);
  const double m = bench.model().mass_kg(bench.state());
  const double omega = std::sqrt(0.5 / m);
  const auto energy_J = [&](const sim::SafeState& x) {
    return 0.5 * m * x.velocity_I_m_s.squaredNorm() + 0.25 * x.position_I_m.squaredNorm();
  };
  const double e0 = energy_J(bench.state());
  bench.advance_to(kT0 + 4s);
  const Eigen::Vector2d expected = c.start_I_m * std::cos(omega * 4.0);
  EXPECT_LT((bench.state().position_I_m - expected).norm(), 1e-9);
  EXPECT_NEAR(energy_J(bench.state()), e0, 1e-12 * e0);
}

TEST(SafeBench, CommandedPairGivesDeltaVOfFTOverMWithinTheValveDelays) {
  BenchDriver d(quiet_config());
  const auto T = 1500ms;
  const auto left = static_cast<std::uint8_t>(sim::side_valves(sim::SafeSide::L).to_ulong());
  d.fire(200ms, left, T);
  d.bench.advance_to(kT0 + 3s);
  const sim::SafePlatformModel& model = d.bench.model();
  const double F = model.thrust_per_valve_N(d.bench.state().gas_mass_kg);
  const double m0 = model.mass_kg(model.initial_state({0, 0}, 0));
  const auto open_s = d.bench.valve_open_time_s();
  // The opening and closing delays are equal, so the valves are open for T within one step.
  EXPECT_NEAR(open_s[sim::index(sim::SafeThruster::Lt)], 1.5, 1.001e-3);
  EXPECT_EQ(open_s[sim::index(sim::SafeThruster::Lt)], open_s[sim::index(sim::SafeThruster::Lb)]);
  for (std::size_t i = 2; i < open_s.size(); ++i) EXPECT_EQ(open_s[i], 0.0) << i;
  const Eigen::Vector2d v = d.bench.state().velocity_I_m_s;
  EXPECT_NEAR(v.x(), 2.0 * F * 1.5 / m0, 2.0 * F * 1.1e-3 / m0);  // Delta v = F T / m
  EXPECT_EQ(v.y(), 0.0);
  EXPECT_EQ(d.bench.state().theta_rate_rad_s, 0.0);  // a side pair gives no torque
  // Gas and momentum accounting: m_dot = F / v_e for each open valve, and the platform's
  // Delta v is the rocket equation's v_e ln(m0 / m1) (the exhaust carries the rest).
  const double ve = model.params().exhaust_velocity_m_s;
  EXPECT_NEAR(d.bench.gas_used_kg(), 2.0 * F / ve * open_s[0], 1e-12);
  const double m1 = m0 - d.bench.gas_used_kg();
  EXPECT_NEAR(v.x(), ve * std::log(m0 / m1), 1e-9);
}

TEST(SafeBench, ValvesClosedByTheWatchdogStopTheThrustAndThePlatformCoasts) {
  BenchDriver d(quiet_config());
  d.send(0ms, protocol::Hello{});
  d.send(0ms, protocol::Arm{.armed = true});
  d.send(100ms, protocol::ValveCommand{.open_mask = 0x30});  // B pair, then the host goes quiet
  d.bench.advance_to(kT0 + 1s);
  EXPECT_TRUE(d.bench.board().watchdog_active());
  // Coil on at 101 ms, watchdog at the 350 ms step, closed 10 ms later: open 111..359 ms.
  EXPECT_NEAR(d.bench.valve_open_time_s()[sim::index(sim::SafeThruster::Bl)], 0.249, 1e-9);
  const sim::SafeState coasting = d.bench.state();
  EXPECT_GT(coasting.velocity_I_m_s.y(), 0.0);  // B pushes +y
  d.bench.advance_to(kT0 + 5s);
  const sim::SafeState later = d.bench.state();
  EXPECT_EQ(later.velocity_I_m_s, coasting.velocity_I_m_s);
  EXPECT_NEAR((later.position_I_m - coasting.position_I_m).y(), 4.0 * coasting.velocity_I_m_s.y(),
              1e-12);
}

SafeBenchConfig noisy_config(std::uint64_t seed) {
  SafeBenchConfig c;
  c.platform.tether.noise_std_N = 0.01;
  c.platform.tether.stiffness_N_m = 0.05;
  c.seed = seed;
  return c;
}

sim::SafeState run_noisy(std::uint64_t seed) {
  BenchDriver d(noisy_config(seed));
  d.fire(300ms, 0x03, 700ms);
  d.bench.advance_to(kT0 + 2s);
  return d.bench.state();
}

TEST(SafeBench, SameSeedSameRunAnotherSeedAnotherRun) {
  const sim::SafeState a = run_noisy(7);
  const sim::SafeState b = run_noisy(7);
  EXPECT_EQ(a.position_I_m, b.position_I_m);
  EXPECT_EQ(a.velocity_I_m_s, b.velocity_I_m_s);
  EXPECT_NE(run_noisy(8).position_I_m, a.position_I_m);
}

TEST(SafeBench, TetherNoiseIsHeldBetweenDrawsAtItsRate) {
  SafeBench bench(noisy_config(3), kT0);
  bench.advance_to(kT0 + 50ms);
  const Eigen::Vector2d first = bench.tether_noise_I_N();
  EXPECT_NE(first, Eigen::Vector2d::Zero());
  bench.advance_to(kT0 + 100ms);  // the step at 100 ms is not taken yet
  EXPECT_EQ(bench.tether_noise_I_N(), first);
  bench.advance_to(kT0 + 101ms);
  EXPECT_NE(bench.tether_noise_I_N(), first);
}

TEST(SafeBench, StateAtInterpolatesBetweenStepsWithinTheHistoryOnly) {
  SafeBenchConfig c = quiet_config();
  c.platform.table_tilt_rad = 2e-4;  // constant acceleration: velocity is linear in time
  SafeBench bench(c, kT0);
  bench.advance_to(kT0 + 3s + 400us);
  const timing::TimePoint now = bench.board().physics_time();
  ASSERT_EQ(now, kT0 + 3s);
  const double a = c.platform.gravity_m_s2 * std::sin(c.platform.table_tilt_rad);
  const auto at = bench.state_at(now - 1500ms - 250us);
  ASSERT_TRUE(at.has_value());
  EXPECT_NEAR(at->velocity_I_m_s.x(), a * (1.5 - 250e-6), 1e-12);
  EXPECT_EQ(bench.state_at(now)->position_I_m, bench.state().position_I_m);
  EXPECT_TRUE(bench.state_at(now - SafeBench::kHistory).has_value());
  EXPECT_FALSE(bench.state_at(now + 1ns).has_value());   // not simulated yet
  EXPECT_FALSE(bench.state_at(now - 2500ms).has_value());  // older than the ring
  EXPECT_FALSE(bench.state_at(kT0 - 1ms).has_value());
}

}  // namespace
}  // namespace hilstation::daemon
