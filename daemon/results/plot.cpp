#include "daemon/results/plot.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "daemon/results/plot_text.hpp"

namespace hilstation::daemon {
namespace {

using Align = PlotText::Align;

// Font heights in pixels.
constexpr int kTickText = 13;
constexpr int kLabelText = 14;
constexpr int kSubtitleText = 15;
constexpr int kTitleText = 19;
constexpr int kShift = 4;  // sub-pixel bits for line coordinates
constexpr double kShiftScale = 1 << kShift;

const cv::Scalar kBlack{0, 0, 0};
const cv::Scalar kText{30, 30, 30};
const cv::Scalar kGrid{228, 228, 228};
const cv::Scalar kReference{90, 90, 90};
const cv::Scalar kMarker{60, 60, 200};  // BGR: a muted red for vertical markers
const cv::Scalar kWhite{255, 255, 255};

cv::Scalar to_bgr(Rgb c) { return {double(c.b), double(c.g), double(c.r)}; }

void dashed_line(cv::Mat& img, cv::Point2d a, cv::Point2d b, const cv::Scalar& color) {
  constexpr double kOn = 7.0, kOff = 5.0;
  const cv::Point2d d = b - a;
  const double len = std::hypot(d.x, d.y);
  if (len <= 0.0) {
    return;
  }
  const cv::Point2d u = d * (1.0 / len);
  for (double s = 0.0; s < len; s += kOn + kOff) {
    const cv::Point2d p = a + u * s;
    const cv::Point2d q = a + u * std::min(s + kOn, len);
    cv::line(img, p, q, color, 1, cv::LINE_AA);
  }
}

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    if (std::isfinite(v)) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  [[nodiscard]] bool empty() const { return !(lo <= hi); }
};

Range x_range_of(const Subplot& sp) {
  Range r;
  for (const auto& s : sp.series) {
    const std::size_t n = std::min(s.x.size(), s.y.size());
    for (std::size_t i = 0; i < n; ++i) {
      if (std::isfinite(s.y[i])) {
        r.add(s.x[i]);
      }
    }
  }
  return r;
}

Range y_range_of(const Subplot& sp) {
  Range r;
  for (const auto& s : sp.series) {
    const std::size_t n = std::min(s.x.size(), s.y.size());
    for (std::size_t i = 0; i < n; ++i) {
      if (std::isfinite(s.x[i])) {
        r.add(s.y[i]);
      }
    }
  }
  for (const double h : sp.hlines) {
    r.add(h);
  }
  return r;
}

// Maps data to pixel coordinates of the plot rectangle.
struct Mapper {
  cv::Rect area;
  AxisTicks x, y;
  [[nodiscard]] double px(double v) const {
    return area.x + (v - x.lo) / (x.hi - x.lo) * (area.width - 1);
  }
  [[nodiscard]] double py(double v) const {
    return area.y + (y.hi - v) / (y.hi - y.lo) * (area.height - 1);
  }
};

cv::Point fixed_point(double px, double py) {
  constexpr double kLimit = 1e6;  // keep far-off points representable after the shift
  return {static_cast<int>(std::lround(std::clamp(px, -kLimit, kLimit) * kShiftScale)),
          static_cast<int>(std::lround(std::clamp(py, -kLimit, kLimit) * kShiftScale))};
}

// One series as polylines in pixel space: NaN gaps split it, points falling into the same pixel
// column collapse to first / min / max / last (in sample order).
std::vector<std::vector<cv::Point>> series_polylines(const Series& s, const Mapper& m) {
  std::vector<std::vector<cv::Point>> lines;
  std::vector<cv::Point> current;
  const std::size_t n = std::min(s.x.size(), s.y.size());

  struct Column {
    long col = 0;
    cv::Point2d first, last, min, max;
    std::size_t imin = 0, imax = 0;
    bool open = false;
  } c;
  const auto flush_column = [&] {
    if (!c.open) {
      return;
    }
    current.push_back(fixed_point(c.first.x, c.first.y));
    const bool min_first = c.imin <= c.imax;
    const cv::Point2d a = min_first ? c.min : c.max;
    const cv::Point2d b = min_first ? c.max : c.min;
    for (const cv::Point2d& p : {a, b, c.last}) {
      const cv::Point fp = fixed_point(p.x, p.y);
      if (fp != current.back()) {
        current.push_back(fp);
      }
    }
    c.open = false;
  };
  const auto end_line = [&] {
    flush_column();
    if (current.size() == 1) {
      current.push_back(current.back());  // an isolated sample still shows as a dot
    }
    if (!current.empty()) {
      lines.push_back(std::move(current));
    }
    current.clear();
  };

  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) {
      end_line();
      continue;
    }
    const cv::Point2d p{m.px(s.x[i]), m.py(s.y[i])};
    const long col = std::lround(std::clamp(p.x, -1e6, 1e6));
    if (c.open && col == c.col) {
      c.last = p;
      if (p.y < c.min.y) {
        c.min = p;
        c.imin = i;
      }
      if (p.y > c.max.y) {
        c.max = p;
        c.imax = i;
      }
      continue;
    }
    flush_column();
    c = Column{
        .col = col, .first = p, .last = p, .min = p, .max = p, .imin = i, .imax = i, .open = true};
  }
  end_line();
  return lines;
}

