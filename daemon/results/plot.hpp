#pragma once
// A small line-plot renderer on OpenCV drawing (cv::Mat, cv::imwrite PNG), for the figures a
// session writes into its run directory: stacked subplots sharing a time axis (attitude, wheels,
// SAFE errors) and x-y trajectories with equal axis scales. No user code, no Python.
//
//   Figure fig{.title = "RWA attitude", .subplots = {
//       {.title = "Euler angles", .y_label = "angle [°]",
//        .series = {{.label = "x", .x = t, .y = ex}, {.label = "y", .x = t, .y = ey}},
//        .hlines = {-0.5, 0.5}}}};
//   write_figure_png(dir / "attitude.png", fig);
//
// Axes auto-scale: y to "nice" tick multiples (1, 2, 5 x 10^k) around the data and the reference
// lines, x tight to the data (shared by every time-series subplot when share_x). NaN or infinite
// samples break a line (gaps). Series with more points than pixels are reduced per pixel column to
// first/min/max/last, so spikes survive and a 1 kHz hour-long run draws quickly. Text is UTF-8
// (daemon/results/plot_text.hpp): labels write their units as they are, "angle [°]", "J [m²/s³]".

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "daemon/results/plot_ticks.hpp"

namespace hilstation::daemon {

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(const Rgb&, const Rgb&) = default;
};

// The default series colours, in order (matplotlib's tab10).
[[nodiscard]] Rgb palette_color(std::size_t index) noexcept;

// A mark at every sample (scatter plots: one case of a campaign per point).
enum class Marker { None, Circle, Cross };

struct Series {
  std::string label;         // legend entry; empty: no legend entry
  std::vector<double> x, y;  // same length (the shorter one bounds the series)
  std::optional<Rgb> color;  // default: palette_color(index in the subplot)
  int line_width_px = 2;     // 0: no line (markers only)
  Marker marker = Marker::None;
};

struct Subplot {
  std::string title;
  std::string y_label;  // with the unit, e.g. "angle [°]"
  std::string x_label = "time [s]";
  std::vector<Series> series;
  std::vector<double> hlines;  // dashed horizontal reference lines, e.g. a +-0.5 deg band
  std::vector<double> vlines;  // dashed vertical markers, e.g. fault onsets
  std::string hlines_label;    // legend entry for the reference lines (empty: none)
  std::string vlines_label;    // legend entry for the markers (empty: none)
  std::optional<std::pair<double, double>> y_range;  // fixed y limits instead of auto-scaling
  std::optional<std::pair<double, double>> x_range;  // fixed x limits (a subplot of its own x)
  bool equal_aspect = false;  // x-y plot (trajectory): one scale on both axes, own x range
  // Categorical x axis: category k (0-based) sits at x = k + 1 and is labelled with its name
  // (a pass rate per stratum); the series then give x in those positions.
  std::vector<std::string> x_categories;
};

struct Figure {
  std::string title;
  std::vector<Subplot> subplots;  // stacked top to bottom
  int width_px = 1200;
  int height_px = 0;    // 0: 300 px per subplot plus the title band
  bool share_x = true;  // one x range for all time-series subplots, x label under the last
};

// Draws the figure (BGR, 8 bit). Throws std::runtime_error when the font cannot be loaded.
[[nodiscard]] cv::Mat render_figure(const Figure& figure);

// Renders and writes a PNG. False (with a reason in *error, if given) if the file cannot be
// written; never throws for a bad path.
bool write_figure_png(const std::filesystem::path& file, const Figure& figure,
                      std::string* error = nullptr);
bool write_figure_png(const std::filesystem::path& file, std::string title,
                      std::vector<Subplot> subplots, int width_px = 1200, int height_px = 0,
                      std::string* error = nullptr);

}  // namespace hilstation::daemon
