// Tests for controllers/common/alpha_beta_estimator.hpp (spec G17): pole placement, ramp tracking,
// noise reduction against the analytic steady-state variance, bad samples.
#include "controllers/common/alpha_beta_estimator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace hilstation::controllers {
namespace {

TEST(AlphaBetaEstimator, ErrorDynamicsHaveADoublePoleAtTheDiscountFactor) {
  const double f_Hz = 0.7;
  const double dt_s = 0.05;
  const AlphaBetaEstimator est = AlphaBetaEstimator::make(f_Hz, dt_s).value();
  const double theta = std::exp(-2.0 * std::numbers::pi * f_Hz * dt_s);
  // Error characteristic polynomial z^2 - (2 - alpha - beta) z + (1 - alpha) = (z - theta)^2.
  EXPECT_NEAR(2.0 - est.alpha() - est.beta(), 2.0 * theta, 1e-15);
  EXPECT_NEAR(1.0 - est.alpha(), theta * theta, 1e-15);
}

TEST(AlphaBetaEstimator, TracksARampWithNoSteadyStateError) {
  AlphaBetaEstimator est = AlphaBetaEstimator::make(0.5, 0.05).value();
  for (int k = 0; k < 2000; ++k) est.update(0.3 - 0.02 * k * 0.05);
  EXPECT_NEAR(est.rate(), -0.02, 1e-12);
  EXPECT_NEAR(est.value(), 0.3 - 0.02 * 1999 * 0.05, 1e-12);
}

// A sample that spans two periods (read with the next one's, or after a lost one) is the sample
// of a filter at twice the period: update_spanning() is that filter, whatever was coasted since.
TEST(AlphaBetaEstimator, ASampleSpanningPeriodsIsCorrectedAsAFilterAtThatPeriodWould) {
  const double f_Hz = 12.0, dt_s = 0.02;
  AlphaBetaEstimator every_other = AlphaBetaEstimator::make(f_Hz, dt_s).value();
  AlphaBetaEstimator slow = AlphaBetaEstimator::make(f_Hz, 2.0 * dt_s).value();
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 0.05);
  for (int k = 0; k < 200; k += 2) {
    const double t = k * dt_s, z = 250.0 + 40.0 * std::sin(3.0 * t) + noise(rng);
    if (k % 4 == 2) every_other.coast();  // a stale period between some of them
    every_other.update_spanning(z, 2);
    slow.update(z);
    EXPECT_NEAR(every_other.value(), slow.value(), 1e-9) << k;
    EXPECT_NEAR(every_other.rate(), slow.rate(), 1e-9) << k;
  }
}

// The 4.68 session's tachometer answers come one or two periods after their commands (a round
// trip of 21 ms at 50 Hz): read as one period apart, an answer one period late leaves the rate
// (the reaction torque, Eq. S-1) with a spike of beta times the acceleration.
TEST(AlphaBetaEstimator, AnAccelerationIsTrackedWithoutASpikeWhenSamplesArriveLateOrTogether) {
  const double dt_s = 0.02, accel = 50.0;
  AlphaBetaEstimator est = AlphaBetaEstimator::make(12.0, dt_s).value();
  AlphaBetaEstimator cycle_based = AlphaBetaEstimator::make(12.0, dt_s).value();
  int k = 0;
  for (; k < 200; ++k) {
    est.update(accel * k * dt_s);
    cycle_based.update(accel * k * dt_s);
  }
  // Late: a period with no sample, then the sample one period after the last.
  est.coast();
  est.update_spanning(accel * k * dt_s, 1);
  cycle_based.coast();
  cycle_based.update(accel * k * dt_s);
  EXPECT_NEAR(est.rate(), accel, 1e-6);
  EXPECT_GT(std::abs(cycle_based.rate() - accel), 0.4 * accel);
  // Together: the next sample skipped, the one after read one period on.
  k += 2;
  est.update_spanning(accel * k * dt_s, 2);
  EXPECT_NEAR(est.rate(), accel, 1e-6);
  EXPECT_NEAR(est.value(), accel * k * dt_s, 1e-6);
}

TEST(AlphaBetaEstimator, AngleResidualIsWrappedSoTheRateIsContinuousAcrossPi) {
  AlphaBetaEstimator est = AlphaBetaEstimator::make(0.5, 0.05, SignalKind::angle).value();
  const double rate = 0.4;
  for (int k = 0; k < 2000; ++k) {
    const double angle = 3.0 + rate * k * 0.05;
    est.update(std::remainder(angle, 2.0 * std::numbers::pi));  // measured in [-pi, pi]
  }
  EXPECT_NEAR(est.rate(), rate, 1e-10);
}

TEST(AlphaBetaEstimator, RateNoiseMatchesTheAnalyticSteadyStateVariance) {
  const double dt_s = 0.05;
  AlphaBetaEstimator est = AlphaBetaEstimator::make(0.3, dt_s).value();
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, 0.01);
  double sum_sq = 0.0;
  int n = 0;
  for (int k = 0; k < 200000; ++k) {
    est.update(noise(rng));
    if (k < 1000) continue;
    sum_sq += est.rate() * est.rate();
    ++n;
  }
  // Kalata: var(v) / sigma^2 = 2 beta^2 / (alpha (4 - 2 alpha - beta) dt^2).
  const double a = est.alpha();
  const double b = est.beta();
  const double expected = 0.01 * std::sqrt(2.0 * b * b / (a * (4.0 - 2.0 * a - b))) / dt_s;
  EXPECT_NEAR(std::sqrt(sum_sq / n), expected, 0.03 * expected);
}

TEST(AlphaBetaEstimator, NonFiniteSampleIsRejectedAndTheFilterOnlyPredicts) {
  AlphaBetaEstimator est = AlphaBetaEstimator::make(1.0, 0.1).value();
  EXPECT_FALSE(est.update(std::nan("")));
  EXPECT_FALSE(est.initialised());
  for (int k = 0; k < 500; ++k) est.update(0.5 * k * 0.1);
  const double value = est.value();
  EXPECT_FALSE(est.update(INFINITY));
  EXPECT_NEAR(est.value(), value + 0.1 * 0.5, 1e-12);
  est.coast();  // a period without a sample: the same prediction
  EXPECT_NEAR(est.value(), value + 2 * 0.1 * 0.5, 1e-12);
  EXPECT_NEAR(est.rate(), 0.5, 1e-12);
}

TEST(AlphaBetaEstimator, MakeRejectsNonPositiveOrNonFiniteSettings) {
  EXPECT_EQ(AlphaBetaEstimator::make(0.0, 0.1).error(), ConfigError::gain_not_positive);
  EXPECT_EQ(AlphaBetaEstimator::make(1.0, -0.1).error(), ConfigError::gain_not_positive);
  EXPECT_EQ(AlphaBetaEstimator::make(NAN, 0.1).error(), ConfigError::not_finite);
}

}  // namespace
}  // namespace hilstation::controllers
