#include "daemon/session/rwa/rwa_numerical.hpp"

#include <Eigen/Dense>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <variant>

#include "controllers/rwa/gain_profiles.hpp"
#include "daemon/results/plot.hpp"
#include "daemon/session/rwa/rwa_model.hpp"
#include "daemon/session/session_support.hpp"
#include "daemon/telemetry/telemetry_recorder.hpp"
#include "sim/attitude/spacecraft.hpp"
#include "timing/clock.hpp"

namespace hilstation::daemon {
namespace {

using controllers::GainProfile;
using nlohmann::ordered_json;

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;
constexpr double kTorqueRating_Nm = 8.68e-3;                           // Table 4.3
constexpr double kSpeedRating_rad_s = 5000.0 * sim::kRadPerSecPerRpm;  // Table 4.3
constexpr double kMaxRecordedRows = 1e6;  // the recorder queue holds every row (288 B each)

// "Settled": |q_e| within 2% of |q_v0| (spec §14).
double qe_settle_band(const RwaConfig& cfg) {
  const auto& q = cfg.q0_vector;
  return 0.02 * Eigen::Vector3d(q[0], q[1], q[2]).norm();
}

// The set-up a run used, resolved from the config and the profile (said in every output).
struct NumericalSetup {
  const RwaConfig& cfg;
  controllers::WheelDistribution A;
  sim::SpacecraftParams params;
  controllers::AttitudeControlProfile profile;
};

// sim's text, and for FLAG-2 the key that fixes it in a numerical-study file.
std::string describe_params_status(sim::SpacecraftParamsStatus status) {
  std::string text = sim::to_string(status);
  if (status == sim::SpacecraftParamsStatus::InertiaNotPositiveDefinite) {
    text += "; set [numerical] wheel_inertia_kg_m2 = 1e-5";
  }
  return text;
}

NumericalSetup resolve_setup(const RwaConfig& cfg) {
  const auto A = controllers::WheelDistribution::of(cfg.configuration);
  sim::SpacecraftParams params = spacecraft_params_of(cfg, A);
  auto profile = controllers::control_profile(cfg.profile);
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

void check_faults(const std::vector<FaultSpec>& faults, int wheel_count) {
  if (faults.size() > 32) {
    throw std::invalid_argument(std::to_string(faults.size()) +
                                " faults: telemetry fault_flags has 32 bits, at most 32 faults");
  }
  for (const auto& f : faults) {
    const bool wheel_kind = f.kind == FaultKind::Bias || f.kind == FaultKind::Scale ||
                            f.kind == FaultKind::Fail || f.kind == FaultKind::Short;
    if (f.target != FaultTarget::Wheel || !wheel_kind) {
      throw std::invalid_argument("fault \"" + f.text +
                                  "\": the numerical plant has no board or link; it takes "
                                  "wheelN:bias, wheelN:scale, wheelN:fail and wheelN:short");
    }
    if (f.channel < 1 || f.channel > wheel_count) {
      throw std::invalid_argument("fault \"" + f.text + "\": wheel " + std::to_string(f.channel) +
                                  " does not exist (this configuration has " +
                                  std::to_string(wheel_count) + " wheels)");
    }
  }
}

// The faults active at one instant, as plant input changes (spec §8.3).
struct ActiveFaults {
  sim::WheelVector bias_V = sim::WheelVector::Zero(sim::kMaxWheels);
  sim::WheelVector gamma = sim::WheelVector::Zero(sim::kMaxWheels);
  std::array<bool, sim::kMaxWheels> failed{};
  std::array<bool, sim::kMaxWheels> shorted{};
  std::uint32_t flags = 0;
};

ActiveFaults active_faults(const std::vector<FaultSpec>& faults, double t_s) noexcept {
  ActiveFaults a;
  for (std::size_t k = 0; k < faults.size(); ++k) {
    const FaultSpec& f = faults[k];
    if (!f.active_at(t_s)) continue;
    const auto i = static_cast<std::size_t>(f.channel - 1);
    a.flags |= 1u << k;
    switch (f.kind) {
      case FaultKind::Bias:
        a.bias_V(f.channel - 1) += f.value;
        break;  // v_i = 0.1 + v_i
      case FaultKind::Scale:
        a.gamma(f.channel - 1) = 1.0 - f.value;
        break;  // FLAG-8 (a)
      case FaultKind::Fail:
        a.failed[i] = true;
        break;  // FLAG-9
      case FaultKind::Short:
        a.shorted[i] = true;
        break;  // FLAG-9 alt.
      default:
        break;  // refused by check_faults
    }
  }
  return a;
}

sim::SpacecraftInput plant_input(const ActiveFaults& a, const controllers::WheelVector& volts,
                                 int n) noexcept {
  sim::SpacecraftInput u;
  u.drive = sim::WheelDrive::Voltage;
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    u.voltage_V(i) = a.failed[k] ? 0.0 : volts(i) + a.bias_V(i);
    u.loss_of_effectiveness(i) = a.failed[k] ? 1.0 : a.gamma(i);
    u.failure[k] = a.shorted[k] ? sim::WheelFailure::Shorted : sim::WheelFailure::Healthy;
  }
  return u;
}

void monitor(RatingMonitor& m, double t_s, double dt_s, const sim::WheelVector& speed_rad_s,
             const sim::WheelVector& torque_Nm, const sim::WheelVector& volts) noexcept {
  const double speed = speed_rad_s.cwiseAbs().maxCoeff();
  const double torque = torque_Nm.cwiseAbs().maxCoeff();
  m.max_abs_wheel_speed_rad_s = std::max(m.max_abs_wheel_speed_rad_s, speed);
  m.max_abs_reaction_torque_Nm = std::max(m.max_abs_reaction_torque_Nm, torque);
  m.max_abs_voltage_V = std::max(m.max_abs_voltage_V, volts.cwiseAbs().maxCoeff());
  if (speed > m.speed_rating_rad_s) {
    m.time_over_speed_rating_s += dt_s;
    if (!m.first_over_speed_s) m.first_over_speed_s = t_s;
  }
  if (torque > m.torque_rating_Nm) {
    m.time_over_torque_rating_s += dt_s;
    if (!m.first_over_torque_s) m.first_over_torque_s = t_s;
  }
}

// Everything one control step hands to the telemetry row.
struct StepRecord {
  double t_s;
  const sim::SpacecraftState& x;
  const controllers::AttitudeError& error;
  const sim::WheelVector& reported_speed_rad_s;
  const sim::SpacecraftInput& input;
  const sim::WheelVector& reaction_torque_Nm;
  const Eigen::Vector3d& torque_B_Nm;
  double rho;
  const Eigen::Vector3d& sigma_B_rad_s;
  std::uint32_t fault_flags;
  std::uint32_t status_flags;
};

RwaTelemetry telemetry_row(const StepRecord& s, int n) noexcept {
  RwaTelemetry r;
  r.t_s = s.t_s;
  r.wheel_count = n;
  const Eigen::Vector3d euler_deg = sim::euler321_from_quat(s.x.q_BL) * kRadToDeg;
  for (int k = 0; k < 4; ++k) r.q_BL[static_cast<std::size_t>(k)] = s.x.q_BL[k];
  for (int k = 0; k < 3; ++k) {
    const auto j = static_cast<std::size_t>(k);
    r.euler321_deg[j] = euler_deg[k];
    r.omega_e_B_rad_s[j] = s.error.omega_e_B_rad_s[k];
    r.sigma_B_rad_s[j] = s.sigma_B_rad_s[k];
    r.torque_B_Nm[j] = s.torque_B_Nm[k];
  }
  r.rho = s.rho;
  for (int i = 0; i < n; ++i) {
    const auto j = static_cast<std::size_t>(i);
    r.voltage_cmd_V[j] = s.input.voltage_V(i);
    r.wheel_speed_rad_s[j] = s.reported_speed_rad_s(i);
    r.reaction_torque_Nm[j] = s.reaction_torque_Nm(i);
  }
  r.fault_flags = s.fault_flags;
  r.status_flags = s.status_flags;
  return r;
}

// The closed loop of one run: state, law and bookkeeping, advanced one control step per cycle.
class NumericalLoop {
 public:
  NumericalLoop(const NumericalSetup& setup, const std::vector<FaultSpec>& faults,
                RwaTelemetryRecorder& recorder)
      : setup_(setup),
        model_(setup.params),
        law_(make_attitude_law(setup.cfg.law, setup.profile, setup.A, setup.params, model_)),
        faults_(faults),
        recorder_(recorder),
        n_(model_.wheel_count()),
        dt_s_(setup.cfg.numerical.step_s),
        record_every_(std::max<std::uint64_t>(
            1, static_cast<std::uint64_t>(
                   std::llround(setup.cfg.numerical.record_interval_s / dt_s_)))) {
    const auto& q = setup.cfg.q0_vector;
    const Eigen::Vector3d qv0(q[0], q[1], q[2]);
    x_ = model_.state_held_in_lvlh(
        sim::Quaternion(qv0.x(), qv0.y(), qv0.z(), std::sqrt(1.0 - qv0.squaredNorm())));  // 4.59
    ratings_.speed_rating_rad_s = kSpeedRating_rad_s;
    ratings_.torque_rating_Nm = kTorqueRating_Nm;
  }

