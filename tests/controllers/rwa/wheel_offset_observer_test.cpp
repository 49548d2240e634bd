// Voltage-offset observer for the wheel boards (lab profile; not in the thesis).
#include "controllers/rwa/wheel_offset_observer.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <deque>
#include <numbers>
#include <random>

#include "sim/attitude/wheel_motor.hpp"

namespace hilstation::controllers {
namespace {

constexpr double kDt_s = 0.02;  // 50 Hz, the session's default rate
const sim::WheelMotorParams kMotor = sim::wheel_motor_params(1, sim::ModelProfile::Lab);

WheelOffsetObserver observer(double bandwidth_Hz = 5.0) {
  return WheelOffsetObserver::make(kMotor, {.bandwidth_Hz = bandwidth_Hz, .offset_limit_V = 0.5},
                                   kDt_s)
      .value();
}

// A bench wheel answering each command with the speed it measured when the command arrived
// (ack_seq = the command's seq, as the boards do); the answer reaches the observer
// extra_delay_samples periods later than the next cycle. A bias is added downstream of the
// observer from t = 0.1 s, and the observer's estimate subtracted from the command as the
// session does.
struct BiasRun {
  double final_offset_V = 0.0;
  double offset_at_half_second_V = 0.0;
  double max_abs_offset_V = 0.0;
  double speed_error_integral_rad = 0.0;  // integral of |Omega - Omega_0| dt: momentum moved
};

struct Scenario {
  double bias_V = 0.1;
  int extra_delay_samples = 0;
  bool compensate = true;
  double noise_rad_s = 0.0;
  double command_swing_V = 0.0;  // a 2 Hz sinusoid on the 2.3 V command (a slewing law)
  double bandwidth_Hz = 5.0;
  int lost_answer = -1;  // the answer to this command never reaches the observer
};

BiasRun run(const Scenario& sc) {
  const double command_V = 2.3;
  sim::WheelBench wheel(kMotor, 0.0);
  for (int k = 0; k < 500; ++k) wheel.step(command_V, kDt_s);  // settle at the command's speed
  const double speed0 = wheel.wheel_speed_rad_s();
  WheelOffsetObserver obs = observer(sc.bandwidth_Hz);
  std::deque<std::pair<double, std::uint16_t>> in_flight;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 1.0);
  BiasRun r;
  for (int k = 0; k < 150; ++k) {
    const double t = k * kDt_s;
    if (!in_flight.empty() && in_flight.front().second == sc.lost_answer) in_flight.pop_front();
    if (in_flight.size() > static_cast<std::size_t>(sc.extra_delay_samples)) {
      obs.correct(in_flight.front().first + sc.noise_rad_s * noise(rng), in_flight.front().second);
      in_flight.pop_front();
    }
    const double law_V =
        command_V + sc.command_swing_V * std::sin(2.0 * std::numbers::pi * 2.0 * t);
    const double sent_V = sc.compensate ? law_V - obs.offset_V() : law_V;
    const auto seq = static_cast<std::uint16_t>(k);
    obs.predict(sent_V, seq);
    in_flight.emplace_back(wheel.wheel_speed_rad_s(), seq);
    wheel.step(sent_V + (t >= 0.1 ? sc.bias_V : 0.0), kDt_s);
    r.speed_error_integral_rad += std::abs(wheel.wheel_speed_rad_s() - speed0) * kDt_s;
    r.max_abs_offset_V = std::max(r.max_abs_offset_V, std::abs(obs.offset_V()));
    if (k == 25) r.offset_at_half_second_V = obs.offset_V();
  }
  r.final_offset_V = obs.offset_V();
  return r;
}

TEST(WheelOffsetObserver, GainsPlaceBothErrorPolesAtTheRequestedBandwidth) {
  const WheelOffsetObserver obs = observer(5.0);
  // Error dynamics of filter-then-predict on the linearised wheel: e+ = F (I - L H) e.
  const double tau_m = kMotor.rotor_inertia_kg_m2 * kMotor.armature_resistance_ohm /
                       (kMotor.torque_constant_Nm_A * kMotor.back_emf_constant_V_s_rad);
  const double a = std::exp(-kDt_s / tau_m), g = (1.0 - a) / kMotor.back_emf_constant_V_s_rad;
  Eigen::Matrix2d F, correction;
  F << a, g, 0.0, 1.0;
  correction << 1.0 - obs.speed_gain(), 0.0, -obs.offset_gain_V_per_rad_s(), 1.0;
  const Eigen::Vector2cd poles = (F * correction).eigenvalues();
  const double p = std::exp(-2.0 * std::numbers::pi * 5.0 * kDt_s);
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(std::abs(poles[i]), p, 1e-6);
  }
}

TEST(WheelOffsetObserver, FindsADownstreamBiasHoweverLateTheTachometerAnswers) {
  for (const int delay : {0, 1, 2, 4}) {
    const BiasRun r = run({.extra_delay_samples = delay});
    EXPECT_NEAR(r.final_offset_V, 0.1, 1e-3) << "delay " << delay;
    EXPECT_NEAR(r.offset_at_half_second_V, 0.1, 0.01) << "delay " << delay;
  }
}

TEST(WheelOffsetObserver, CompensationReturnsMostOfTheMomentumTheBiasWouldMove) {
  const BiasRun open = run({.extra_delay_samples = 1, .compensate = false});
  const BiasRun closed = run({.extra_delay_samples = 1});
  // Uncompensated, the wheel sits 0.1 / Kb = 12.2 rad/s faster for the remaining 2.9 s.
  EXPECT_GT(open.speed_error_integral_rad, 30.0);
  EXPECT_LT(closed.speed_error_integral_rad, 1.5);
}

