#include "daemon/results/plot.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string_view>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace hilstation::daemon {
namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kTickFontScale = 0.42;
constexpr double kLabelFontScale = 0.48;
constexpr double kSubtitleFontScale = 0.55;
constexpr double kTitleFontScale = 0.72;
constexpr int kShift = 4;  // sub-pixel bits for line coordinates
constexpr double kShiftScale = 1 << kShift;

const cv::Scalar kBlack{0, 0, 0};
const cv::Scalar kText{30, 30, 30};
const cv::Scalar kGrid{228, 228, 228};
const cv::Scalar kReference{90, 90, 90};
const cv::Scalar kMarker{60, 60, 200};  // BGR: a muted red for vertical markers
const cv::Scalar kWhite{255, 255, 255};

cv::Scalar to_bgr(Rgb c) { return {double(c.b), double(c.g), double(c.r)}; }

// Hershey fonts are ASCII only: spell out the symbols our labels use.
std::string ascii(std::string_view s) {
  static constexpr std::array<std::pair<std::string_view, std::string_view>, 12> kMap{{
      {"\u00B0", "deg"},
      {"\u00B1", "+-"},
      {"\u03C9", "omega"},
      {"\u03C3", "sigma"},
      {"\u03C1", "rho"},
      {"\u03C4", "tau"},
      {"\u03B8", "theta"},
      {"\u03C6", "phi"},
      {"\u03C8", "psi"},
      {"\u00B5", "u"},
      {"\u2212", "-"},
      {"\u2014", "-"},
  }};
  std::string out;
  out.reserve(s.size());
  std::size_t i = 0;
  while (i < s.size()) {
    bool mapped = false;
    for (const auto& [from, to] : kMap) {
      if (s.substr(i, from.size()) == from) {
        out += to;
        i += from.size();
        mapped = true;
        break;
      }
    }
    if (mapped) {
      continue;
    }
    const auto c = static_cast<unsigned char>(s[i]);
    out += c < 0x80 ? static_cast<char>(c) : '?';
    // Skip the continuation bytes of an unmapped UTF-8 sequence.
    ++i;
    while (c >= 0x80 && i < s.size() && (static_cast<unsigned char>(s[i]) & 0xC0) == 0x80) {
      ++i;
    }
  }
  return out;
}

cv::Size text_size(const std::string& s, double scale, int thickness = 1) {
  int baseline = 0;
  return cv::getTextSize(s, kFont, scale, thickness, &baseline);
}

enum class HAlign { Left, Center, Right };

// Draws `s` with its vertical centre at y.
void put_text(cv::Mat& img, const std::string& s, cv::Point anchor, double scale, HAlign align,
              const cv::Scalar& color, int thickness = 1) {
  const cv::Size sz = text_size(s, scale, thickness);
  int x = anchor.x;
  if (align == HAlign::Center) {
    x -= sz.width / 2;
  } else if (align == HAlign::Right) {
    x -= sz.width;
  }
  cv::putText(img, s, {x, anchor.y + sz.height / 2}, kFont, scale, color, thickness, cv::LINE_AA);
}

// Text rotated 90 degrees counter-clockwise, centred on `centre`.
void put_vertical_text(cv::Mat& img, const std::string& s, cv::Point centre, double scale,
                       const cv::Scalar& color) {
  if (s.empty()) {
    return;
  }
  int baseline = 0;
  const cv::Size sz = cv::getTextSize(s, kFont, scale, 1, &baseline);
  cv::Mat patch(sz.height + baseline + 4, sz.width + 4, img.type(), kWhite);
  cv::putText(patch, s, {2, sz.height + 2}, kFont, scale, color, 1, cv::LINE_AA);
  cv::Mat rotated;
  cv::rotate(patch, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
  const cv::Rect dst(centre.x - rotated.cols / 2, centre.y - rotated.rows / 2, rotated.cols,
                     rotated.rows);
  const cv::Rect clipped = dst & cv::Rect(0, 0, img.cols, img.rows);
  if (clipped.area() > 0) {
    rotated(cv::Rect(clipped.x - dst.x, clipped.y - dst.y, clipped.width, clipped.height))
        .copyTo(img(clipped));
  }
}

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

double nice_number(double x, bool round) {
  const double exponent = std::floor(std::log10(x));
  const double fraction = x / std::pow(10.0, exponent);
  double nice;
  if (round) {
    nice = fraction < 1.5 ? 1.0 : fraction < 3.0 ? 2.0 : fraction < 7.0 ? 5.0 : 10.0;
  } else {
    nice = fraction <= 1.0 ? 1.0 : fraction <= 2.0 ? 2.0 : fraction <= 5.0 ? 5.0 : 10.0;
  }
  return nice * std::pow(10.0, exponent);
}

// Widens a degenerate or non-finite range to something drawable.
std::pair<double, double> sane_range(double lo, double hi) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) {
    return {0.0, 1.0};
  }
  if (lo > hi) {
    std::swap(lo, hi);
  }
  const double mag = std::max(std::abs(lo), std::abs(hi));
  if (hi - lo <= mag * 1e-12 || hi - lo < std::numeric_limits<double>::min() * 1e3) {
    const double half = mag > 0.0 ? mag * 0.1 : 1.0;
    return {lo - half, hi + half};
  }
  return {lo, hi};
}