  CycleResult cycle(std::uint64_t index) noexcept;

  [[nodiscard]] const RatingMonitor& ratings() const noexcept { return ratings_; }
  [[nodiscard]] std::optional<double> diverged_at_s() const noexcept { return diverged_at_s_; }
  [[nodiscard]] std::uint64_t plant_steps() const noexcept { return plant_steps_; }

 private:
  const NumericalSetup& setup_;
  sim::SpacecraftModel model_;
  AttitudeLawVariant law_;
  const std::vector<FaultSpec>& faults_;
  RwaTelemetryRecorder& recorder_;
  int n_;
  double dt_s_;
  std::uint64_t record_every_;
  sim::SpacecraftState x_;
  RatingMonitor ratings_;
  std::optional<double> diverged_at_s_;
  std::uint64_t plant_steps_ = 0;
};

CycleResult NumericalLoop::cycle(std::uint64_t index) noexcept {
  // Thesis §4.4: one control step of the numerical study.
  const double t_s = static_cast<double>(index) * dt_s_;
  const ActiveFaults faults = active_faults(faults_, t_s);
  sim::WheelVector reported = x_.wheel_speed_rad_s;
  for (int i = 0; i < n_; ++i) {
    if (faults.failed[static_cast<std::size_t>(i)]) reported(i) = 0.0;  // FLAG-9: Omega_i = 0
  }
  const double omega_0 = model_.params().orbit_rate_rad_s;
  const auto error = controllers::make_attitude_error(
      x_.q_BL, model_.omega_BL_B_rad_s(x_),
      sim::orbit_rate_B_rad_s(x_.q_BL, omega_0));  // Eqs. 4.14-4.16, regulation
  const controllers::WheelVector speeds = reported;
  const auto command = std::visit([&](auto& law) { return law.update(error, speeds, dt_s_); },
                                  law_);  // 4.39/4.60 + 4.28
  const sim::SpacecraftInput u = plant_input(faults, command.wheel_voltage_V, n_);
  const sim::WheelVector tau_rw = model_.reaction_torque_Nm(x_, u);  // Eq. 4.27
  monitor(ratings_, t_s, dt_s_, x_.wheel_speed_rad_s, tau_rw, u.voltage_V.head(n_));

  if (index % record_every_ == 0) {
    const auto* smc = std::get_if<controllers::SlidingModeAttitudeController>(&law_);
    const Eigen::Vector3d sigma = smc ? smc->status().sigma_B_rad_s : Eigen::Vector3d::Zero();
    const Eigen::Vector3d torque_B = setup_.A.matrix() * tau_rw;
    std::uint32_t status = 0;
    if (x_.wheel_speed_rad_s.cwiseAbs().maxCoeff() > kSpeedRating_rad_s) {
      status |= rwa_status::kSpeedLimited;
    }
    if (std::visit([](const auto& law) { return law.status().voltage_saturated.any(); }, law_)) {
      status |= rwa_status::kVoltageLimited;
    }
    (void)recorder_.try_push(
        telemetry_row({t_s, x_, error, reported, u, tau_rw, torque_B, smc ? smc->status().rho : 0.0,
                       sigma, faults.flags, status},
                      n_));
  }

  const double h = dt_s_ / setup_.cfg.numerical.substeps;
  for (int k = 0; k < setup_.cfg.numerical.substeps; ++k) {
    x_ = model_.step(t_s + k * h, x_, u, h);  // Eqs. 4.4, 4.7, S-1 with e_a held
    ++plant_steps_;
  }
  const bool finite =
      x_.q_BL.allFinite() && x_.omega_BI_B_rad_s.allFinite() && x_.wheel_speed_rad_s.allFinite();
  if (!finite || model_.omega_BL_B_rad_s(x_).norm() > setup_.cfg.numerical.diverged_rate_rad_s) {
    diverged_at_s_ = t_s + dt_s_;
    return CycleResult::Stop;
  }
  return CycleResult::Ok;
}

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
      subplot("Angular velocity errors", "omega_e [rad/s]",
              series_set(records, "axis ", 3,
                         [](const auto& r, auto i) { return r.omega_e_B_rad_s[i]; })),
      subplot("Adaptive gain (Eq. 4.40)", "rho",
              series_set(records, "rho", 1, [](const auto& r, auto) { return r.rho; })),
      subplot(
          "Input voltage", "e_a [V]",
          series_set(records, "v", n, [](const auto& r, auto i) { return r.voltage_cmd_V[i]; })),
      subplot("Wheel speed", "Omega [rad/s]",
              series_set(records, "Omega", n,
                         [](const auto& r, auto i) { return r.wheel_speed_rad_s[i]; })),
  };
  for (auto& sp : fig.subplots) {
    for (const auto& f : faults) sp.vlines.push_back(f.start_s);
  }
  fig.height_px = 260 * static_cast<int>(fig.subplots.size()) + 60;
  std::string error;
  if (!write_figure_png(dir / "numerical.png", fig, &error)) errors.push_back(error);
}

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
          {"voltage_limit_V", std::isfinite(clamp) ? ordered_json(clamp) : ordered_json(nullptr)},
          {"switching",
           smc.switching == controllers::SwitchingFunction::sign ? "sgn" : "boundary_layer"},
          {"p0_Nm", smc.p0_Nm},
          {"p1_Nm", smc.p1_Nm},
          {"dead_zone_V", s.params.wheels[0].dead_zone_V}};
}

