#include "daemon/results/comparison_figure.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include "daemon/results/csv_columns.hpp"
#include "daemon/results/plot_support.hpp"
#include "daemon/results/run_summary.hpp"

namespace hilstation::daemon {
namespace {

struct AxisColumn {
  const char* column;  // in telemetry.csv
  const char* title;
};

// How one kind of run is overlaid: an error per axis against its band, then the largest error
// (RWA, formation: the largest |angle| or |component|; SAFE: the distance) zoomed on the band.
struct OverlaySpec {
  const char* kind;
  const char* title;
  const char* y_label;
  const char* band_pointer;  // in summary.json, in the unit of the columns
  const char* band_unit;     // as printed after the value
  std::vector<AxisColumn> axes;
  const char* zoom_title;
  bool zoom_is_distance;  // hypot of the axes, else the largest |axis|
  bool path_on_table;     // SAFE: X_m / Y_m on an x-y subplot with the target
};

const std::vector<OverlaySpec>& overlay_specs() {
  static const std::vector<OverlaySpec> specs{
      {"rwa",
       "RWA attitude error",
       "angle [°]",
       "/attitude/band_deg",
       "°",
       {{"euler_x_deg", "Euler angle x (roll)"},
        {"euler_y_deg", "Euler angle y (pitch)"},
        {"euler_z_deg", "Euler angle z (yaw)"}},
       "Largest |Euler angle|, zoom on the band",
       false,
       false},
      {"safe",
       "SAFE position error",
       "error [m]",
       "/position/band_m",
       " m",
       {{"error_X_m", "X - X_d on the table"}, {"error_Y_m", "Y - Y_d on the table"}},
       "Distance to the target, zoom on the band",
       true,
       true},
      {"formation",
       "Formation relative-position error",
       "error [m]",
       "/converged_band_m",
       " m",
       {{"ex_m", "x error"}, {"ey_m", "y error"}, {"ez_m", "z error"}},
       "Largest |error|, zoom on the band",
       false,
       false},
  };
  return specs;
}

struct RunColumns {
  std::vector<double> t_s;
  std::vector<std::vector<double>> axes;
  std::vector<double> zoom;  // the largest error or the distance
  std::vector<double> x_m, y_m;
};

RunColumns read_run(const OverlaySpec& spec, const ComparedRun& run) {
  std::vector<std::string> names{"t_s"};
  for (const AxisColumn& a : spec.axes) names.emplace_back(a.column);
  if (spec.path_on_table) names.insert(names.end(), {"X_m", "Y_m"});
  std::vector<std::vector<double>> columns = read_csv_columns(run.dir / "telemetry.csv", names);
  RunColumns r;
  r.t_s = std::move(columns[0]);
  r.axes.assign(columns.begin() + 1, columns.begin() + 1 + static_cast<long>(spec.axes.size()));
  if (spec.path_on_table) {
    r.x_m = std::move(columns[columns.size() - 2]);
    r.y_m = std::move(columns.back());
  }
  r.zoom.resize(r.t_s.size());
  for (std::size_t i = 0; i < r.t_s.size(); ++i) {
    double sum2 = 0.0, largest = 0.0;
    for (const auto& axis : r.axes) {
      sum2 += axis[i] * axis[i];
      largest = std::max(largest, std::abs(axis[i]));
    }
    r.zoom[i] = spec.zoom_is_distance ? std::sqrt(sum2) : largest;
  }
  return r;
}

// A's series and B's, in the same two colours and widths on every subplot.
std::vector<Series> pair_of(const ComparedRun& a, const ComparedRun& b,
                            const std::vector<double>& xa, std::vector<double> ya,
                            const std::vector<double>& xb, std::vector<double> yb) {
  std::vector<Series> s{make_series(a.label, xa, std::move(ya)),
                        make_series(b.label, xb, std::move(yb))};
  s[0].color = palette_color(0);
  s[1].color = palette_color(1);
  s[0].line_width_px = 4;  // A wider than B: where the runs agree, A shows around B
  s[1].line_width_px = 2;
  return s;
}

}  // namespace

Figure comparison_figure(const std::string& kind, const ComparedRun& a, const ComparedRun& b) {
  const auto& specs = overlay_specs();
  const auto spec = std::find_if(specs.begin(), specs.end(),
                                 [&](const OverlaySpec& s) { return kind == s.kind; });
  if (spec == specs.end())
    throw std::runtime_error("no comparison figure for runs of kind " + kind);
  const RunColumns ra = read_run(*spec, a), rb = read_run(*spec, b);
  const double band = summary_number(a.summary, spec->band_pointer).value_or(NAN);
  char band_text[48];
  std::snprintf(band_text, sizeof band_text, "±%g%s band (A)", band, spec->band_unit);

  Figure f;
  f.title = std::string(spec->title) + ": A vs B";
  for (std::size_t k = 0; k < spec->axes.size(); ++k) {
    Subplot sp = make_subplot(
        spec->axes[k].title, spec->y_label, pair_of(a, b, ra.t_s, ra.axes[k], rb.t_s, rb.axes[k]),
        {}, std::isfinite(band) ? std::vector{-band, band} : std::vector<double>{});
    if (std::isfinite(band)) sp.hlines_label = band_text;
    f.subplots.push_back(std::move(sp));
  }
  Subplot zoom =
      make_subplot(spec->zoom_title, spec->y_label, pair_of(a, b, ra.t_s, ra.zoom, rb.t_s, rb.zoom),
                   {}, std::isfinite(band) ? std::vector{band} : std::vector<double>{});
  if (std::isfinite(band)) {
    zoom.hlines_label = band_text;
    zoom.y_range = std::pair{0.0, 4.0 * band};
  }
  f.subplots.push_back(std::move(zoom));
  if (spec->path_on_table) {
    Subplot path;
    path.title = "Estimated paths on the table";
    path.x_label = "X [m]";
    path.y_label = "Y [m]";
    path.equal_aspect = true;
    path.series = pair_of(a, b, ra.x_m, ra.y_m, rb.x_m, rb.y_m);
    const auto x = summary_number(a.summary, "/position/target_m/0");
    const auto y = summary_number(a.summary, "/position/target_m/1");
    if (x && y) {
      path.series.push_back(cross_marker("target (A)", {*x, *y}, std::max(0.002, band / 4.0)));
      path.series.back().color = Rgb{0, 0, 0};
    }
    f.subplots.push_back(std::move(path));
  }
  return f;
}

}  // namespace hilstation::daemon