struct Layout {
  int left = 0;   // x of the plot areas
  int right = 0;  // x one past the plot areas
  int legend_x = 0;
};

// One subplot's axes: y from its data (or its fixed range), x shared, its own, or one scale with
// y for a trajectory.
Mapper axes_of(const Subplot& sp, const cv::Rect& area, const AxisTicks* shared_x) {
  Mapper m;
  const Range xr = x_range_of(sp);
  const Range yr = y_range_of(sp);
  if (sp.y_range) {
    const auto [lo, hi] = sane_range(sp.y_range->first, sp.y_range->second);
    m.y = ticks_within(lo, hi, std::max(3, area.height / 45));
  } else {
    m.y = nice_ticks(yr.lo, yr.hi, std::max(3, area.height / 45));
  }
  if (sp.equal_aspect) {
    const auto [xlo, xhi] = sane_range(xr.empty() ? 0.0 : xr.lo, xr.empty() ? 1.0 : xr.hi);
    const auto [ylo0, yhi0] = sane_range(yr.empty() ? 0.0 : yr.lo, yr.empty() ? 1.0 : yr.hi);
    // 5 % margins, then one scale (px per unit) on both axes, centred.
    const double xpad = (xhi - xlo) * 0.05, ypad = (yhi0 - ylo0) * 0.05;
    const double xs = (xhi - xlo + 2 * xpad), ys = (yhi0 - ylo0 + 2 * ypad);
    const double scale = std::min((area.width - 1) / xs, (area.height - 1) / ys);
    const double xw = (area.width - 1) / scale, yw = (area.height - 1) / scale;
    const double xc = 0.5 * (xlo + xhi), yc = 0.5 * (ylo0 + yhi0);
    const int target = std::max(3, std::min(area.width / 90, area.height / 45));
    m.x = ticks_within(xc - xw / 2, xc + xw / 2, target);
    m.y = ticks_within(yc - yw / 2, yc + yw / 2, target);
    // Same step on both axes, so a grid square is a square.
    const double step = std::max(m.x.step, m.y.step);
    m.x.step = m.y.step = step;
    m.x.values = tick_values(m.x.lo, m.x.hi, step);
    m.y.values = tick_values(m.y.lo, m.y.hi, step);
    m.x.decimals = m.y.decimals = decimals_for(step);
  } else if (!sp.x_categories.empty()) {
    const auto k = static_cast<double>(sp.x_categories.size());
    m.x = AxisTicks{.lo = 0.5, .hi = k + 0.5, .step = 1.0, .values = tick_values(1.0, k, 1.0)};
  } else if (shared_x != nullptr) {
    m.x = *shared_x;
  } else if (sp.x_range) {
    const auto [lo, hi] = sane_range(sp.x_range->first, sp.x_range->second);
    m.x = ticks_within(lo, hi, std::max(3, area.width / 90));
  } else {
    const auto [lo, hi] = sane_range(xr.empty() ? 0.0 : xr.lo, xr.empty() ? 1.0 : xr.hi);
    m.x = ticks_within(lo, hi, std::max(3, area.width / 90));
  }
  m.area = area;
  return m;
}