void write_summary(const std::filesystem::path& dir, const NumericalSetup& s,
                   const NumericalRunRequest& request, const NumericalRunResult& r) {
  ordered_json summary;
  summary["kind"] = "rwa";
  summary["plant"] = "numerical";
  summary["config"] = s.cfg.name;
  summary["setup"] = setup_json(s);
  summary["scenario"] =
      request.scenario.empty() ? ordered_json(nullptr) : ordered_json(request.scenario);
  ordered_json faults = ordered_json::array();
  for (const auto& f : request.faults) faults.push_back(f.text);
  summary["faults"] = faults;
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
  std::ofstream(dir / "summary.json") << summary.dump(2) << '\n';
}

}  // namespace

NumericalRunResult run_rwa_numerical(const NumericalRunRequest& request) {
  const RwaConfig& cfg = request.config;
  if (cfg.plant != SessionPlant::Numerical) {
    throw std::invalid_argument(cfg.source.string() +
                                ": session.plant is not \"numerical\" (the numerical study)");
  }
  const NumericalSetup setup = resolve_setup(cfg);
  check_faults(request.faults, setup.A.wheel_count());
  const double rows = cfg.duration_s / cfg.numerical.record_interval_s;
  if (rows > kMaxRecordedRows) {
    throw std::invalid_argument(cfg.source.string() + ": " + std::to_string(rows) +
                                " telemetry rows (duration_s / numerical.record_interval_s); at "
                                "most 1e6: raise numerical.record_interval_s");
  }

  NumericalRunResult result;
  result.dir = prepare_run_directory(cfg.out_dir, cfg.name, cfg.source);

  const auto period = std::chrono::nanoseconds(std::llround(cfg.numerical.step_s * 1e9));
  const auto cycles =
      static_cast<std::uint64_t>(std::llround(cfg.duration_s / cfg.numerical.step_s));
  RecorderOptions recorder_options;
  recorder_options.csv_path = result.dir / "telemetry.csv";
  recorder_options.channel_count = setup.A.wheel_count();
  // Room for every row: the manual clock outruns the recorder thread, nothing may be dropped.
  recorder_options.queue_capacity = static_cast<std::size_t>(rows) + 16;
  for (const auto& f : request.faults) recorder_options.fault_labels.push_back(f.text);
  RwaTelemetryRecorder recorder(recorder_options);
  recorder.start();

  NumericalLoop loop(setup, request.faults, recorder);
  timing::ManualClock clock;
  Scheduler scheduler(
      clock, LoopTiming{.period = period, .overrun = OverrunPolicy::CatchUp, .max_cycles = cycles});
  const auto wall_start = std::chrono::steady_clock::now();
  result.loop = scheduler.run(
      [&](timing::TimePoint, std::chrono::nanoseconds, std::uint64_t index) { return loop.cycle(index); });
  result.wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  recorder.stop();

  result.records = recorder.take_records();
  result.metrics = compute_rwa_metrics(result.records, cfg.settle_band_deg, 10.0);
  result.ratings = loop.ratings();
  result.diverged_at_s = loop.diverged_at_s();
  result.plant_steps = loop.plant_steps();
  const double simulated_s = static_cast<double>(result.loop.cycles) * cfg.numerical.step_s;
  result.real_time_factor = simulated_s / result.wall_s;
  result.steps_per_s = static_cast<double>(result.plant_steps) / result.wall_s;
  write_summary(result.dir, setup, request, result);
  if (request.write_plots) {
    std::vector<std::string> errors;
    write_numerical_figure(result.dir, setup, request.faults, result.records, errors);
    for (const auto& e : errors) std::fprintf(stderr, "plot not written: %s\n", e.c_str());
  }
  return result;
}

