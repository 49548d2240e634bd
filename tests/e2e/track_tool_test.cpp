// `hilstation calibrate` and `hilstation track` as real processes: a survey of the nominal
// camera gives back its calibration, and tracking rendered PNG frames with it gives back the
// rendered poses, one JSON line per frame, with the reason when a frame has no pose.

#include <gtest/gtest.h>

#include <cstdio>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "support/scratch_dir.hpp"
#include "vision/synthetic_camera.hpp"

namespace hilstation {
namespace {

std::string run(const std::string& command, int& exit_code) {
  std::FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  EXPECT_NE(pipe, nullptr);
  std::string out;
  char buffer[4096];
  std::size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) out.append(buffer, n);
  exit_code = WEXITSTATUS(pclose(pipe));
  return out;
}

std::string survey_toml(const vision::TableCalibration& camera) {
  std::ostringstream out;
  out << std::setprecision(17);
  for (const cv::Point2d m : {cv::Point2d(-1.4, -0.9), cv::Point2d(1.4, -0.9), cv::Point2d(1.4, 0.9),
                              cv::Point2d(-1.4, 0.9), cv::Point2d(0.0, 0.0)}) {
    const cv::Point2d px = camera.to_pixel(m);
    out << "[[point]]\nu_px = " << px.x << "\nv_px = " << px.y << "\nx_m = " << m.x << "\ny_m = " << m.y << "\n";
  }
  return out.str();
}

TEST(TrackTool, CalibratesFromASurveyThenTracksRenderedFramesToTheirPoses) {
  const test::ScratchDir dir;
  const auto camera = vision::nominal_safe_calibration();
  int code = -1;
  const std::string calib = (dir / "calib.toml").string();
  const std::string fit = run(std::string(HILSTATION_BINARY) + " calibrate " +
                                  dir.write("survey.toml", survey_toml(camera)).string() + " --out " + calib,
                              code);
  ASSERT_EQ(code, 0) << fit;
  EXPECT_NE(fit.find("5 points: RMS residual 0.000 mm"), std::string::npos) << fit;

  const std::vector<vision::PlanarPose> poses = {{0.5, -0.3, 0.4}, {-1.2, 0.7, -2.9}, {0.0, 0.0, 0.0}};
  vision::SyntheticScene scene;
  scene.noise_sigma_DN = 3.0;
  scene.blur_length_px = 3.0;
  std::string frames;
  cv::Mat frame;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    scene.missing_led = i == 2 ? std::optional<std::size_t>(0) : std::nullopt;
    render_leds(camera, vision::default_led_marker(), poses[i], scene, frame);
    const std::string png = (dir / ("f" + std::to_string(i) + ".png")).string();
    ASSERT_TRUE(cv::imwrite(png, frame));
    frames += " " + png;
  }
  const std::string out = run(std::string(HILSTATION_BINARY) + " track --calib " + calib + " --marker " +
                                  HILSTATION_SOURCE_DIR + "/config/safe_marker.toml" + frames,
                              code);
  ASSERT_EQ(code, 0) << out;
  std::istringstream lines(out);
  std::string line;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    ASSERT_TRUE(std::getline(lines, line)) << out;
    const auto j = nlohmann::json::parse(line);
    EXPECT_EQ(j["frame"], i + 1);
    if (i == 2) {
      EXPECT_FALSE(j["ok"]);
      EXPECT_EQ(j["reason"], "too_few_leds");
      EXPECT_EQ(j["leds"], 0);
      continue;
    }
    EXPECT_TRUE(j["ok"]) << line;
    EXPECT_EQ(j["leds"], 3);
    EXPECT_NEAR(j["x_m"].get<double>(), poses[i].x_m, 0.003);
    EXPECT_NEAR(j["y_m"].get<double>(), poses[i].y_m, 0.003);
    EXPECT_NEAR(j["theta_rad"].get<double>(), poses[i].theta_rad, 0.01);
    EXPECT_GE(j["ms"].get<double>(), 0.0);
  }
}

TEST(TrackTool, UnreadableInputIsAPreciseError) {
  const test::ScratchDir dir;
  int code = 0;
  const auto junk = dir.write("junk.png", "not a picture");
  const std::string out = run(std::string(HILSTATION_BINARY) + " track --calib " + HILSTATION_SOURCE_DIR +
                                  "/config/safe_camera.toml " + junk.string(),
                              code);
  EXPECT_EQ(code, 1);
  EXPECT_NE(out.find(junk.string() + ": cannot read it as an image or a video"), std::string::npos) << out;
}

}  // namespace
}  // namespace hilstation