void draw_grid(cv::Mat& img, const PlotText& text, const Mapper& m,
               const std::vector<std::string>& x_categories) {
  const cv::Rect& area = m.area;
  for (std::size_t i = 0; i < m.x.values.size(); ++i) {
    const double v = m.x.values[i];
    const double px = m.px(v);
    cv::line(img, cv::Point2d(px, area.y), cv::Point2d(px, area.y + area.height - 1), kGrid, 1);
    text.put(img, x_categories.empty() ? format_tick(v, m.x) : x_categories.at(i),
             {static_cast<int>(std::lround(px)), area.br().y + 11}, kTickText, Align::Center, kText);
  }
  for (const double v : m.y.values) {
    const double py = m.py(v);
    cv::line(img, cv::Point2d(area.x, py), cv::Point2d(area.x + area.width - 1, py), kGrid, 1);
    text.put(img, format_tick(v, m.y), {area.x - 6, static_cast<int>(std::lround(py))}, kTickText,
             Align::Right, kText);
  }
  if (m.y.lo < 0.0 && m.y.hi > 0.0) {  // the zero line a little darker
    const double py = m.py(0.0);
    cv::line(img, cv::Point2d(area.x, py), cv::Point2d(area.x + area.width - 1, py),
             cv::Scalar(190, 190, 190), 1);
  }
}

void draw_references(cv::Mat& img, const Subplot& sp, const Mapper& m) {
  const cv::Rect& area = m.area;
  for (const double h : sp.hlines) {
    if (std::isfinite(h) && h >= m.y.lo && h <= m.y.hi) {
      const double py = m.py(h);
      dashed_line(img, {double(area.x), py}, {double(area.x + area.width - 1), py}, kReference);
    }
  }
  for (const double v : sp.vlines) {
    if (std::isfinite(v) && v >= m.x.lo && v <= m.x.hi) {
      const double px = m.px(v);
      dashed_line(img, {px, double(area.y)}, {px, double(area.y + area.height - 1)}, kMarker);
    }
  }
}

void draw_marker(cv::Mat& img, Marker marker, cv::Point2d at, const cv::Scalar& color) {
  constexpr double kHalf = 4.0;
  if (marker == Marker::Circle) {
    cv::circle(img, fixed_point(at.x, at.y), static_cast<int>(kHalf * kShiftScale), color, 2,
               cv::LINE_AA, kShift);
  } else if (marker == Marker::Cross) {
    for (const double side : {-1.0, 1.0}) {
      cv::line(img, fixed_point(at.x - kHalf, at.y - side * kHalf),
               fixed_point(at.x + kHalf, at.y + side * kHalf), color, 2, cv::LINE_AA, kShift);
    }
  }
}

bool draw_markers(cv::Mat& img, const Series& s, const Mapper& m, const cv::Scalar& color) {
  bool any = false;
  const std::size_t n = std::min(s.x.size(), s.y.size());
  for (std::size_t i = 0; i < n; ++i) {
    if (std::isfinite(s.x[i]) && std::isfinite(s.y[i])) {
      draw_marker(img, s.marker, {m.px(s.x[i]), m.py(s.y[i])}, color);
      any = true;
    }
  }
  return any;
}

