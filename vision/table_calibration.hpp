#pragma once
// Image pixels <-> table metres for the SAFE overhead camera (thesis §3.3, spec §10.3, G14/G16).
// A planar homography maps an undistorted pixel [u, v, 1] to a multiple of the table point
// [X, Y, 1]; optional pinhole intrinsics and Brown-Conrady distortion (k1 k2 p1 p2 [k3]) are
// removed from each pixel first. The table frame is the thesis' S-XY frame: origin at the table
// centre (the virtual leader), X along the 3 m side, Y along the 2 m side.

#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include <opencv2/core.hpp>

namespace hilstation::vision {

struct CameraIntrinsics {
  cv::Matx33d camera_matrix;        // [fx 0 cx; 0 fy cy; 0 0 1], pixels
  std::vector<double> distortion;   // k1 k2 p1 p2 [k3], OpenCV order
};

class TableCalibration {
 public:
  // Throws std::invalid_argument when the homography is singular or not finite, or the
  // distortion does not have 4 or 5 coefficients.
  explicit TableCalibration(const cv::Matx33d& homography,
                            std::optional<CameraIntrinsics> intrinsics = std::nullopt);

  [[nodiscard]] cv::Point2d to_table_m(cv::Point2d pixel) const;
  [[nodiscard]] cv::Point2d to_pixel(cv::Point2d table_m) const;  // inverse, re-distorted

  [[nodiscard]] const cv::Matx33d& homography() const noexcept { return homography_; }
  [[nodiscard]] const std::optional<CameraIntrinsics>& intrinsics() const noexcept {
    return intrinsics_;
  }
  // Table metres per pixel at an image point (square root of the local Jacobian's area).
  [[nodiscard]] double metres_per_pixel(cv::Point2d pixel) const;

 private:
  [[nodiscard]] cv::Point2d undistort(cv::Point2d pixel) const;
  [[nodiscard]] cv::Point2d distort(cv::Point2d ideal_pixel) const;

  cv::Matx33d homography_;
  cv::Matx33d inverse_;
  std::optional<CameraIntrinsics> intrinsics_;
};

// One surveyed point: where a mark on the table appears in the image and where it is.
struct SurveyPoint {
  cv::Point2d pixel;
  cv::Point2d table_m;
};

struct CalibrationFit {
  TableCalibration calibration;
  double rms_residual_mm = 0.0;    // over all points, in table millimetres
  double worst_residual_mm = 0.0;
  std::size_t worst_point = 0;     // index into the survey
};

// Least-squares homography (cv::findHomography, all points, no RANSAC) from >= 4 surveyed
// points. Throws std::invalid_argument for fewer than 4 points or a degenerate layout (three or
// more collinear, so no unique homography).
[[nodiscard]] CalibrationFit fit_calibration(std::span<const SurveyPoint> points,
                                             std::optional<CameraIntrinsics> intrinsics = std::nullopt);

// The nominal SAFE camera of config/safe_camera.toml: 1280x960, straight overhead, table centre
// on the image centre, 2.4 mm per pixel, image v pointing down the table's -Y.
[[nodiscard]] TableCalibration nominal_safe_calibration();

}  // namespace hilstation::vision
