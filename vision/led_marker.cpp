#include "vision/led_marker.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "vision/rigid_fit.hpp"

namespace hilstation::vision {

namespace {

bool all_collinear(const std::vector<cv::Point2d>& p) {
  double extent2 = 0.0, largest_area = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      extent2 = std::max(extent2, (p[j] - p[i]).dot(p[j] - p[i]));
      for (std::size_t k = j + 1; k < p.size(); ++k) {
        largest_area = std::max(largest_area, std::abs((p[j] - p[i]).cross(p[k] - p[i])));
      }
    }
  }
  return largest_area < 0.05 * extent2;  // the widest triangle is a sliver
}

// The smallest RMS misfit of a rotation onto the pattern over every relabelling but the identity.
double symmetry_misfit_m(const std::vector<cv::Point2d>& p) {
  std::vector<std::size_t> order(p.size());
  std::iota(order.begin(), order.end(), 0);
  double best = INFINITY;
  while (std::next_permutation(order.begin(), order.end())) {
    best = std::min(best, fit_rigid(p, p, order).rms_residual_m);
  }
  return best;
}

}  // namespace

cv::Point2d PlanarPose::apply(cv::Point2d body_m) const {
  const double c = std::cos(theta_rad), s = std::sin(theta_rad);
  return {x_m + c * body_m.x - s * body_m.y, y_m + s * body_m.x + c * body_m.y};
}

std::optional<std::string> marker_problem(const std::vector<cv::Point2d>& leds) {
  if (leds.size() < kMinLeds || leds.size() > kMaxLeds) {
    return "a marker needs 3 to 6 LEDs, got " + std::to_string(leds.size());
  }
  for (std::size_t i = 0; i < leds.size(); ++i) {
    if (!std::isfinite(leds[i].x) || !std::isfinite(leds[i].y)) {
      return "LED " + std::to_string(i + 1) + " has a non-finite position";
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (cv::norm(leds[i] - leds[j]) < kMinLedSpacing_m) {
        return "LEDs " + std::to_string(j + 1) + " and " + std::to_string(i + 1) +
               " are closer than 2 cm";
      }
    }
  }
  if (all_collinear(leds)) return "the LEDs lie on one line: the heading is ambiguous";
  if (symmetry_misfit_m(leds) < kMinSymmetryMisfit_m) {
    return "the LED pattern is rotation-symmetric: the heading is ambiguous";
  }
  return std::nullopt;
}

LedMarker::LedMarker(std::vector<cv::Point2d> leds_body_m) : leds_(std::move(leds_body_m)) {
  if (const auto problem = marker_problem(leds_)) throw std::invalid_argument(*problem);
}

LedMarker default_led_marker() {
  return LedMarker({{0.10, 0.00}, {-0.06, 0.05}, {-0.06, -0.05}});
}

}  // namespace hilstation::vision
