#include "vision/table_calibration.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <opencv2/calib3d.hpp>

namespace hilstation::vision {

namespace {

cv::Point2d apply(const cv::Matx33d& h, cv::Point2d p) {
  const cv::Vec3d q = h * cv::Vec3d(p.x, p.y, 1.0);
  return {q[0] / q[2], q[1] / q[2]};
}

bool all_finite(const cv::Matx33d& m) {
  return std::all_of(m.val, m.val + 9, [](double v) { return std::isfinite(v); });
}

// Twice the signed area of the triangle abc.
double cross(cv::Point2d a, cv::Point2d b, cv::Point2d c) {
  return (b - a).cross(c - a);
}

// Fewer than 4 points, or (for exactly 4) three of them on a line, or all of them near one line:
// no unique homography.
void check_survey_layout(std::span<const SurveyPoint> points) {
  if (points.size() < 4) {
    throw std::invalid_argument("a calibration needs at least 4 surveyed points, got " +
                                std::to_string(points.size()));
  }
  double spread2 = 0.0, largest_area = 0.0, smallest_area = INFINITY;
  for (std::size_t i = 0; i < points.size(); ++i) {
    for (std::size_t j = i + 1; j < points.size(); ++j) {
      const cv::Point2d d = points[j].table_m - points[i].table_m;
      spread2 = std::max(spread2, d.dot(d));
      for (std::size_t k = j + 1; k < points.size(); ++k) {
        const double area =
            std::abs(cross(points[i].table_m, points[j].table_m, points[k].table_m));
        largest_area = std::max(largest_area, area);
        smallest_area = std::min(smallest_area, area);
      }
    }
  }
  constexpr double kThinness = 1e-3;  // area relative to the squared extent of the survey
  const double worst = points.size() == 4 ? smallest_area : largest_area;
  if (!(spread2 > 0.0) || worst < kThinness * spread2) {
    throw std::invalid_argument(points.size() == 4
                                    ? "three of the 4 surveyed points are (nearly) collinear"
                                    : "the surveyed points lie (nearly) on one line");
  }
}

// Hartley normalisation: moves the points to their centroid and scales them to a mean distance
// of sqrt(2), returning the transform, so that the fit is well conditioned.
cv::Matx33d normalise(std::vector<cv::Point2d>& points) {
  cv::Point2d centre;
  for (const auto& p : points) centre += p;
  centre /= static_cast<double>(points.size());
  double mean_distance = 0.0;
  for (const auto& p : points) mean_distance += cv::norm(p - centre);
  const double scale = std::sqrt(2.0) * static_cast<double>(points.size()) / mean_distance;
  for (auto& p : points) p = (p - centre) * scale;
  return {scale, 0.0, -scale * centre.x, 0.0, scale, -scale * centre.y, 0.0, 0.0, 1.0};
}

// Gauss-Newton on the table-side error of h (h33 = 1) in double: cv::findHomography works
// partly in float, which leaves ~1e-4 mm on exact data even after normalisation.
cv::Matx33d refine(const cv::Matx33d& start, const std::vector<cv::Point2d>& from,
                   const std::vector<cv::Point2d>& to) {
  cv::Matx33d h = start * (1.0 / start(2, 2));
  for (int iteration = 0; iteration < 5; ++iteration) {
    cv::Mat jacobian(2 * static_cast<int>(from.size()), 8, CV_64F), residual(jacobian.rows, 1, CV_64F);
    for (std::size_t i = 0; i < from.size(); ++i) {
      const double u = from[i].x, v = from[i].y;
      const double w = h(2, 0) * u + h(2, 1) * v + 1.0;
      const cv::Point2d p = apply(h, from[i]);
      const int r = 2 * static_cast<int>(i);
      const double jx[8] = {u / w, v / w, 1 / w, 0, 0, 0, -p.x * u / w, -p.x * v / w};
      const double jy[8] = {0, 0, 0, u / w, v / w, 1 / w, -p.y * u / w, -p.y * v / w};
      std::copy(jx, jx + 8, jacobian.ptr<double>(r));
      std::copy(jy, jy + 8, jacobian.ptr<double>(r + 1));
      residual.at<double>(r) = to[i].x - p.x;
      residual.at<double>(r + 1) = to[i].y - p.y;
    }
    cv::Mat step;
    cv::solve(jacobian, residual, step, cv::DECOMP_SVD);
    for (int k = 0; k < 8; ++k) h.val[k] += step.at<double>(k);
  }
  return h;
}

}  // namespace

TableCalibration::TableCalibration(const cv::Matx33d& homography,
                                   std::optional<CameraIntrinsics> intrinsics)
    : homography_(homography), intrinsics_(std::move(intrinsics)) {
  const double det = cv::determinant(homography_);
  if (!all_finite(homography_) || !std::isfinite(det) || std::abs(det) < 1e-300) {
    throw std::invalid_argument("the homography is singular or not finite");
  }
  inverse_ = homography_.inv();
  if (intrinsics_) {
    const std::size_t n = intrinsics_->distortion.size();
    if (n != 4 && n != 5) {
      throw std::invalid_argument("distortion must have 4 or 5 coefficients (k1 k2 p1 p2 [k3]), got " +
                                  std::to_string(n));
    }
    if (!all_finite(intrinsics_->camera_matrix) ||
        std::abs(cv::determinant(intrinsics_->camera_matrix)) < 1e-12) {
      throw std::invalid_argument("camera_matrix is singular or not finite");
    }
  }
}

cv::Point2d TableCalibration::undistort(cv::Point2d pixel) const {
  if (!intrinsics_) return pixel;
  const cv::Matx12d in(pixel.x, pixel.y);
  cv::Matx12d out;
  const cv::Mat k(intrinsics_->camera_matrix);
  // Iterate to convergence: the default 5 iterations leave ~0.002 px at the corners.
  const cv::TermCriteria converged(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-14);
  cv::undistortPoints(cv::Mat(1, 1, CV_64FC2, const_cast<double*>(in.val)),
                      cv::Mat(1, 1, CV_64FC2, out.val), k, intrinsics_->distortion, cv::noArray(),
                      k, converged);
  return {out.val[0], out.val[1]};
}

// Brown-Conrady model on normalised coordinates, as OpenCV defines it.
cv::Point2d TableCalibration::distort(cv::Point2d ideal_pixel) const {
  if (!intrinsics_) return ideal_pixel;
  const cv::Matx33d& k = intrinsics_->camera_matrix;
  const std::vector<double>& d = intrinsics_->distortion;
  const cv::Point2d n = apply(k.inv(), ideal_pixel);
  const double r2 = n.dot(n);
  const double k3 = d.size() == 5 ? d[4] : 0.0;
  const double radial = 1.0 + r2 * (d[0] + r2 * (d[1] + r2 * k3));
  const double xd = n.x * radial + 2.0 * d[2] * n.x * n.y + d[3] * (r2 + 2.0 * n.x * n.x);
  const double yd = n.y * radial + d[2] * (r2 + 2.0 * n.y * n.y) + 2.0 * d[3] * n.x * n.y;
  return apply(k, {xd, yd});
}

cv::Point2d TableCalibration::to_table_m(cv::Point2d pixel) const {
  return apply(homography_, undistort(pixel));
}

cv::Point2d TableCalibration::to_pixel(cv::Point2d table_m) const {
  return distort(apply(inverse_, table_m));
}

double TableCalibration::metres_per_pixel(cv::Point2d pixel) const {
  const cv::Point2d o = to_table_m(pixel);
  const cv::Point2d du = to_table_m(pixel + cv::Point2d(1.0, 0.0)) - o;
  const cv::Point2d dv = to_table_m(pixel + cv::Point2d(0.0, 1.0)) - o;
  return std::sqrt(std::abs(du.cross(dv)));
}

CalibrationFit fit_calibration(std::span<const SurveyPoint> points,
                               std::optional<CameraIntrinsics> intrinsics) {
  check_survey_layout(points);
  // Undistort through a calibration with the identity homography, then fit the plane.
  const TableCalibration undistorter(cv::Matx33d::eye(), intrinsics);
  std::vector<cv::Point2d> pixels, table;
  for (const SurveyPoint& p : points) {
    pixels.push_back(undistorter.to_table_m(p.pixel));
    table.push_back(p.table_m);
  }
  std::vector<cv::Point2d> table_normalised = table;
  const cv::Matx33d from_pixels = normalise(pixels), from_table = normalise(table_normalised);
  const cv::Mat h = cv::findHomography(pixels, table_normalised, 0);
  if (h.empty()) throw std::invalid_argument("no homography fits the surveyed points");
  const cv::Matx33d normalised = refine(cv::Matx33d(h), pixels, table_normalised);
  CalibrationFit fit{
      TableCalibration(from_table.inv() * normalised * from_pixels, std::move(intrinsics))};
  double sum2 = 0.0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double e_mm = 1e3 * cv::norm(fit.calibration.to_table_m(points[i].pixel) - table[i]);
    sum2 += e_mm * e_mm;
    if (e_mm >= fit.worst_residual_mm) {
      fit.worst_residual_mm = e_mm;
      fit.worst_point = i;
    }
  }
  fit.rms_residual_mm = std::sqrt(sum2 / static_cast<double>(points.size()));
  return fit;
}

TableCalibration nominal_safe_calibration() {
  constexpr double kScale_m_per_px = 0.0024;
  constexpr double kCentreU_px = 639.5, kCentreV_px = 479.5;
  return TableCalibration(cv::Matx33d(kScale_m_per_px, 0.0, -kScale_m_per_px * kCentreU_px,  //
                                      0.0, -kScale_m_per_px, kScale_m_per_px * kCentreV_px,  //
                                      0.0, 0.0, 1.0));
}

}  // namespace hilstation::vision