int run_numerical_session(const NumericalRunRequest& request) {
  const NumericalRunResult r = run_rwa_numerical(request);
  const NumericalSetup setup = resolve_setup(request.config);
  std::fprintf(stderr, "run directory: %s\n%s\n", r.dir.string().c_str(),
               setup_line(setup).c_str());
  const double band = qe_settle_band(request.config);
  const auto settling = qe_settling_time_s(r.records, band);
  std::fprintf(stderr,
               "|q_e| settling (2%% band %.4f): %s; max |Omega| %.1f rad/s, max |tau_rw| "
               "%.3g N m%s\n",
               band, settling ? (std::to_string(*settling) + " s").c_str() : "never",
               r.ratings.max_abs_wheel_speed_rad_s, r.ratings.max_abs_reaction_torque_Nm,
               r.ratings.exceeded() ? " (Table 4.3 ratings exceeded)" : "");
  std::fprintf(stderr, "speed: %.1f x real time, %.3g plant steps/s\n", r.real_time_factor,
               r.steps_per_s);
  if (r.diverged_at_s) {
    std::fprintf(stderr, "diverged at t = %.3f s\n", *r.diverged_at_s);
    return 2;
  }
  return 0;
}

std::optional<double> qe_settling_time_s(std::span<const RwaTelemetry> records, double band) {
  if (records.empty()) return std::nullopt;
  const auto qe_norm = [](const RwaTelemetry& r) {
    return Eigen::Vector3d(r.q_BL[0], r.q_BL[1], r.q_BL[2]).norm();
  };
  if (!(qe_norm(records.back()) <= band)) return std::nullopt;
  for (std::size_t k = records.size(); k-- > 0;) {
    if (!(qe_norm(records[k]) <= band)) return records[k + 1].t_s;
  }
  return records.front().t_s;
}

