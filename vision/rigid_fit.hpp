#pragma once
// Least-squares 2-D rigid transform (Kabsch/Umeyama without scale) between matched point sets.

#include <span>

#include <opencv2/core/types.hpp>

#include "vision/led_marker.hpp"

namespace hilstation::vision {

struct RigidFit {
  PlanarPose pose;          // maps body points onto table points
  double rms_residual_m = 0.0;
};

// Pose minimising sum |pose.apply(body[i]) - table[i]|^2; body and table have the same size >= 2.
// index[i] picks table[index[i]] for body[i]; an empty index means the identity.
[[nodiscard]] RigidFit fit_rigid(std::span<const cv::Point2d> body,
                                 std::span<const cv::Point2d> table,
                                 std::span<const std::size_t> index = {}) noexcept;

}  // namespace hilstation::vision
