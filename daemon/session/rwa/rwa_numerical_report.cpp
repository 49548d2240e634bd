#include "daemon/session/rwa/rwa_numerical_report.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "daemon/results/plot.hpp"
#include "daemon/results/summary_json.hpp"
#include "daemon/session/rwa/rwa_model.hpp"

namespace hilstation::daemon {
namespace {

using nlohmann::ordered_json;

// sim's text, and for FLAG-2 the key that fixes it in a numerical-study file.
std::string describe_params_status(sim::SpacecraftParamsStatus status) {
  std::string text = sim::to_string(status);
  if (status == sim::SpacecraftParamsStatus::InertiaNotPositiveDefinite) {
    text += "; set [numerical] wheel_inertia_kg_m2 = 1e-5";
  }
  return text;
}

}  // namespace

NumericalSetup resolve_numerical_setup(const RwaConfig& cfg) {
  const auto A = controllers::WheelDistribution::of(cfg.configuration);
  sim::SpacecraftParams params = spacecraft_params_of(cfg, A);
  auto profile = attitude_control_profile(cfg);
  for (auto& wheel : params.wheels) {
    if (cfg.numerical.wheel_inertia_kg_m2) {
      wheel.rotor_inertia_kg_m2 = *cfg.numerical.wheel_inertia_kg_m2;
    }
    if (cfg.numerical.voltage_limit_V) wheel.voltage_limit_V = *cfg.numerical.voltage_limit_V;
  }
  if (cfg.numerical.voltage_limit_V) {
    profile.drive_limits.voltage_limit_V = *cfg.numerical.voltage_limit_V;
  }
  if (const auto status = sim::check_params(params); status != sim::SpacecraftParamsStatus::Ok) {
    throw std::invalid_argument(cfg.source.string() + ": " + describe_params_status(status));
  }
  return NumericalSetup{cfg, A, params, profile};
}

double qe_settle_band(const RwaConfig& cfg) {
  const auto& q = cfg.q0_vector;
  return 0.02 * Eigen::Vector3d(q[0], q[1], q[2]).norm();
}

namespace {

template <class Get>
std::vector<Series> series_set(std::span<const RwaTelemetry> records, const char* prefix, int count,
                               Get get) {
  std::vector<double> t;
  for (const auto& r : records) t.push_back(r.t_s);
  std::vector<Series> out;
  for (int i = 0; i < count; ++i) {
    std::vector<double> y;
    for (const auto& r : records) y.push_back(get(r, static_cast<std::size_t>(i)));
    const std::string label = count == 1 ? prefix : prefix + std::to_string(i + 1);
    Series& series = out.emplace_back();
    series.label = label;
    series.x = t;
    series.y = std::move(y);
  }
  return out;
}

Subplot subplot(std::string title, std::string y_label, std::vector<Series> series) {
  Subplot sp;
  sp.title = std::move(title);
  sp.y_label = std::move(y_label);
  sp.series = std::move(series);
  sp.vlines_label = "fault onset";
  return sp;
}

}  // namespace

std::string setup_line(const NumericalSetup& s) {
  const auto& nu = s.cfg.numerical;
  char text[256];
  std::snprintf(text, sizeof text,
                "profile %s, law %s, step %.3g s, Jw %.3g kg m2, k_d %.3g, voltage clamp %s",
                std::string(controllers::to_string(s.cfg.profile)).c_str(),
                s.cfg.law == AttitudeLaw::Pd ? "PD" : "SMC", nu.step_s,
                s.params.wheels[0].rotor_inertia_kg_m2, s.params.disturbance.sinusoid_scale,
                std::isfinite(s.profile.drive_limits.voltage_limit_V)
                    ? (std::to_string(s.profile.drive_limits.voltage_limit_V) + " V").c_str()
                    : "none");
  return text;
}

void write_numerical_figure(const std::filesystem::path& dir, const NumericalSetup& s,
                            const std::vector<FaultSpec>& faults,
                            std::span<const RwaTelemetry> records,
                            std::vector<std::string>& errors) {
  // Thesis Figs. 4.5-4.14: quaternion errors, rate errors, rho, voltages, wheel speeds.
  const int n = s.A.wheel_count();
  Figure fig;
  fig.title = s.cfg.name + ": " + setup_line(s);
  fig.width_px = 1400;
  fig.subplots = {
      subplot("Quaternion errors", "q_e",
              series_set(records, "q", 4, [](const auto& r, auto i) { return r.q_BL[i]; })),
      subplot("Angular velocity errors", "ω_e [rad/s]",
              series_set(records, "ω_e ", 3,
                         [](const auto& r, auto i) { return r.omega_e_B_rad_s[i]; })),
      subplot("Adaptive gain (Eq. 4.40)", "ρ",
              series_set(records, "ρ", 1, [](const auto& r, auto) { return r.rho; })),
      subplot(
          "Input voltage", "e_a [V]",
          series_set(records, "v", n, [](const auto& r, auto i) { return r.voltage_cmd_V[i]; })),
      subplot("Wheel speed", "Ω [rad/s]",
              series_set(records, "Ω", n,
                         [](const auto& r, auto i) { return r.wheel_speed_rad_s[i]; })),
  };
  for (auto& sp : fig.subplots) {
    for (const auto& f : faults) sp.vlines.push_back(f.start_s);
  }
  fig.height_px = 260 * static_cast<int>(fig.subplots.size()) + 60;
  std::string error;
  if (!write_figure_png(dir / "numerical.png", fig, &error)) errors.push_back(error);
}

namespace {

ordered_json ratings_json(const RatingMonitor& m) {
  return {{"speed_rating_rad_s", m.speed_rating_rad_s},
          {"torque_rating_Nm", m.torque_rating_Nm},
          {"max_abs_wheel_speed_rad_s", m.max_abs_wheel_speed_rad_s},
          {"max_abs_reaction_torque_Nm", m.max_abs_reaction_torque_Nm},
          {"max_abs_voltage_V", m.max_abs_voltage_V},
          {"time_over_speed_rating_s", m.time_over_speed_rating_s},
          {"time_over_torque_rating_s", m.time_over_torque_rating_s},
          {"first_over_speed_s", optional_json(m.first_over_speed_s)},
          {"first_over_torque_s", optional_json(m.first_over_torque_s)},
          {"exceeded", m.exceeded()}};
}

ordered_json setup_json(const NumericalSetup& s) {
  const auto& smc = s.profile.smc;
  const double clamp = s.profile.drive_limits.voltage_limit_V;
  return {{"profile", controllers::to_string(s.cfg.profile)},
          {"law", s.cfg.law == AttitudeLaw::Pd ? "pd" : "smc"},
          {"configuration", configuration_name(s.cfg.configuration)},
          {"step_s", s.cfg.numerical.step_s},
          {"substeps", s.cfg.numerical.substeps},
          {"integrator", "rk4, e_a held over the step"},
          {"wheel_inertia_kg_m2", s.params.wheels[0].rotor_inertia_kg_m2},
          {"disturbance_scale", s.params.disturbance.sinusoid_scale},
          {"gravity_gradient", s.params.disturbance.gravity_gradient},
          {"voltage_limit_V", finite_json(clamp)},
          {"switching",
           smc.switching == controllers::SwitchingFunction::sign ? "sgn" : "boundary_layer"},
          {"p0_Nm", smc.p0_Nm},
          {"p1_Nm", smc.p1_Nm},
          {"dead_zone_V", s.params.wheels[0].dead_zone_V}};
}

}  // namespace

void write_numerical_summary(const std::filesystem::path& dir, const NumericalSetup& s,
                             const NumericalRunRequest& request, const NumericalRunResult& r) {
  ordered_json summary;
  summary["kind"] = "rwa";
  summary["plant"] = "numerical";
  summary["config"] = s.cfg.name;
  summary["setup"] = setup_json(s);
  summary["scenario"] =
      request.scenario.empty() ? ordered_json(nullptr) : ordered_json(request.scenario);
  summary["faults"] = fault_texts(request.faults);
  summary["diverged_at_s"] = optional_json(r.diverged_at_s);
  const double band = qe_settle_band(s.cfg);
  summary["qe_settling"] = {{"band", band},
                            {"time_s", optional_json(qe_settling_time_s(r.records, band))}};
  summary["ratings"] = ratings_json(r.ratings);
  nlohmann::json metrics;
  to_json(metrics, r.metrics);
  summary["metrics"] = ordered_json::parse(metrics.dump());
  summary["speed"] = {{"wall_s", r.wall_s},
                      {"real_time_factor", r.real_time_factor},
                      {"plant_steps_per_s", r.steps_per_s},
                      {"control_cycles", r.loop.cycles},
                      {"clock", "manual"}};
  summary["loop"] = study_loop_json(r.loop, 1.0 / s.cfg.numerical.step_s);
  std::ofstream(dir / "summary.json") << summary.dump(2) << '\n';
}

}  // namespace hilstation::daemon
