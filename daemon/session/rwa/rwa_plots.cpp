#include "daemon/session/rwa/rwa_plots.hpp"

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <utility>

#include "daemon/results/plot_support.hpp"

namespace hilstation::daemon {
namespace {

constexpr std::array<const char*, 3> kAxes{"x", "y", "z"};

Figure make_figure(std::string title, int width_px, int height_px) {
  Figure f;
  f.title = std::move(title);
  f.width_px = width_px;
  f.height_px = height_px;
  return f;
}

// Three series, one per body axis, of an std::array<double, 3> member.
template <class Member>
std::vector<Series> axis_series(std::span<const RwaTelemetry> records, const std::vector<double>& t,
                                Member member, const char* prefix) {
  std::vector<Series> out;
  for (std::size_t k = 0; k < 3; ++k) {
    out.push_back(
        make_series(std::string(prefix) + kAxes[k], t,
                    column(records, [&](const RwaTelemetry& r) { return (r.*member)[k]; })));
  }
  return out;
}

template <class Member>
std::vector<Series> wheel_series(std::span<const RwaTelemetry> records,
                                 const std::vector<double>& t, Member member, int wheels) {
  std::vector<Series> out;
  for (int i = 0; i < wheels; ++i) {
    const auto k = static_cast<std::size_t>(i);
    out.push_back(
        make_series("wheel " + std::to_string(i + 1), t,
                    column(records, [&](const RwaTelemetry& r) { return (r.*member)[k]; })));
  }
  return out;
}


std::string title_suffix(const RwaPlotOptions& o) {
  std::string s;
  if (!o.profile_name.empty()) {
    s += "profile: " + o.profile_name;
  }
  if (!o.config_name.empty()) {
    s += (s.empty() ? "" : ", ") + std::string("config: ") + o.config_name;
  }
  return s.empty() ? s : " - " + s;
}


}  // namespace

RwaPlotsResult write_rwa_plots(const std::filesystem::path& dir,
                               std::span<const RwaTelemetry> records,
                               const RwaPlotOptions& options) {
  const std::vector<double> t = times(records);
  const std::vector<double> onsets = fault_onsets(records);
  int wheels = 0;
  for (const auto& r : records) {
    wheels = std::max(wheels, std::clamp(r.wheel_count, 0, kMaxTelemetryWheels));
  }
  const std::string suffix = title_suffix(options);
  char band[32];
  std::snprintf(band, sizeof band, "%g", options.band_deg);

  RwaPlotsResult result;
  {
    Figure f =
        make_figure("RWA attitude" + suffix, options.width_px, 44 + 5 * options.subplot_height_px);
    f.subplots.push_back(
        make_subplot("Euler angles (3-2-1), band ±" + std::string(band) + "°", "angle [°]",
                     axis_series(records, t, &RwaTelemetry::euler321_deg, "angle "), onsets,
                     {-options.band_deg, options.band_deg}));
    f.subplots.back().hlines_label = "±" + std::string(band) + "°";
    {
      // The same angles, zoomed on the band: the accuracy reached after settling.
      const double zoom = 4.0 * options.band_deg;
      Subplot sp = make_subplot("Euler angles, zoom on the band", "angle [°]",
                                axis_series(records, t, &RwaTelemetry::euler321_deg, "angle "),
                                onsets, {-options.band_deg, options.band_deg});
      sp.y_range = std::pair{-zoom, zoom};
      sp.hlines_label = "±" + std::string(band) + "°";
      f.subplots.push_back(std::move(sp));
    }
    f.subplots.push_back(
        make_subplot("Angular rate error ω_e (Eq. 4.16)", "ω_e [rad/s]",
                     axis_series(records, t, &RwaTelemetry::omega_e_B_rad_s, "ω_e "), onsets));
    f.subplots.push_back(
        make_subplot("Body torque A τ_rw", "torque [N·m]",
                     axis_series(records, t, &RwaTelemetry::torque_B_Nm, "torque "), onsets));
    f.subplots.push_back(make_subplot(
        "Adaptive gain ρ (Eq. 4.40)", "ρ",
        {make_series("ρ", t, column(records, [](const RwaTelemetry& r) { return r.rho; }))},
        onsets));
    write_one(result, dir / "attitude.png", f);
  }
  {
    Figure f =
        make_figure("RWA wheels" + suffix, options.width_px, 44 + 3 * options.subplot_height_px);
    f.subplots.push_back(
        make_subplot("Wheel speeds Ω (measured)", "Ω [rad/s]",
                     wheel_series(records, t, &RwaTelemetry::wheel_speed_rad_s, wheels), onsets));
    f.subplots.push_back(
        make_subplot("Commanded voltages e_a", "e_a [V]",
                     wheel_series(records, t, &RwaTelemetry::voltage_cmd_V, wheels), onsets));
    f.subplots.push_back(
        make_subplot("Reaction torques τ_rw (from the measured speeds)", "torque [N·m]",
                     wheel_series(records, t, &RwaTelemetry::reaction_torque_Nm, wheels), onsets));
    write_one(result, dir / "wheels.png", f);
  }
  return result;
}

RwaPlotsResult write_rwa_plots(const std::filesystem::path& dir,
                               std::span<const RwaTelemetry> records, std::string_view profile_name,
                               std::string_view config_name) {
  RwaPlotOptions options;
  options.profile_name = profile_name;
  options.config_name = config_name;
  return write_rwa_plots(dir, records, options);
}

}  // namespace hilstation::daemon
