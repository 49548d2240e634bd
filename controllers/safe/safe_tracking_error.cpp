#include "controllers/safe/safe_tracking_error.hpp"

#include <cmath>

namespace hilstation::controllers {

// Thesis §3.3.2.2: body-frame errors (Eq. 3.64) and their rotating-frame rates.
SafeBodyError body_frame_error(const SafePose& pose, const SafePoseRate& rate,
                               const Eigen::Vector2d& target_I_m) noexcept {
  const double c = std::cos(pose.theta_rad);
  const double s = std::sin(pose.theta_rad);
  const double X_err = pose.X_m - target_I_m.x();
  const double Y_err = pose.Y_m - target_I_m.y();
  SafeBodyError e;
  e.x_m = X_err * c + Y_err * s;   // Eq. 3.64
  e.y_m = -X_err * s + Y_err * c;  // Eq. 3.64
  e.x_dot_m_s = rate.X_dot_m_s * c + rate.Y_dot_m_s * s + rate.theta_rate_rad_s * e.y_m;
  e.y_dot_m_s = -rate.X_dot_m_s * s + rate.Y_dot_m_s * c - rate.theta_rate_rad_s * e.x_m;
  return e;
}

Result<SafePoseEstimator> SafePoseEstimator::make(double bandwidth_Hz, double dt_s) {
  Result<AlphaBetaEstimator> linear = AlphaBetaEstimator::make(bandwidth_Hz, dt_s);
  if (!linear) return unexpected(linear.error());
  const Result<AlphaBetaEstimator> angle =
      AlphaBetaEstimator::make(bandwidth_Hz, dt_s, SignalKind::angle);
  return SafePoseEstimator(*linear, *linear, *angle);
}

bool SafePoseEstimator::update(const SafePose& measured) noexcept {
  const bool finite = std::isfinite(measured.X_m) && std::isfinite(measured.Y_m) &&
                      std::isfinite(measured.theta_rad);
  const double nan = std::nan("");
  X_.update(finite ? measured.X_m : nan);
  Y_.update(finite ? measured.Y_m : nan);
  theta_.update(finite ? measured.theta_rad : nan);
  return finite;
}

SafePose SafePoseEstimator::pose() const noexcept {
  return {X_.value(), Y_.value(), theta_.value()};
}

SafePoseRate SafePoseEstimator::rate() const noexcept {
  return {X_.rate(), Y_.rate(), theta_.rate()};
}

}  // namespace hilstation::controllers
