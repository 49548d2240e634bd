#pragma once
// Rate from sampled position (spec G17): a critically damped alpha-beta (g-h) tracker,
//   predict  x_p = x + dt v
//   correct  r = z - x_p,  x = x_p + alpha r,  v = v + (beta / dt) r
// with alpha = 1 - theta^2, beta = (1 - theta)^2, theta = exp(-2 pi f dt) (Brookner's
// critically damped filter; stable for every f > 0 and dt > 0). It tracks a ramp with no
// steady-state error. For an angle the residual r is wrapped to [-pi, pi), so the estimate stays
// continuous across +-pi (the value is unwrapped). Used for the SAFE pose rates and for the RWA
// session's tachometer (thesis §4.3: wheel speeds "smoothed and differentiated").
//
// The first update() sets the value and a zero rate. A NaN or infinite sample is rejected
// (returns false): the filter only predicts. Pure: no clock, no allocation.

#include "controllers/common/controller_types.hpp"

namespace hilstation::controllers {

enum class SignalKind : std::uint8_t { linear, angle };

class AlphaBetaEstimator {
 public:
  // bandwidth_Hz > 0 and dt_s > 0, both finite (gain_not_positive / not_finite otherwise).
  static Result<AlphaBetaEstimator> make(double bandwidth_Hz, double dt_s,
                                         SignalKind kind = SignalKind::linear);

  bool update(double measurement) noexcept;
  // No sample this period (a stale or lost one): predict only.
  void coast() noexcept {
    if (initialised_) value_ += dt_s_ * rate_;
  }
  void reset() noexcept { initialised_ = false; }

  [[nodiscard]] bool initialised() const noexcept { return initialised_; }
  [[nodiscard]] double value() const noexcept { return value_; }
  [[nodiscard]] double rate() const noexcept { return rate_; }
  [[nodiscard]] double alpha() const noexcept { return alpha_; }
  [[nodiscard]] double beta() const noexcept { return beta_; }

 private:
  AlphaBetaEstimator(double alpha, double beta, double dt_s, SignalKind kind) noexcept
      : alpha_(alpha), beta_(beta), dt_s_(dt_s), kind_(kind) {}

  double alpha_;
  double beta_;
  double dt_s_;
  SignalKind kind_;
  bool initialised_ = false;
  double value_ = 0.0;
  double rate_ = 0.0;
};

}  // namespace hilstation::controllers