double envelope_decay_rate_1_s(std::span<const RwaTelemetry> records, double t_from_s,
                               double t_to_s, double sample_s) {
  std::vector<const RwaTelemetry*> samples;
  double next_s = t_from_s;
  for (const auto& r : records) {
    if (r.t_s + 1e-9 >= next_s && r.t_s <= t_to_s) {
      samples.push_back(&r);
      next_s += sample_s;
    }
  }
  if (samples.size() < 4) return std::nan("");
  const auto rows = static_cast<Eigen::Index>(3 * (samples.size() - 2));
  Eigen::MatrixXd M(rows, 2);
  Eigen::VectorXd b(rows);
  for (std::size_t k = 0; k + 2 < samples.size(); ++k) {
    for (std::size_t axis = 0; axis < 3; ++axis) {
      const auto row = static_cast<Eigen::Index>(3 * k + axis);
      M(row, 0) = samples[k + 1]->q_BL[axis];
      M(row, 1) = samples[k]->q_BL[axis];
      b(row) = samples[k + 2]->q_BL[axis];
    }
  }
  const Eigen::Vector2d a = M.colPivHouseholderQr().solve(b);  // q[k+2] = a1 q[k+1] + a2 q[k]
  return -std::log(-a(1)) / (2.0 * sample_s);                  // a2 = -|z|^2 = -e^{-2 zeta wn h}
}

}  // namespace hilstation::daemon
