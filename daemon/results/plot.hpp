#pragma once
// A small line-plot renderer on OpenCV drawing (cv::Mat, cv::imwrite PNG), for the figures a
// session writes into its run directory: stacked subplots sharing a time axis (attitude, wheels,
// SAFE errors) and x-y trajectories with equal axis scales. No user code, no Python.
//
//   Figure fig{.title = "RWA attitude", .subplots = {
//       {.title = "Euler angles", .y_label = "angle [deg]",
//        .series = {{.label = "x", .x = t, .y = ex}, {.label = "y", .x = t, .y = ey}},
//        .hlines = {-0.5, 0.5}}}};
//   write_figure_png(dir / "attitude.png", fig);
//
// Axes auto-scale: y to "nice" tick multiples (1, 2, 5 x 10^k) around the data and the reference
// lines, x tight to the data (shared by every time-series subplot when share_x). NaN or infinite
// samples break a line (gaps). Series with more points than pixels are reduced per pixel column to
// first/min/max/last, so spikes survive and a 1 kHz hour-long run draws quickly. Text uses OpenCV's
// Hershey fonts, which are ASCII only; a few common symbols (deg sign, Greek omega/sigma/rho/tau,
// +-) are spelled out.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

namespace hilstation::daemon {

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(const Rgb&, const Rgb&) = default;
};

// The default series colours, in order (matplotlib's tab10).
[[nodiscard]] Rgb palette_color(std::size_t index) noexcept;

struct Series {
  std::string label;         // legend entry; empty: no legend entry
  std::vector<double> x, y;  // same length (the shorter one bounds the series)
  std::optional<Rgb> color;  // default: palette_color(index in the subplot)
  int line_width_px = 2;
};

struct Subplot {
  std::string title;
  std::string y_label;  // with the unit, e.g. "angle [deg]"
  std::string x_label = "time [s]";
  std::vector<Series> series;
  std::vector<double> hlines;  // dashed horizontal reference lines, e.g. a +-0.5 deg band
  std::vector<double> vlines;  // dashed vertical markers, e.g. fault onsets
  std::string hlines_label;    // legend entry for the reference lines (empty: none)
  std::string vlines_label;    // legend entry for the markers (empty: none)
  std::optional<std::pair<double, double>> y_range;  // fixed y limits instead of auto-scaling
  bool equal_aspect = false;  // x-y plot (trajectory): one scale on both axes, own x range
};

struct Figure {
  std::string title;
  std::vector<Subplot> subplots;  // stacked top to bottom
  int width_px = 1200;
  int height_px = 0;    // 0: 300 px per subplot plus the title band
  bool share_x = true;  // one x range for all time-series subplots, x label under the last
};

// Axis limits and tick positions.
struct AxisTicks {
  double lo = 0.0;
  double hi = 1.0;
  double step = 0.2;
  std::vector<double> values;  // lo <= v <= hi, multiples of step
  int decimals = 1;            // digits after the point that show every tick exactly
};

// Loose labelling (Heckbert, Graphics Gems 1990): step = 1, 2 or 5 x 10^k giving about
// `target_ticks` ticks, limits widened to multiples of the step that contain [min, max].
// A degenerate or non-finite range is widened first.
[[nodiscard]] AxisTicks nice_ticks(double data_min, double data_max, int target_ticks = 6);
// Ticks for fixed limits: nice step, only the multiples of it inside [lo, hi].
[[nodiscard]] AxisTicks ticks_within(double lo, double hi, int target_ticks = 6);
// The label of one tick: fixed with ticks.decimals digits, or %.3g for very large/small values.
[[nodiscard]] std::string format_tick(double value, const AxisTicks& ticks);

// Draws the figure (BGR, 8 bit).
[[nodiscard]] cv::Mat render_figure(const Figure& figure);

// Renders and writes a PNG. False (with a reason in *error, if given) if the file cannot be
// written; never throws for a bad path.
bool write_figure_png(const std::filesystem::path& file, const Figure& figure,
                      std::string* error = nullptr);
bool write_figure_png(const std::filesystem::path& file, std::string title,
                      std::vector<Subplot> subplots, int width_px = 1200, int height_px = 0,
                      std::string* error = nullptr);

}  // namespace hilstation::daemon
