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