int decimals_for(double step) {
  return std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
}

std::vector<double> tick_values(double lo, double hi, double step) {
  std::vector<double> values;
  const double first = std::ceil(lo / step - 1e-9);
  const double last = std::floor(hi / step + 1e-9);
  for (double k = first; k <= last && values.size() < 200; k += 1.0) {
    const double v = k * step;
    values.push_back(std::abs(v) < step * 1e-9 ? 0.0 : v);
  }
  return values;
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

void draw_subplot(cv::Mat& img, const Subplot& sp, cv::Rect slot, const Layout& layout,
                  const AxisTicks* shared_x, bool draw_x_label) {
  constexpr int kTitleBand = 34;
  constexpr int kTickBand = 22;
  constexpr int kXLabelBand = 22;
  const int bottom = kTickBand + (draw_x_label ? kXLabelBand : 4);
  cv::Rect area(layout.left, slot.y + kTitleBand, layout.right - layout.left,
                slot.height - kTitleBand - bottom);
  if (area.width < 10 || area.height < 10) {
    return;
  }

  // Limits.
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
  } else if (shared_x != nullptr) {
    m.x = *shared_x;
  } else {
    const auto [lo, hi] = sane_range(xr.empty() ? 0.0 : xr.lo, xr.empty() ? 1.0 : xr.hi);
    m.x = ticks_within(lo, hi, std::max(3, area.width / 90));
  }
  m.area = area;

  // Title.
  put_text(img, ascii(sp.title), {area.x + area.width / 2, slot.y + kTitleBand / 2 + 3},
           kSubtitleFontScale, HAlign::Center, kText);

  // Grid and tick labels.
  for (const double v : m.x.values) {
    const double px = m.px(v);
    cv::line(img, cv::Point2d(px, area.y), cv::Point2d(px, area.y + area.height - 1), kGrid, 1);
    put_text(img, format_tick(v, m.x), {static_cast<int>(std::lround(px)), area.br().y + 11},
             kTickFontScale, HAlign::Center, kText);
  }
  for (const double v : m.y.values) {
    const double py = m.py(v);
    cv::line(img, cv::Point2d(area.x, py), cv::Point2d(area.x + area.width - 1, py), kGrid, 1);
    put_text(img, format_tick(v, m.y), {area.x - 6, static_cast<int>(std::lround(py))},
             kTickFontScale, HAlign::Right, kText);
  }
  if (m.y.lo < 0.0 && m.y.hi > 0.0) {  // the zero line a little darker
    const double py = m.py(0.0);
    cv::line(img, cv::Point2d(area.x, py), cv::Point2d(area.x + area.width - 1, py),
             cv::Scalar(190, 190, 190), 1);
  }

  // Reference lines, clipped to the area.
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

  // Series, drawn into the plot area only.
  cv::Mat clip = img(area);
  Mapper local = m;
  local.area = cv::Rect(0, 0, area.width, area.height);
  bool any_data = false;
  for (std::size_t k = 0; k < sp.series.size(); ++k) {
    const Series& s = sp.series[k];
    const cv::Scalar color = to_bgr(s.color.value_or(palette_color(k)));
    for (const auto& line : series_polylines(s, local)) {
      any_data = true;
      cv::polylines(clip, line, false, color, std::max(1, s.line_width_px), cv::LINE_AA, kShift);
    }
  }
  if (!any_data) {
    put_text(img, "no data", {area.x + area.width / 2, area.y + area.height / 2}, kLabelFontScale,
             HAlign::Center, kReference);
  }
  cv::rectangle(img, area, kBlack, 1);

  // Axis labels.
  put_vertical_text(img, ascii(sp.y_label), {slot.x + 14, area.y + area.height / 2},
                    kLabelFontScale, kText);
  if (draw_x_label) {
    put_text(img, ascii(sp.x_label), {area.x + area.width / 2, area.br().y + kTickBand + 12},
             kLabelFontScale, HAlign::Center, kText);
  }

  // Legend, right of the area.
  int ly = area.y + 10;
  for (std::size_t k = 0; k < sp.series.size(); ++k) {
    const Series& s = sp.series[k];
    if (s.label.empty()) {
      continue;
    }
    const cv::Scalar color = to_bgr(s.color.value_or(palette_color(k)));
    cv::line(img, {layout.legend_x, ly}, {layout.legend_x + 22, ly}, color,
             std::max(2, s.line_width_px), cv::LINE_AA);
    put_text(img, ascii(s.label), {layout.legend_x + 28, ly}, kLabelFontScale, HAlign::Left, kText);
    ly += 20;
  }
  const auto dashed_entry = [&](const std::string& label, const cv::Scalar& color, bool show) {
    if (label.empty() || !show) {
      return;
    }
    dashed_line(img, {double(layout.legend_x), double(ly)},
                {double(layout.legend_x + 22), double(ly)}, color);
    put_text(img, ascii(label), {layout.legend_x + 28, ly}, kLabelFontScale, HAlign::Left, kText);
    ly += 20;
  };
  dashed_entry(sp.hlines_label, kReference, !sp.hlines.empty());
  dashed_entry(sp.vlines_label, kMarker, !sp.vlines.empty());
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

AxisTicks nice_ticks(double data_min, double data_max, int target_ticks) {
  const auto [lo, hi] = sane_range(data_min, data_max);
  const int n = std::max(2, target_ticks);
  const double range = nice_number(hi - lo, false);
  const double step = nice_number(range / (n - 1), true);
  AxisTicks t;
  t.step = step;
  t.lo = std::floor(lo / step + 1e-9) * step;
  t.hi = std::ceil(hi / step - 1e-9) * step;
  t.values = tick_values(t.lo, t.hi, step);
  t.decimals = decimals_for(step);
  return t;
}

AxisTicks ticks_within(double lo, double hi, int target_ticks) {
  const auto [l, h] = sane_range(lo, hi);
  const int n = std::max(2, target_ticks);
  const double step = nice_number(nice_number(h - l, false) / (n - 1), true);
  AxisTicks t;
  t.lo = l;
  t.hi = h;
  t.step = step;
  t.values = tick_values(l, h, step);
  t.decimals = decimals_for(step);
  return t;
}

std::string format_tick(double value, const AxisTicks& ticks) {
  char buf[40];
  const double mag = std::max(std::abs(ticks.lo), std::abs(ticks.hi));
  if (mag >= 1e6 || ticks.step < 1e-4) {
    std::snprintf(buf, sizeof buf, "%.3g", value);
  } else {
    std::snprintf(buf, sizeof buf, "%.*f", ticks.decimals, value == 0.0 ? 0.0 : value);
  }
  return buf;
}

cv::Mat render_figure(const Figure& figure) {
  const int n = static_cast<int>(figure.subplots.size());
  const int title_band = figure.title.empty() ? 8 : 44;
  const int width = std::max(200, figure.width_px);
  const int height =
      std::max(100, figure.height_px > 0 ? figure.height_px : title_band + 300 * std::max(1, n));
  cv::Mat img(height, width, CV_8UC3, kWhite);
  if (!figure.title.empty()) {
    put_text(img, ascii(figure.title), {width / 2, title_band / 2 + 2}, kTitleFontScale,
             HAlign::Center, kBlack, 1);
  }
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

  // Margins: y label + widest y tick label on the left, widest legend entry on the right. The y
  // tick labels are estimated from each subplot's auto limits.
  int tick_w = 0;
  int legend_w = 0;
  for (const auto& sp : figure.subplots) {
    const Range yr = y_range_of(sp);
    const AxisTicks yt =
        sp.y_range ? ticks_within(sp.y_range->first, sp.y_range->second) : nice_ticks(yr.lo, yr.hi);
    for (const double v : yt.values) {
      tick_w = std::max(tick_w, text_size(format_tick(v, yt), kTickFontScale).width);
    }
    for (const auto& s : sp.series) {
      if (!s.label.empty()) {
        legend_w = std::max(legend_w, 28 + text_size(ascii(s.label), kLabelFontScale).width);
      }
    }
    for (const std::string* label : {&sp.hlines_label, &sp.vlines_label}) {
      if (!label->empty()) {
        legend_w = std::max(legend_w, 28 + text_size(ascii(*label), kLabelFontScale).width);
      }
    }
  }
  Layout layout;
  layout.left = 30 + tick_w + 10;
  layout.right = width - (legend_w > 0 ? legend_w + 30 : 24);
  layout.legend_x = layout.right + 14;

  const int slot_h = (height - title_band) / n;
  const int shared_target = std::max(3, (layout.right - layout.left) / 90);
  const AxisTicks shared_x = ticks_within(xlo, xhi, shared_target);
  for (int i = 0; i < n; ++i) {
    const Subplot& sp = figure.subplots[static_cast<std::size_t>(i)];
    const cv::Rect slot(0, title_band + i * slot_h, width, slot_h);
    const bool last = i == n - 1;
    const bool use_shared = figure.share_x && !sp.equal_aspect;
    draw_subplot(img, sp, slot, layout, use_shared ? &shared_x : nullptr, !use_shared || last);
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
  } catch (const cv::Exception& e) {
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