// The series, clipped to the plot area; false when none has a drawable point.
bool draw_series(cv::Mat& img, const Subplot& sp, const Mapper& m) {
  cv::Mat clip = img(m.area);
  Mapper local = m;
  local.area = cv::Rect(0, 0, m.area.width, m.area.height);
  bool any_data = false;
  for (std::size_t k = 0; k < sp.series.size(); ++k) {
    const Series& s = sp.series[k];
    const cv::Scalar color = to_bgr(s.color.value_or(palette_color(k)));
    if (s.marker != Marker::None && draw_markers(clip, s, local, color)) any_data = true;
    if (s.line_width_px <= 0) continue;
    for (const auto& line : series_polylines(s, local)) {
      any_data = true;
      cv::polylines(clip, line, false, color, s.line_width_px, cv::LINE_AA, kShift);
    }
  }
  return any_data;
}

// Legend entries right of the area: the series, then the dashed reference lines and markers.
void draw_legend(cv::Mat& img, const PlotText& text, const Subplot& sp, const Layout& layout,
                 int top) {
  int ly = top + 10;
  for (std::size_t k = 0; k < sp.series.size(); ++k) {
    const Series& s = sp.series[k];
    if (s.label.empty()) {
      continue;
    }
    const cv::Scalar color = to_bgr(s.color.value_or(palette_color(k)));
    if (s.line_width_px > 0) {
      cv::line(img, {layout.legend_x, ly}, {layout.legend_x + 22, ly}, color,
               std::max(2, s.line_width_px), cv::LINE_AA);
    }
    draw_marker(img, s.marker, {layout.legend_x + 11.0, double(ly)}, color);
    text.put(img, s.label, {layout.legend_x + 28, ly}, kLabelText, Align::Left, kText);
    ly += 20;
  }
  const auto dashed_entry = [&](const std::string& label, const cv::Scalar& color, bool show) {
    if (label.empty() || !show) {
      return;
    }
    dashed_line(img, {double(layout.legend_x), double(ly)},
                {double(layout.legend_x + 22), double(ly)}, color);
    text.put(img, label, {layout.legend_x + 28, ly}, kLabelText, Align::Left, kText);
    ly += 20;
  };
  dashed_entry(sp.hlines_label, kReference, !sp.hlines.empty());
  dashed_entry(sp.vlines_label, kMarker, !sp.vlines.empty());
}

void draw_subplot(cv::Mat& img, const PlotText& text, const Subplot& sp, cv::Rect slot,
                  const Layout& layout, const AxisTicks* shared_x, bool draw_x_label) {
  constexpr int kTitleBand = 34;
  constexpr int kTickBand = 22;
  constexpr int kXLabelBand = 22;
  const int bottom = kTickBand + (draw_x_label ? kXLabelBand : 4);
  const cv::Rect area(layout.left, slot.y + kTitleBand, layout.right - layout.left,
                      slot.height - kTitleBand - bottom);
  if (area.width < 10 || area.height < 10) {
    return;
  }
  const Mapper m = axes_of(sp, area, shared_x);
  text.put(img, sp.title, {area.x + area.width / 2, slot.y + kTitleBand / 2 + 3}, kSubtitleText,
           Align::Center, kText);
  draw_grid(img, text, m, sp.x_categories);
  draw_references(img, sp, m);
  if (!draw_series(img, sp, m)) {
    text.put(img, "no data", {area.x + area.width / 2, area.y + area.height / 2}, kLabelText,
             Align::Center, kReference);
  }
  cv::rectangle(img, area, kBlack, 1);
  text.put_vertical(img, sp.y_label, {slot.x + 14, area.y + area.height / 2}, kLabelText, kText);
  if (draw_x_label) {
    text.put(img, sp.x_label, {area.x + area.width / 2, area.br().y + kTickBand + 12}, kLabelText,
             Align::Center, kText);
  }
  draw_legend(img, text, sp, layout, area.y);
}

