#pragma once
// Shared fixtures of the vision tests: a tilted-camera calibration (a real perspective
// homography, not just a scale) and random poses over the 3 m x 2 m table.

#include <cmath>
#include <random>
#include <vector>

#include "vision/led_marker.hpp"
#include "vision/table_calibration.hpp"

namespace hilstation::vision::test {

// The table corners seen as a slightly keystoned quadrilateral in a 1280x960 frame.
inline TableCalibration tilted_calibration() {
  const std::vector<SurveyPoint> corners = {{{15, 60}, {-1.5, 1.0}},
                                            {{1265, 75}, {1.5, 1.0}},
                                            {{1250, 900}, {1.5, -1.0}},
                                            {{30, 885}, {-1.5, -1.0}}};
  return fit_calibration(corners).calibration;
}

// Poses whose LEDs stay on the table (the marker reaches 0.12 m from its origin).
inline std::vector<PlanarPose> random_poses(std::size_t count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> x(-1.35, 1.35), y(-0.85, 0.85), theta(-M_PI, M_PI);
  std::vector<PlanarPose> poses;
  for (std::size_t i = 0; i < count; ++i) poses.push_back({x(rng), y(rng), theta(rng)});
  return poses;
}

}  // namespace hilstation::vision::test
