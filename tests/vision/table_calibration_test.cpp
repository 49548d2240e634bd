// Pixel <-> table mapping and the fit from surveyed points.

#include "vision/table_calibration.hpp"

#include <gtest/gtest.h>

#include <random>
#include <stdexcept>

#include "vision_test_support.hpp"

namespace hilstation::vision {
namespace {

std::vector<SurveyPoint> survey_grid(const TableCalibration& truth, double noise_px, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_px);
  std::vector<SurveyPoint> points;
  for (double x = -1.4; x <= 1.41; x += 0.7) {
    for (double y = -0.9; y <= 0.91; y += 0.45) {
      const cv::Point2d px = truth.to_pixel({x, y});
      points.push_back({px + cv::Point2d(noise(rng), noise(rng)), {x, y}});
    }
  }
  return points;
}

TEST(TableCalibration, PixelToTableAndBackIsExactForATiltedCamera) {
  const TableCalibration calibration = test::tilted_calibration();
  for (const cv::Point2d p : {cv::Point2d(0, 0), cv::Point2d(1279, 959), cv::Point2d(321.25, 700.5)}) {
    const cv::Point2d back = calibration.to_pixel(calibration.to_table_m(p));
    EXPECT_NEAR(back.x, p.x, 1e-9);
    EXPECT_NEAR(back.y, p.y, 1e-9);
  }
}

TEST(TableCalibration, RoundTripsThroughLensDistortion) {
  const CameraIntrinsics lens{{1100, 0, 640, 0, 1100, 480, 0, 0, 1}, {-0.21, 0.08, 0.001, -0.0005, -0.01}};
  const TableCalibration calibration(test::tilted_calibration().homography(), lens);
  for (const cv::Point2d m : {cv::Point2d(-1.4, 0.9), cv::Point2d(0.3, -0.2), cv::Point2d(1.45, -0.95)}) {
    const cv::Point2d back = calibration.to_table_m(calibration.to_pixel(m));
    EXPECT_NEAR(back.x, m.x, 1e-9);
    EXPECT_NEAR(back.y, m.y, 1e-9);
  }
}

TEST(TableCalibration, NominalCameraMapsTheImageCentreToTheTableCentreAt2_4mmPerPixel) {
  const TableCalibration nominal = nominal_safe_calibration();
  const cv::Point2d centre = nominal.to_table_m({639.5, 479.5});
  EXPECT_NEAR(centre.x, 0.0, 1e-12);
  EXPECT_NEAR(centre.y, 0.0, 1e-12);
  EXPECT_NEAR(nominal.metres_per_pixel({100, 100}), 0.0024, 1e-12);
  const cv::Point2d corner = nominal.to_pixel({1.5, 1.0});  // +X right, +Y up the image
  EXPECT_GT(corner.x, 639.5);
  EXPECT_LT(corner.y, 479.5);
  EXPECT_GE(nominal.to_pixel({-1.5, -1.0}).y, 0.0);
  EXPECT_LT(nominal.to_pixel({-1.5, -1.0}).y, 960.0);
}

TEST(TableCalibration, FitFromFourExactPointsRecoversTheHomography) {
  const TableCalibration truth = test::tilted_calibration();
  const std::vector<SurveyPoint> four = {{truth.to_pixel({-1.2, 0.8}), {-1.2, 0.8}},
                                         {truth.to_pixel({1.3, 0.7}), {1.3, 0.7}},
                                         {truth.to_pixel({1.1, -0.9}), {1.1, -0.9}},
                                         {truth.to_pixel({-1.0, -0.6}), {-1.0, -0.6}}};
  const CalibrationFit fit = fit_calibration(four);
  EXPECT_LT(fit.rms_residual_mm, 1e-9);
  const cv::Matx33d h = fit.calibration.homography() * (truth.homography()(2, 2) / fit.calibration.homography()(2, 2));
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(h.val[i], truth.homography().val[i], 1e-9 * (1 + std::abs(h.val[i])));
}

TEST(TableCalibration, NoisySurveyReportsResidualInMillimetresAndTheWorstPoint) {
  const TableCalibration truth = test::tilted_calibration();
  std::vector<SurveyPoint> points = survey_grid(truth, 0.5, 7);  // 0.5 px ~ 1.2 mm
  const CalibrationFit fit = fit_calibration(points);
  EXPECT_GT(fit.rms_residual_mm, 0.3);
  EXPECT_LT(fit.rms_residual_mm, 2.5);
  points[4].table_m.x += 0.05;  // a mis-surveyed mark, 50 mm off
  const CalibrationFit bad = fit_calibration(points);
  EXPECT_EQ(bad.worst_point, 4U);
  EXPECT_GT(bad.worst_residual_mm, 25.0);
  EXPECT_GE(bad.worst_residual_mm, bad.rms_residual_mm);
}

TEST(TableCalibration, RefusesTooFewOrCollinearPointsAndASingularHomography) {
  const std::vector<SurveyPoint> three = {{{0, 0}, {0, 0}}, {{1, 0}, {1, 0}}, {{0, 1}, {0, 1}}};
  EXPECT_THROW((void)fit_calibration(three), std::invalid_argument);
  const std::vector<SurveyPoint> collinear = {
      {{0, 0}, {0, 0}}, {{1, 0}, {1, 0}}, {{2, 0}, {2, 0}}, {{0, 1}, {0, 1}}};
  EXPECT_THROW((void)fit_calibration(collinear), std::invalid_argument);
  EXPECT_THROW(TableCalibration(cv::Matx33d::zeros()), std::invalid_argument);
  EXPECT_THROW(TableCalibration(cv::Matx33d::eye(), CameraIntrinsics{cv::Matx33d::eye(), {0.1, 0.0}}),
               std::invalid_argument);
}

}  // namespace
}  // namespace hilstation::vision
