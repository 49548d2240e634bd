#include "daemon/results/plot.hpp"

#include <gtest/gtest.h>


#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "daemon/session/rwa/rwa_plots.hpp"
#include "daemon/session/rwa/rwa_telemetry.hpp"

#include "support/scratch_dir.hpp"

namespace hilstation::daemon {
namespace {

// Set HILSTATION_KEEP_PLOTS=DIR to keep the figures for looking at them.
void keep(const std::filesystem::path& file) {
  if (const char* dir = std::getenv("HILSTATION_KEEP_PLOTS")) {
    std::filesystem::copy_file(file, std::filesystem::path(dir) / file.filename(),
                               std::filesystem::copy_options::overwrite_existing);
  }
}

// Pixels of exactly this colour.
int count_color(const cv::Mat& img, Rgb c, cv::Rect roi = {}) {
  const cv::Mat view = roi.area() > 0 ? img(roi) : img;
  int n = 0;
  for (int r = 0; r < view.rows; ++r) {
    for (int col = 0; col < view.cols; ++col) {
      const auto& p = view.at<cv::Vec3b>(r, col);
      n += (p[2] == c.r && p[1] == c.g && p[0] == c.b) ? 1 : 0;
    }
  }
  return n;
}

Series sine(std::string label, double amplitude, double phase) {
  Series s;
  s.label = std::move(label);
  for (int i = 0; i <= 500; ++i) {
    const double t = i * 0.1;
    s.x.push_back(t);
    s.y.push_back(amplitude * std::sin(0.3 * t + phase));
  }
  return s;
}

TEST(NiceTicks, PicksOneTwoFiveStepsAndWidensToMultiples) {
  const AxisTicks a = nice_ticks(0.0, 9.3, 6);
  EXPECT_DOUBLE_EQ(a.step, 2.0);
  EXPECT_DOUBLE_EQ(a.lo, 0.0);
  EXPECT_DOUBLE_EQ(a.hi, 10.0);
  EXPECT_EQ(a.values, (std::vector<double>{0, 2, 4, 6, 8, 10}));
  EXPECT_EQ(a.decimals, 0);

  const AxisTicks b = nice_ticks(-0.37, 0.52, 6);
  EXPECT_DOUBLE_EQ(b.step, 0.2);
  EXPECT_NEAR(b.lo, -0.4, 1e-15);
  EXPECT_NEAR(b.hi, 0.6, 1e-15);
  ASSERT_EQ(b.values.size(), 6U);
  EXPECT_EQ(b.values[2], 0.0);  // an exact zero, not -5.55e-17
  EXPECT_EQ(b.decimals, 1);
  EXPECT_EQ(format_tick(b.values[0], b), "-0.4");
  EXPECT_EQ(format_tick(b.values[2], b), "0.0");

  const AxisTicks c = nice_ticks(1234.0, 5678.0, 5);
  EXPECT_DOUBLE_EQ(c.step, 1000.0);
  EXPECT_DOUBLE_EQ(c.lo, 1000.0);
  EXPECT_DOUBLE_EQ(c.hi, 6000.0);
  EXPECT_EQ(format_tick(3000.0, c), "3000");

  const AxisTicks d = nice_ticks(0.0, 0.0042, 5);
  EXPECT_DOUBLE_EQ(d.step, 0.001);
  EXPECT_EQ(d.decimals, 3);
  EXPECT_EQ(format_tick(d.values[1], d), "0.001");
}

TEST(NiceTicks, WidensDegenerateAndNonFiniteRanges) {
  const AxisTicks flat = nice_ticks(5.0, 5.0);
  EXPECT_LT(flat.lo, 5.0);
  EXPECT_GT(flat.hi, 5.0);
  EXPECT_GE(flat.values.size(), 2U);
  const AxisTicks zero = nice_ticks(0.0, 0.0);
  EXPECT_LE(zero.lo, -1.0);
  EXPECT_GE(zero.hi, 1.0);
  const AxisTicks nan =
      nice_ticks(std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity());
  EXPECT_DOUBLE_EQ(nan.lo, 0.0);
  EXPECT_DOUBLE_EQ(nan.hi, 1.0);
}

TEST(NiceTicks, TicksWithinFixedLimitsStayInside) {
  const AxisTicks t = ticks_within(0.3, 47.0, 6);
  EXPECT_DOUBLE_EQ(t.lo, 0.3);
  EXPECT_DOUBLE_EQ(t.hi, 47.0);
  EXPECT_DOUBLE_EQ(t.step, 10.0);
  EXPECT_EQ(t.values, (std::vector<double>{10, 20, 30, 40}));
}

TEST(Plot, WritesAStackedFigureWithEverySeriesColour) {
  test::ScratchDir dir("plot_test");
  Subplot top;
  top.title = "Euler angles";
  top.y_label = "angle [deg]";
  top.series = {sine("x", 10.0, 0.0), sine("y", 5.0, 1.0), sine("z", 2.0, 2.0)};
  top.hlines = {-0.5, 0.5};
  top.vlines = {20.0};
  Subplot bottom;
  bottom.title = "rho";
  bottom.y_label = "rho";
  Series rho = sine("rho", 1.0, 0.5);
  rho.y[100] = std::numeric_limits<double>::quiet_NaN();  // a gap
  rho.color = Rgb{10, 20, 30};
  bottom.series = {rho};

  const auto file = dir / "figure.png";
  std::string error;
  ASSERT_TRUE(write_figure_png(file, "Test figure", {top, bottom}, 900, 700, &error)) << error;
  const cv::Mat img = cv::imread(file.string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 900);
  EXPECT_EQ(img.rows, 700);
  // Each series' colour appears, in its own subplot's half of the figure.
  const cv::Rect top_half(0, 0, 900, 350), bottom_half(0, 350, 900, 350);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_GT(count_color(img, palette_color(k), top_half), 100) << "series " << k;
  }
  EXPECT_GT(count_color(img, Rgb{10, 20, 30}, bottom_half), 100);
  EXPECT_EQ(count_color(img, Rgb{10, 20, 30}, top_half), 0);
  keep(file);
}

TEST(Plot, DrawsATrajectoryWithEqualAxisScale) {
  Subplot xy;
  xy.title = "trajectory";
  xy.y_label = "y [m]";
  xy.x_label = "x [m]";
  xy.equal_aspect = true;
  Series circle;
  circle.label = "platform";
  for (int i = 0; i <= 360; ++i) {
    circle.x.push_back(1.5 + std::cos(i * M_PI / 180.0));
    circle.y.push_back(1.0 + std::sin(i * M_PI / 180.0));
  }
  xy.series = {circle};
  Figure fig;
  fig.title = "SAFE";
  fig.subplots = {xy};
  fig.width_px = 1000;
  fig.height_px = 500;
  const cv::Mat img = render_figure(fig);
  {
    test::ScratchDir dir("plot_test");
    ASSERT_TRUE(cv::imwrite((dir / "trajectory.png").string(), img));
    keep(dir / "trajectory.png");
  }
  // The unit circle must come out round: its bounding box of series pixels is square.
  const Rgb c = palette_color(0);
  int x0 = img.cols, x1 = -1, y0 = img.rows, y1 = -1;
  for (int r = 0; r < img.rows; ++r) {
    for (int col = 0; col < img.cols - 200; ++col) {  // leave out the legend sample
      const auto& p = img.at<cv::Vec3b>(r, col);
      if (p[2] == c.r && p[1] == c.g && p[0] == c.b) {
        x0 = std::min(x0, col);
        x1 = std::max(x1, col);
        y0 = std::min(y0, r);
        y1 = std::max(y1, r);
      }
    }
  }
  ASSERT_GT(x1, x0);
  EXPECT_NEAR(x1 - x0, y1 - y0, 3);
}

// Markers without a line (a campaign's envelope): each point is drawn where it lies, nothing in
// between; a categorical axis spans the categories whatever the data.
TEST(Plot, DrawsMarkersWithoutALineAndACategoricalAxis) {
  Subplot sp;
  sp.title = "scatter";
  sp.x_categories = {"a", "b", "c"};
  sp.y_range = std::pair{0.0, 1.0};
  Series pass;
  pass.label = "pass";
  pass.color = Rgb{0, 200, 0};
  pass.line_width_px = 0;
  pass.marker = Marker::Circle;
  pass.x = {1.0, 3.0};
  pass.y = {0.5, 0.5};
  sp.series = {pass};
  Figure fig;
  fig.subplots = {sp};
  fig.share_x = false;
  fig.width_px = 900;
  fig.height_px = 400;
  const cv::Mat img = render_figure(fig);
  ASSERT_FALSE(img.empty());
  // Two markers, left and right of the middle; nothing of the colour in the middle third.
  const int w = img.cols - 200;  // leave out the legend
  EXPECT_GT(count_color(img, Rgb{0, 200, 0}, cv::Rect(0, 0, w / 3, img.rows)), 5);
  EXPECT_EQ(count_color(img, Rgb{0, 200, 0}, cv::Rect(w / 3 + 20, 0, w / 3 - 40, img.rows)), 0);
  EXPECT_GT(count_color(img, Rgb{0, 200, 0}, cv::Rect(2 * w / 3, 0, w / 3, img.rows)), 5);
}

TEST(Plot, ReportsAnUnwritablePath) {
  std::string error;
  Figure fig;
  fig.subplots.resize(1);
  EXPECT_FALSE(write_figure_png("/nonexistent-dir/x.png", fig, &error));
  EXPECT_NE(error.find("/nonexistent-dir/x.png"), std::string::npos);
}

TEST(RwaPlots, WritesAttitudeAndWheelFigures) {
  test::ScratchDir dir("plot_test");
  std::vector<RwaTelemetry> records;
  for (int i = 0; i <= 2000; ++i) {
    RwaTelemetry r;
    r.t_s = i * 0.05;
    const double decay = std::exp(-r.t_s / 15.0);
    r.euler321_deg = {30.0 * decay * std::cos(r.t_s / 5.0), -20.0 * decay, 10.0 * decay};
    r.omega_e_B_rad_s = {-0.03 * decay, 0.02 * decay, -0.01 * decay};
    r.torque_B_Nm = {0.002 * decay, -0.001 * decay, 0.0005};
    r.rho = 0.1 + 0.4 * (1.0 - decay);
    r.wheel_count = 4;
    for (std::size_t w = 0; w < 4; ++w) {
      r.wheel_speed_rad_s[w] = 50.0 * static_cast<double>(w + 1) * (1.0 - decay);
      r.voltage_cmd_V[w] = std::clamp(9.0 * decay * (w % 2 == 0 ? 1.0 : -1.0), -8.0, 8.0);
      r.reaction_torque_Nm[w] = 0.004 * decay * (static_cast<double>(w) - 1.5);
    }
    r.fault_flags = r.t_s >= 40.0 ? 1u : 0u;
    records.push_back(r);
  }
  const RwaPlotsResult result = write_rwa_plots(dir.path(), records, "lab", "rwa_pyramid");
  ASSERT_TRUE(result.ok()) << result.errors.front();
  ASSERT_EQ(result.written.size(), 2U);
  for (const char* name : {"attitude.png", "wheels.png"}) {
    const cv::Mat img = cv::imread((dir / name).string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(img.empty()) << name;
    EXPECT_EQ(img.cols, 1400);
    for (std::size_t k = 0; k < 3; ++k) {
      EXPECT_GT(count_color(img, palette_color(k)), 100) << name << " series " << k;
    }
  }
  keep(dir / "attitude.png");
  keep(dir / "wheels.png");
}

}  // namespace
}  // namespace hilstation::daemon