// Margins: y label + widest y tick label on the left, widest legend entry on the right. The y
// tick labels are estimated from each subplot's auto limits.
Layout layout_of(const Figure& figure, const PlotText& text, int width) {
  int tick_w = 0;
  int legend_w = 0;
  for (const auto& sp : figure.subplots) {
    const Range yr = y_range_of(sp);
    const AxisTicks yt =
        sp.y_range ? ticks_within(sp.y_range->first, sp.y_range->second) : nice_ticks(yr.lo, yr.hi);
    for (const double v : yt.values) {
      tick_w = std::max(tick_w, text.size(format_tick(v, yt), kTickText).width);
    }
    for (const auto& s : sp.series) {
      if (!s.label.empty()) legend_w = std::max(legend_w, 28 + text.size(s.label, kLabelText).width);
    }
    for (const std::string* label : {&sp.hlines_label, &sp.vlines_label}) {
      if (!label->empty()) legend_w = std::max(legend_w, 28 + text.size(*label, kLabelText).width);
    }
  }
  Layout layout;
  layout.left = 30 + tick_w + 10;
  layout.right = width - (legend_w > 0 ? legend_w + 30 : 24);
  layout.legend_x = layout.right + 14;
  return layout;
}

}  // namespace

Rgb palette_color(std::size_t index) noexcept {
  static constexpr std::array<Rgb, 10> kTab10{{
      {31, 119, 180},
      {255, 127, 14},
      {44, 160, 44},
      {214, 39, 40},
      {148, 103, 189},
      {140, 86, 75},
      {227, 119, 194},
      {127, 127, 127},
      {188, 189, 34},
      {23, 190, 207},
  }};
  return kTab10[index % kTab10.size()];
}

cv::Mat render_figure(const Figure& figure) {
  const PlotText text;
  const int n = static_cast<int>(figure.subplots.size());
  const int title_band = figure.title.empty() ? 8 : 44;
  const int width = std::max(200, figure.width_px);
  const int height =
      std::max(100, figure.height_px > 0 ? figure.height_px : title_band + 300 * std::max(1, n));
  cv::Mat img(height, width, CV_8UC3, kWhite);
  text.put(img, figure.title, {width / 2, title_band / 2 + 2}, kTitleText, Align::Center, kBlack);
  if (n == 0) {
    return img;
  }

  // Shared x axis over every time-series subplot.
  Range shared;
  for (const auto& sp : figure.subplots) {
    if (!sp.equal_aspect) {
      const Range r = x_range_of(sp);
      shared.add(r.lo);
      shared.add(r.hi);
    }
  }
  const auto [xlo, xhi] =
      sane_range(shared.empty() ? 0.0 : shared.lo, shared.empty() ? 1.0 : shared.hi);
  const Layout layout = layout_of(figure, text, width);
  const int slot_h = (height - title_band) / n;
  const int shared_target = std::max(3, (layout.right - layout.left) / 90);
  const AxisTicks shared_x = ticks_within(xlo, xhi, shared_target);
  for (int i = 0; i < n; ++i) {
    const Subplot& sp = figure.subplots[static_cast<std::size_t>(i)];
    const cv::Rect slot(0, title_band + i * slot_h, width, slot_h);
    const bool last = i == n - 1;
    const bool use_shared = figure.share_x && !sp.equal_aspect;
    draw_subplot(img, text, sp, slot, layout, use_shared ? &shared_x : nullptr, !use_shared || last);
  }
  return img;
}

bool write_figure_png(const std::filesystem::path& file, const Figure& figure, std::string* error) {
  try {
    const cv::Mat img = render_figure(figure);
    if (cv::imwrite(file.string(), img)) {
      return true;
    }
    if (error != nullptr) {
      *error = "cannot write '" + file.string() + "'";
    }
  } catch (const std::exception& e) {  // cv::Exception, or the font that would not load
    if (error != nullptr) {
      *error = "cannot write '" + file.string() + "': " + e.what();
    }
  }
  return false;
}

bool write_figure_png(const std::filesystem::path& file, std::string title,
                      std::vector<Subplot> subplots, int width_px, int height_px,
                      std::string* error) {
  Figure figure;
  figure.title = std::move(title);
  figure.subplots = std::move(subplots);
  figure.width_px = width_px;
  figure.height_px = height_px;
  return write_figure_png(file, figure, error);
}

}  // namespace hilstation::daemon
