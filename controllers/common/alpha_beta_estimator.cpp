#include "controllers/common/alpha_beta_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace hilstation::controllers {
namespace {

double wrap_to_pi(double angle_rad) noexcept {
  return angle_rad - 2.0 * std::numbers::pi *
                         std::floor((angle_rad + std::numbers::pi) / (2.0 * std::numbers::pi));
}

}  // namespace

Result<AlphaBetaEstimator> AlphaBetaEstimator::make(double bandwidth_Hz, double dt_s,
                                                    SignalKind kind) {
  if (!std::isfinite(bandwidth_Hz) || !std::isfinite(dt_s)) {
    return unexpected(ConfigError::not_finite);
  }
  if (bandwidth_Hz <= 0.0 || dt_s <= 0.0) return unexpected(ConfigError::gain_not_positive);
  return AlphaBetaEstimator(std::exp(-2.0 * std::numbers::pi * bandwidth_Hz * dt_s), dt_s, kind);
}

bool AlphaBetaEstimator::update(double measurement) noexcept {
  return correct(measurement, dt_s_, alpha_, beta_, dt_s_);
}

bool AlphaBetaEstimator::update_spanning(double measurement, int periods) noexcept {
  periods = std::max(periods, 1);
  const double theta = std::pow(theta_, periods);
  const double span_s = periods * dt_s_;
  return correct(measurement, span_s - coasted_ * dt_s_, 1.0 - theta * theta,
                 (1.0 - theta) * (1.0 - theta), span_s);
}

bool AlphaBetaEstimator::correct(double measurement, double predict_s, double alpha, double beta,
                                 double span_s) noexcept {
  coasted_ = 0;
  const bool valid = std::isfinite(measurement);
  if (!initialised_) {
    if (!valid) return false;
    value_ = measurement;
    rate_ = 0.0;
    initialised_ = true;
    return true;
  }
  const double predicted = value_ + predict_s * rate_;
  if (!valid) {
    value_ = predicted;
    return false;
  }
  double residual = measurement - predicted;
  if (kind_ == SignalKind::angle) residual = wrap_to_pi(residual);
  value_ = predicted + alpha * residual;
  rate_ += beta / span_s * residual;
  return true;
}

}  // namespace hilstation::controllers
