// The vision files: shipped configs load, and every mistake is reported with its file and line.

#include "daemon/config/vision_config.hpp"

#include <gtest/gtest.h>

#include "daemon/config/rwa_config.hpp"
#include "support/scratch_dir.hpp"

namespace hilstation::daemon {
namespace {

const std::filesystem::path kConfig = std::filesystem::path(HILSTATION_SOURCE_DIR) / "config";

std::string error_of(const std::function<void()>& load) {
  try {
    load();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

void expect_has(const std::string& text, const std::string& part) {
  EXPECT_NE(text.find(part), std::string::npos) << text;
}

TEST(VisionConfig, ShippedCameraIsTheNominalCalibrationAndShippedMarkerTheDefault) {
  const auto loaded = load_table_calibration(kConfig / "safe_camera.toml");
  const auto nominal = vision::nominal_safe_calibration();
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(loaded.homography().val[i], nominal.homography().val[i], 1e-15);
  EXPECT_EQ(load_led_marker(kConfig / "safe_marker.toml").leds_body_m(),
            vision::default_led_marker().leds_body_m());
}

TEST(VisionConfig, CalibrationErrorsNameFileAndLine) {
  const test::ScratchDir dir;
  const auto bad = dir.write("cam.toml",
                             "homography = [[1, 0, 0],\n"
                             "  [0, 1],\n"
                             "  [0, 0, 1]]\n"
                             "distortion = [0.1, 0, 0, 0]\n"
                             "focal = 3\n");
  const std::string e = error_of([&] { (void)load_table_calibration(bad); });
  expect_has(e, "cam.toml:2: homography must be 3 rows of 3 numbers");
  expect_has(e, "cam.toml:4: camera_matrix and distortion go together");
  expect_has(e, "cam.toml:5: unknown key focal");
  const auto singular = dir.write("singular.toml", "\nhomography = [[1, 2, 0], [2, 4, 0], [0, 0, 0]]\n");
  expect_has(error_of([&] { (void)load_table_calibration(singular); }), "singular.toml:2: the homography is singular");
  const auto syntax = dir.write("syntax.toml", "homography = [[1, 0, 0]\n\nx = = 1\n");
  expect_has(error_of([&] { (void)load_table_calibration(syntax); }), "syntax.toml:");
}

TEST(VisionConfig, CalibrationWithLensLoads) {
  const test::ScratchDir dir;
  const auto path = dir.write("lens.toml",
                              "homography = [[0.0024, 0, -1.5], [0, -0.0024, 1.1], [0, 0, 1]]\n"
                              "camera_matrix = [[1100, 0, 640], [0, 1100, 480], [0, 0, 1]]\n"
                              "distortion = [-0.2, 0.05, 0, 0, 0.01]\n");
  const auto calibration = load_table_calibration(path);
  ASSERT_TRUE(calibration.intrinsics().has_value());
  EXPECT_EQ(calibration.intrinsics()->distortion.size(), 5U);
  EXPECT_EQ(calibration.intrinsics()->camera_matrix(0, 2), 640.0);
}

TEST(VisionConfig, MarkerErrorsNameFileAndLine) {
  const test::ScratchDir dir;
  const auto typo = dir.write("m.toml", "[[led]]\nx_m = 0.1\ny = 0\n[[led]]\nx_m = -0.1\ny_m = 0\n");
  const std::string e = error_of([&] { (void)load_led_marker(typo); });
  expect_has(e, "m.toml:3: unknown key led.y");
  expect_has(e, "m.toml:1: led 1 has no y_m");
  const auto line = dir.write("line.toml",
                              "[[led]]\nx_m = 0.1\ny_m = 0\n[[led]]\nx_m = 0\ny_m = 0\n[[led]]\nx_m = -0.1\ny_m = 0\n");
  expect_has(error_of([&] { (void)load_led_marker(line); }), "line.toml:1: the LEDs lie on one line");
}

TEST(VisionConfig, SurveyNeedsFourCompletePointsAndCalibrationTomlReadsBack) {
  const test::ScratchDir dir;
  const auto three = dir.write("s.toml",
                               "[[point]]\nu_px = 1\nv_px = 2\nx_m = 0\ny_m = 0\n"
                               "[[point]]\nu_px = 100\nv_px = 2\nx_m = 1\ny_m = 0\n"
                               "[[point]]\nu_px = 1\nv_px = 200\nx_m = 0\ny_m = \"one\"\n");
  const std::string e = error_of([&] { (void)load_survey(three); });
  expect_has(e, "s.toml:15: point 3.y_m must be a finite number");
  expect_has(e, "at least 4 points, got 3");

  const auto truth = vision::nominal_safe_calibration();
  std::vector<vision::SurveyPoint> points;
  for (const cv::Point2d m : {cv::Point2d(-1, -0.5), cv::Point2d(1.2, -0.7), cv::Point2d(1, 0.8), cv::Point2d(-1.3, 0.9)}) {
    points.push_back({truth.to_pixel(m), m});
  }
  const auto written = dir.write("calib.toml", calibration_toml(vision::fit_calibration(points)));
  const auto back = load_table_calibration(written);
  const cv::Point2d p = back.to_table_m(truth.to_pixel({0.25, -0.4}));
  EXPECT_NEAR(p.x, 0.25, 1e-9);
  EXPECT_NEAR(p.y, -0.4, 1e-9);
}

}  // namespace
}  // namespace hilstation::daemon
