#include "daemon/session/safe/safe_plots.hpp"

#include <cmath>

#include "daemon/session/safe/safe_metrics.hpp"

namespace hilstation::daemon {
namespace {

constexpr int kWidth_px = 1400;
constexpr int kSubplotHeight_px = 260;

constexpr std::array<const char*, kSafeValves> kValveNames{"Lt", "Lb", "Rt", "Rb",
                                                           "Bl", "Br", "Tl", "Tr"};

Figure errors_figure(std::span<const SafeTelemetry> records, const SafePlotOptions& o) {
  const std::vector<double> t = times(records);
  const std::vector<double> onsets = fault_onsets(records);
  Figure f;
  f.title = "SAFE tracking errors - " + o.title;
  f.height_px = 44 + 4 * kSubplotHeight_px;
  const std::vector<double> band{-o.band_m, o.band_m};
  for (std::size_t k = 0; k < 2; ++k) {
    const std::string axis = k == 0 ? "X" : "Y";
    Subplot sp = make_subplot(
        axis + " error on the table (Fig. 3." + (k == 0 ? "19" : "20") + ")", "error [m]",
        {make_series(axis + " - " + axis + "_d", t,
                     column(records, [k](const SafeTelemetry& r) { return r.error_I_m[k]; }))},
        onsets, band);
    sp.hlines_label = "settling band";
    f.subplots.push_back(std::move(sp));
  }
  f.subplots.push_back(make_subplot(
      "Body-frame errors (Eq. 3.64)", "error [m]",
      {make_series("x̃", t, column(records, [](const SafeTelemetry& r) { return r.error_B[0]; })),
       make_series("ỹ", t, column(records, [](const SafeTelemetry& r) { return r.error_B[1]; }))},
      onsets));
  f.subplots.push_back(make_subplot(
      "Sliding surfaces (Eqs. 3.65, 3.70)", "S [m/s]",
      {make_series("S_x / S_xy", t,
                   column(records, [](const SafeTelemetry& r) { return r.surface_m_s[0]; })),
       make_series("S_y", t,
                   column(records, [](const SafeTelemetry& r) { return r.surface_m_s[1]; }))},
      onsets));
  return f;
}

Figure trajectory_figure(std::span<const SafeTelemetry> records, const SafePlotOptions& o) {
  Subplot sp;
  sp.title = "Estimated path on the table";
  sp.x_label = "X [m]";
  sp.y_label = "Y [m]";
  sp.equal_aspect = true;
  sp.series.push_back(make_series(
      "platform", column(records, [](const SafeTelemetry& r) { return r.pose_estimate[0]; }),
      column(records, [](const SafeTelemetry& r) { return r.pose_estimate[1]; })));
  const double size_m = 0.1 * std::max(0.01, std::hypot(o.start_m[0] - o.target_m[0],
                                                        o.start_m[1] - o.target_m[1]));
  sp.series.push_back(cross_marker("start", o.start_m, size_m));
  sp.series.push_back(cross_marker("target", o.target_m, size_m));
  Figure f;
  f.title = "SAFE trajectory - " + o.title;
  f.width_px = 900;
  f.height_px = 900;
  f.share_x = false;
  f.subplots.push_back(std::move(sp));
  return f;
}

Figure valves_figure(std::span<const SafeTelemetry> records, const SafePlotOptions& o) {
  const std::vector<double> t = times(records);
  const std::vector<double> onsets = fault_onsets(records);
  std::vector<Series> rows;
  for (std::size_t v = 0; v < kSafeValves; ++v) {
    // Valve v as a step between v + 1 (closed) and v + 1.7 (open).
    rows.push_back(make_series(
        std::to_string(v + 1) + " " + kValveNames[v], t,
        column(records, [v](const SafeTelemetry& r) {
          return static_cast<double>(v + 1) + (((r.valves_applied >> v) & 1u) ? 0.7 : 0.0);
        })));
  }
  Subplot valves = make_subplot("Valves open (board report), one row per valve", "valve", rows, onsets);
  valves.y_range = std::pair{0.5, 9.0};
  Figure f;
  f.title = "SAFE valve activity - " + o.title;
  f.height_px = 44 + 3 * kSubplotHeight_px;
  f.subplots.push_back(std::move(valves));
  f.subplots.push_back(make_subplot(
      "Age of the pose the law used", "age [ms]",
      {make_series("exposure to control", t,
                   column(records, [](const SafeTelemetry& r) { return r.pose_age_ms; }))},
      onsets));
  return f;
}

}  // namespace

PlotsResult write_safe_plots(const std::filesystem::path& dir,
                             std::span<const SafeTelemetry> records, const SafePlotOptions& options) {
  PlotsResult result;
  write_one(result, dir / "errors.png", errors_figure(records, options));
  write_one(result, dir / "trajectory.png", trajectory_figure(records, options));
  write_one(result, dir / "valves.png", valves_figure(records, options));
  return result;
}

}  // namespace hilstation::daemon