TEST(WheelOffsetObserver, TachometerNoiseAloneLeavesTheEstimateNearZero) {
  const BiasRun r = run({.bias_V = 0.0, .extra_delay_samples = 1, .noise_rad_s = 0.05});
  EXPECT_LT(r.max_abs_offset_V, 0.01);
}

TEST(WheelOffsetObserver, ALateTachometerOnAnAcceleratingWheelIsNotTakenForAnOffset) {
  // Regression: compared with the newest prediction, the answers of a wheel that a slewing law
  // drives at +-1 V read as a +-0.1 V offset and the compensation spun the wheels up.
  for (const int delay : {0, 1, 3}) {
    const BiasRun r = run({.bias_V = 0.0, .extra_delay_samples = delay, .command_swing_V = 1.0});
    EXPECT_LT(r.max_abs_offset_V, 1e-3) << "delay " << delay;
  }
  const BiasRun biased = run({.extra_delay_samples = 1, .command_swing_V = 1.0});
  EXPECT_NEAR(biased.final_offset_V, 0.1, 1e-3);
}

// Regression: a lost answer, or one the session never reads because the next arrived in the same
// period (a radio round trip just over the period), leaves two periods of the bias in the next
// innovation. With the one-period gains on it the 20 Hz estimate jumped to 0.15 V (the 4.68
// session's offset peak in one run of three); the two-period gains keep it at the bias.
TEST(WheelOffsetObserver, ALostAnswerDoesNotMakeTheEstimateOvershoot) {
  for (const int delay : {0, 1}) {
    // Command 5 is the first with the bias behind it; the answer to command 6 is the first to
    // show it.
    const BiasRun r = run({.extra_delay_samples = delay, .bandwidth_Hz = 20.0, .lost_answer = 6});
    EXPECT_LT(r.max_abs_offset_V, 0.102) << "delay " << delay;
    EXPECT_NEAR(r.final_offset_V, 0.1, 1e-3) << "delay " << delay;
    const BiasRun every = run({.extra_delay_samples = delay, .bandwidth_Hz = 20.0});
    EXPECT_LT(every.max_abs_offset_V, 0.102) << "delay " << delay;
  }
}

// Regression: the session's wheels are spun up to their bias before the observer sees a command;
// the first answers acknowledge commands it never saw. Compared with its own prediction they read
// as -0.25 V at 20 Hz (a false "offset" warning in every run); they only place the speed.
TEST(WheelOffsetObserver, AnswersToCommandsItNeverSawOnlyPlaceTheSpeed) {
  WheelOffsetObserver obs = observer(20.0);
  obs.correct(188.3, 43);  // the spin-up's answer: initialises
  obs.predict(2.3, 45);    // the loop's first command
  obs.correct(187.9, 44);  // answers the spin-up's last command, which it never saw
  EXPECT_EQ(obs.offset_V(), 0.0);
  EXPECT_EQ(obs.predicted_speed_rad_s(), 187.9);
  for (std::uint16_t seq = 46; seq < 70; ++seq) obs.predict(2.3, seq);
  obs.correct(150.0, 46);  // after an outage: older than the 16 commands it keeps
  EXPECT_EQ(obs.offset_V(), 0.0);
  obs.predict(2.3, 70);
  obs.correct(160.0, 70);  // the first it can place since: initialises, as the first sample does
  EXPECT_EQ(obs.offset_V(), 0.0);
  obs.predict(2.3, 71);
  obs.correct(170.0, 71);  // placed, on an aligned history: the innovation moves the estimate
  EXPECT_NE(obs.offset_V(), 0.0);
}

TEST(WheelOffsetObserver, AWheelThatDoesNotRespondDrivesTheEstimateToItsLimitAndNoFurther) {
  WheelOffsetObserver obs = observer();
  obs.correct(100.0, 0);
  for (std::uint16_t k = 0; k < 200; ++k) {
    obs.predict(2.0, k);
    obs.correct(100.0, k);  // stuck: the commands change nothing
  }
  EXPECT_DOUBLE_EQ(std::abs(obs.offset_V()), 0.5);
}

TEST(WheelOffsetObserver, ZeroBandwidthSwitchesItOff) {
  WheelOffsetObserver obs = observer(0.0);
  EXPECT_FALSE(obs.enabled());
  obs.correct(10.0, 0);
  obs.predict(3.0, 1);
  obs.correct(50.0, 1);
  EXPECT_EQ(obs.offset_V(), 0.0);
}

TEST(WheelOffsetObserver, RefusesAnUnusableConfiguration) {
  const auto make = [](double f_Hz, double limit_V, double dt_s) {
    return WheelOffsetObserver::make(kMotor, {.bandwidth_Hz = f_Hz, .offset_limit_V = limit_V},
                                     dt_s);
  };
  EXPECT_EQ(make(25.0, 0.5, kDt_s).error(), ConfigError::bandwidth_above_nyquist);
  EXPECT_EQ(make(-1.0, 0.5, kDt_s).error(), ConfigError::gain_negative);
  EXPECT_EQ(make(5.0, 0.0, kDt_s).error(), ConfigError::limit_not_positive);
  EXPECT_EQ(make(5.0, 0.5, 0.0).error(), ConfigError::limit_not_positive);
  EXPECT_EQ(make(std::nan(""), 0.5, kDt_s).error(), ConfigError::not_finite);
  sim::WheelMotorParams broken = kMotor;
  broken.back_emf_constant_V_s_rad = 0.0;
  EXPECT_EQ(WheelOffsetObserver::make(broken, {}, kDt_s).error(),
            ConfigError::motor_constant_not_positive);
}

}  // namespace
}  // namespace hilstation::controllers
