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

  // A sample one period after the previous update() or coast().
  bool update(double measurement) noexcept;
  // A sample taken `periods` periods (>= 1) after the previous sample, wherever the periods
  // coasted since put the estimate: predicted over that span from the previous sample and
  // corrected with the span's gains (theta^periods). For samples that arrive late or skip one
  // (a radio round trip just over the period): reading them as one period apart turns the
  // span's speed change into a rate spike.
  bool update_spanning(double measurement, int periods) noexcept;
  // No sample this period (a stale or lost one): predict only.
  void coast() noexcept {
    if (!initialised_) return;
    value_ += dt_s_ * rate_;
    ++coasted_;
  }
  void reset() noexcept { initialised_ = false; }

  [[nodiscard]] bool initialised() const noexcept { return initialised_; }
  [[nodiscard]] double value() const noexcept { return value_; }
  [[nodiscard]] double rate() const noexcept { return rate_; }
  [[nodiscard]] double alpha() const noexcept { return alpha_; }
  [[nodiscard]] double beta() const noexcept { return beta_; }

 private:
  AlphaBetaEstimator(double theta, double dt_s, SignalKind kind) noexcept
      : theta_(theta), alpha_(1.0 - theta * theta), beta_((1.0 - theta) * (1.0 - theta)),
        dt_s_(dt_s), kind_(kind) {}
  bool correct(double measurement, double predict_s, double alpha, double beta,
               double span_s) noexcept;

  double theta_;
  double alpha_;
  double beta_;
  double dt_s_;
  SignalKind kind_;
  bool initialised_ = false;
  double value_ = 0.0;
  double rate_ = 0.0;
  int coasted_ = 0;  // coast() calls since the last sample
};

}  // namespace hilstation::controllers
