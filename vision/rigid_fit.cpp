#include "vision/rigid_fit.hpp"

#include <cassert>
#include <cmath>

namespace hilstation::vision {

RigidFit fit_rigid(std::span<const cv::Point2d> body, std::span<const cv::Point2d> table,
                   std::span<const std::size_t> index) noexcept {
  assert(body.size() >= 2 && (index.empty() ? table.size() : index.size()) == body.size());
  const auto target = [&](std::size_t i) { return table[index.empty() ? i : index[i]]; };
  const double n = static_cast<double>(body.size());
  cv::Point2d body_mean, table_mean;
  for (std::size_t i = 0; i < body.size(); ++i) {
    body_mean += body[i];
    table_mean += target(i);
  }
  body_mean /= n;
  table_mean /= n;
  // The rotation maximising sum b'.(R a') is atan2(sum a' x b', sum a' . b') in 2-D.
  double sum_cross = 0.0, sum_dot = 0.0;
  for (std::size_t i = 0; i < body.size(); ++i) {
    const cv::Point2d a = body[i] - body_mean, b = target(i) - table_mean;
    sum_cross += a.cross(b);
    sum_dot += a.dot(b);
  }
  RigidFit fit;
  fit.pose.theta_rad = std::atan2(sum_cross, sum_dot);
  const double c = std::cos(fit.pose.theta_rad), s = std::sin(fit.pose.theta_rad);
  fit.pose.x_m = table_mean.x - (c * body_mean.x - s * body_mean.y);
  fit.pose.y_m = table_mean.y - (s * body_mean.x + c * body_mean.y);
  double sum2 = 0.0;
  for (std::size_t i = 0; i < body.size(); ++i) {
    const cv::Point2d e = fit.pose.apply(body[i]) - target(i);
    sum2 += e.dot(e);
  }
  fit.rms_residual_m = std::sqrt(sum2 / n);
  return fit;
}

}  // namespace hilstation::vision
