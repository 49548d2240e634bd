#pragma once
// Thesis §3.3.2.2: SAFE tracking errors. Vision gives the table-frame pose (X, Y, theta); the
// laws act on the errors in the rotating body frame S-xy (Eq. 3.64) and on their time
// derivatives in that frame,
//   x~ =  X~ cos(theta) + Y~ sin(theta),   y~ = -X~ sin(theta) + Y~ cos(theta)      (Eq. 3.64)
//   x~' =  X' cos(theta) + Y' sin(theta) + theta' y~                (d/dt of Eq. 3.64,
//   y~' = -X' sin(theta) + Y' cos(theta) - theta' x~                 target fixed on the table)
// SafePoseEstimator turns sampled poses into (X', Y', theta') with three alpha-beta trackers.

#include <Eigen/Core>

#include "controllers/common/alpha_beta_estimator.hpp"

namespace hilstation::controllers {

struct SafePose {
  double X_m = 0.0;
  double Y_m = 0.0;
  double theta_rad = 0.0;
};

struct SafePoseRate {
  double X_dot_m_s = 0.0;
  double Y_dot_m_s = 0.0;
  double theta_rate_rad_s = 0.0;
};

// Body-frame errors and their rates (the x1 = [x~, y~, x~'], x2 = y~' of Eq. 3.68).
struct SafeBodyError {
  double x_m = 0.0;
  double y_m = 0.0;
  double x_dot_m_s = 0.0;
  double y_dot_m_s = 0.0;
};

// Eq. 3.64 and its derivative (header comment) for the target (X_d, Y_d) on the table.
SafeBodyError body_frame_error(const SafePose& pose, const SafePoseRate& rate,
                               const Eigen::Vector2d& target_I_m) noexcept;

class SafePoseEstimator {
 public:
  // Same bandwidth on X, Y and theta; camera sample period dt_s.
  static Result<SafePoseEstimator> make(double bandwidth_Hz, double dt_s);

  // One camera sample; false (and prediction only) if any component is not finite.
  bool update(const SafePose& measured) noexcept;

  [[nodiscard]] bool initialised() const noexcept { return X_.initialised(); }
  [[nodiscard]] SafePose pose() const noexcept;  // theta unwrapped
  [[nodiscard]] SafePoseRate rate() const noexcept;

 private:
  SafePoseEstimator(AlphaBetaEstimator X, AlphaBetaEstimator Y, AlphaBetaEstimator theta) noexcept
      : X_(X), Y_(Y), theta_(theta) {}

  AlphaBetaEstimator X_;
  AlphaBetaEstimator Y_;
  AlphaBetaEstimator theta_;
};

}  // namespace hilstation::controllers
