#include "daemon/session/formation/formation_session.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>
#include <numbers>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "daemon/results/plot_support.hpp"
#include "daemon/results/summary_json.hpp"
#include "daemon/session/session_runner.hpp"
#include "daemon/session/session_support.hpp"
#include "daemon/telemetry/events_log.hpp"
#include "timing/clock.hpp"

namespace hilstation::daemon {

namespace {

using controllers::FormationLaw;
using controllers::FormationObserver;
using controllers::FormationRunResult;
using controllers::FormationStepRecord;
using controllers::UnderactuatedCase;
using nlohmann::ordered_json;

constexpr std::array<const char*, 3> kAxis = {"x", "y", "z"};
constexpr std::size_t kMaxPlotPoints = 20000;

// The configured law on the scenario, ready to step.
controllers::FormationRun make_run(const FormationConfig& c, const controllers::FormationScenario& sc) {
  const double n = sc.orbit.perigee_rate_rad_s();
  if (c.law == FormationLawChoice::Asmc || c.law == FormationLawChoice::Antsmc) {
    const FormationLaw law = c.law == FormationLawChoice::Asmc ? FormationLaw::Asmc
                                                                : FormationLaw::Antsmc;
    controllers::FormationSmcConfig gains = c.profile == controllers::GainProfile::thesis
                                                ? controllers::table_2_1_config(law)
                                                : controllers::lab_config(law);
    gains.thrust_limit_N = c.thrust_limit_N;
    auto ctl = controllers::FormationSmcController::make(gains,
                                                         sim::DesignModel::for_orbit(sc.orbit));
    if (!ctl) throw std::invalid_argument(c.name + ": the formation law rejects its gains");
    return controllers::FormationRun(sc, std::move(*ctl));
  }
  if (c.law == FormationLawChoice::None) {
    return controllers::FormationRun(sc, controllers::NoFormationControl{});
  }
  const UnderactuatedCase which = c.law == FormationLawChoice::CaseI
                                      ? UnderactuatedCase::NoRadialThrust
                                      : UnderactuatedCase::NoAlongTrackThrust;
  controllers::UnderactuatedConfig gains =
      controllers::table_3_2_config(which, c.reading, n, sc.step_s);  // Table 3.2
  gains.thrust_limit_m_s2 = c.thrust_limit_N / sc.follower_mass_kg;
  gains.reference_feedforward = c.reference_feedforward;
  const auto ctl = controllers::UnderactuatedFormationController::make(gains, n);
  if (!ctl) throw std::invalid_argument(c.name + ": the underactuated law rejects its gains");
  return controllers::FormationRun(sc, *ctl);
}

// One sample per Scheduler cycle on a manual clock, in the session skeleton's three phases (the
// same loop as every session, design.md §4), as fast as the CPU allows.
class FormationStudy final : public SessionBody {
 public:
  FormationStudy(controllers::FormationRun run, FormationObserver observer)
      : run_(std::move(run)), observer_(std::move(observer)) {}

  CycleResult read(const CycleTick&) noexcept override { return phase(run_.sense()); }
  CycleResult update(const CycleTick&) noexcept override { return phase(run_.control()); }
  CycleResult write(const CycleTick&) noexcept override { return phase(run_.actuate(observer_)); }
  std::string stop_reason() const override { return run_.result().finite ? "completed" : "diverged"; }

  [[nodiscard]] const controllers::FormationRun& run() const noexcept { return run_; }

 private:
  static CycleResult phase(bool go_on) noexcept { return go_on ? CycleResult::Ok : CycleResult::Stop; }

  controllers::FormationRun run_;
  FormationObserver observer_;
};

// Everything the session derives from the per-step records: metrics, events, files, plots.
class StepRecorder {
 public:
  StepRecorder(const FormationConfig& c, double orbit_s, const std::filesystem::path& dir)
      : config_(c), orbit_s_(orbit_s), dir_(dir) {
    const double steps = c.scenario.duration_orbits * orbit_s / c.scenario.step_s;
    plot_stride_ = std::max<long>(1, static_cast<long>(steps / kMaxPlotPoints));
    if (dir.empty()) return;
    events_ = std::make_unique<EventsLog>(dir / "events.log", clock_);
    csv_.open(dir / "telemetry.csv");
    if (!csv_) throw std::runtime_error("cannot write " + (dir / "telemetry.csv").string());
    csv_ << "t_s,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,xd_m,yd_m,zd_m,ex_m,ey_m,ez_m,"
            "ux_cmd_N,uy_cmd_N,uz_cmd_N,ux_N,uy_N,uz_N,m_hat_kg,gx_hat_N,gy_hat_N,gz_hat_N,"
            "effort_m2_s3\n";
    csv_.precision(10);
  }

  void on_step(const FormationStepRecord& r) {
    const Eigen::Vector3d e = r.state.head<3>() - r.reference.position_m;
    if (e.norm() > config_.converged_band_m) last_outside_s_ = r.t_s;
    last_t_s_ = r.t_s;
    track_saturation(r);
    track_faults(r.t_s);
    if (csv_.is_open() && r.t_s >= next_row_s_) {
      write_row(r, e);
      next_row_s_ += config_.record_interval_s;
    }
    if (step_index_++ % plot_stride_ == 0) keep_for_plots(r, e);
    progress_t_s_.store(r.t_s, std::memory_order_relaxed);
  }

  [[nodiscard]] const Eigen::Vector3d& saturation_time_s() const noexcept { return saturated_s_; }
  [[nodiscard]] std::optional<double> convergence_time_s() const noexcept {
    if (!last_outside_s_) return 0.0;
    if (*last_outside_s_ >= last_t_s_) return std::nullopt;
    return *last_outside_s_ + config_.scenario.step_s;
  }
  [[nodiscard]] double progress_t_s() const noexcept {
    return progress_t_s_.load(std::memory_order_relaxed);
  }
  // A figure that cannot be written is a warning in events.log: the run's data is on disk.
  void write_plots();
  [[nodiscard]] const std::vector<double>& plot_t_orbits() const noexcept { return t_orbits_; }
  [[nodiscard]] const std::vector<double>& plot_effort_m2_s3() const noexcept {
    return effort_m2_s3_;
  }

 private:
  void event(double t_s, EventLevel level, const std::string& category, const std::string& what) {
    if (events_) events_->write_at(t_s, level, category, what);
  }

  // One event per saturation interval: it starts at the first sample at the limit and ends once
  // the thrust has stayed below the limit for record_interval_s (a chattering law that keeps
  // touching the limit is one interval, not one line per sample).
  void track_saturation(const FormationStepRecord& r) {
    const double dt_s = config_.scenario.step_s;
    for (std::size_t a = 0; a < 3; ++a) {
      const auto i = static_cast<Eigen::Index>(a);
      if (std::abs(r.control.thrust_N[i]) >= config_.thrust_limit_N * (1.0 - 1e-9)) {
        saturated_s_[i] += dt_s;
        if (!last_at_limit_s_[a]) {
          event(r.t_s, EventLevel::Info, "saturation",
                std::string("u_") + kAxis[a] + " at the thrust limit");
        }
        last_at_limit_s_[a] = r.t_s;
      } else if (last_at_limit_s_[a] && r.t_s - *last_at_limit_s_[a] >= config_.record_interval_s) {
        event(*last_at_limit_s_[a] + dt_s, EventLevel::Info, "saturation",
              std::string("u_") + kAxis[a] + " below the thrust limit");
        last_at_limit_s_[a].reset();
      }
    }
  }

  void track_faults(double t_s) {
    fault_active_.resize(config_.faults.size(), false);
    for (std::size_t k = 0; k < config_.faults.size(); ++k) {
      const bool active = config_.faults[k].active_at(t_s);
      if (active == fault_active_[k]) continue;
      event(t_s, EventLevel::Warn, "fault",
            config_.faults[k].text + (active ? " active" : " cleared"));
      fault_active_[k] = active;
    }
  }

  void write_row(const FormationStepRecord& r, const Eigen::Vector3d& e) {
    csv_ << r.t_s;
    const auto put = [&](const auto& v) {
      for (Eigen::Index i = 0; i < v.size(); ++i) csv_ << ',' << v[i];
    };
    put(r.state);
    put(r.reference.position_m);
    put(e);
    put(r.control.thrust_N);
    put(r.applied_thrust_N);
    csv_ << ',' << r.estimates.mass_kg;
    put(r.estimates.bound_N);
    csv_ << ',' << r.control_effort_m2_s3 << '\n';
  }

  void keep_for_plots(const FormationStepRecord& r, const Eigen::Vector3d& e) {
    t_orbits_.push_back(r.t_s / orbit_s_);
    for (std::size_t a = 0; a < 3; ++a) {
      const auto i = static_cast<Eigen::Index>(a);
      error_m_[a].push_back(e[i]);
      thrust_mN_[a].push_back(1e3 * r.applied_thrust_N[i]);
      position_km_[a].push_back(r.state[i] / 1e3);
      reference_km_[a].push_back(r.reference.position_m[i] / 1e3);
    }
    effort_m2_s3_.push_back(r.control_effort_m2_s3);
  }

  const FormationConfig& config_;
  double orbit_s_;
  std::filesystem::path dir_;
  timing::ManualClock clock_;
  std::unique_ptr<EventsLog> events_;
  std::ofstream csv_;
  double next_row_s_ = 0.0;
  long plot_stride_ = 1;
  long step_index_ = 0;
  std::optional<double> last_outside_s_;
  double last_t_s_ = 0.0;
  Eigen::Vector3d saturated_s_ = Eigen::Vector3d::Zero();
  std::array<std::optional<double>, 3> last_at_limit_s_;  // inside a saturation interval
  std::vector<bool> fault_active_;
  std::atomic<double> progress_t_s_{0.0};
  std::vector<double> t_orbits_;
  std::array<std::vector<double>, 3> error_m_, thrust_mN_, position_km_, reference_km_;
  std::vector<double> effort_m2_s3_;
};

Subplot time_subplot(const std::string& title, const std::string& y_label, Series s,
                     const std::vector<double>& fault_orbits) {
  Subplot p;
  p.title = title;
  p.y_label = y_label;
  p.x_label = "time [orbits]";
  p.series.push_back(std::move(s));
  p.vlines = fault_orbits;
  if (!fault_orbits.empty()) p.vlines_label = "fault";
  return p;
}

void StepRecorder::write_plots() {
  std::vector<double> fault_orbits;
  for (const FaultSpec& f : config_.faults) {
    fault_orbits.push_back(f.start_s / orbit_s_);
    if (f.end_s) fault_orbits.push_back(*f.end_s / orbit_s_);
  }
  const double limit_mN = 1e3 * config_.thrust_limit_N;
  Figure errors, thrust, trajectory;
  errors.title = config_.title + ": tracking errors";
  thrust.title = config_.title + ": thrust";
  for (std::size_t a = 0; a < 3; ++a) {
    const std::string axis = kAxis[a];
    errors.subplots.push_back(time_subplot(axis + " - " + axis + "_d", "error [m]",
                                           make_series("e_" + axis, t_orbits_, error_m_[a]),
                                           fault_orbits));
    Subplot u = time_subplot("u_" + axis + " (applied)", "thrust [mN]",
                             make_series("u_" + axis, t_orbits_, thrust_mN_[a]), fault_orbits);
    u.hlines = {-limit_mN, limit_mN};
    u.hlines_label = "limit";
    thrust.subplots.push_back(std::move(u));
  }
  thrust.subplots.push_back(time_subplot("control effort J (Eq. 3.56)", "J [m²/s³]",
                                         make_series("J", t_orbits_, effort_m2_s3_), fault_orbits));
  // The follower against the reference in the LVLH plane of axes a (across) and b (up).
  const auto plane = [&](std::size_t a, std::size_t b) {
    static constexpr const char* kAxisName[3] = {"x (radial)", "y (along-track)", "z (cross-track)"};
    Subplot p;
    p.title = std::string(kAxis[a]) + "-" + kAxis[b] + " plane (LVLH)";
    p.x_label = std::string(kAxisName[a]) + " [km]";
    p.y_label = std::string(kAxisName[b]) + " [km]";
    p.series = {make_series("follower", position_km_[a], position_km_[b]),
                make_series("reference", reference_km_[a], reference_km_[b])};
    p.equal_aspect = true;
    return p;
  };
  trajectory.title = config_.title + ": trajectory";
  // The projected circular formation is a circle in the y-z plane (Eq. 2.9).
  trajectory.subplots = {plane(0, 1), plane(1, 2)};
  trajectory.height_px = 1500;
  PlotsResult plots;
  write_one(plots, dir_ / "errors.png", errors);
  write_one(plots, dir_ / "thrust.png", thrust);
  write_one(plots, dir_ / "trajectory.png", trajectory);
  for (const auto& error : plots.errors) event(last_t_s_, EventLevel::Warn, "plots", error);
}

ordered_json axes_json(const Eigen::Vector3d& v) {
  return {{"x", v.x()}, {"y", v.y()}, {"z", v.z()}};
}

ordered_json summary_json(const FormationConfig& c, const FormationSessionResult& r) {
  const sim::LeaderOrbit& orbit = c.scenario.orbit;
  const ordered_json faults = fault_texts(c.faults);
  ordered_json dv = axes_json(r.run.delta_v_per_orbit_m_s);
  dv["total"] = r.total_delta_v_per_orbit_m_s();
  return {
      {"kind", "formation"},
      {"name", c.name},
      {"title", c.title},
      {"law", to_string(c.law)},
      {"profile", to_string(c.profile)},
      {"table_3_2_reading",
       c.reading == controllers::Table3_2Reading::Corrected ? "corrected" : "printed"},
      {"eccentricity", orbit.eccentricity},
      {"orbit_period_s", r.run.orbit_period_s},
      {"orbits", r.orbits},
      {"step_s", c.scenario.step_s},
      {"thrust_limit_N", c.thrust_limit_N},
      {"faults", faults},
      {"finite", r.run.finite},
      {"steady_state_from_orbits", c.scenario.steady_state_from_orbits},
      {"steady_state_error_m", axes_json(r.run.max_steady_error_m)},
      {"final_error_m", axes_json(r.run.final_error_m)},
      {"delta_v_per_orbit_m_s", dv},
      {"control_effort_m2_s3", r.run.control_effort_m2_s3},
      {"saturation_time_s", axes_json(r.saturation_time_s)},
      {"converged_band_m", c.converged_band_m},
      {"convergence_time_s", optional_json(r.convergence_time_s)},
      {"final_estimates",
       {{"mass_kg", r.run.final_estimates.mass_kg},
        {"bound_N", axes_json(r.run.final_estimates.bound_N)}}},
      {"wall_s", r.wall_s},
      {"real_time_factor", r.real_time_factor},
      {"loop", study_loop_json(r.loop, 1.0 / c.scenario.step_s)},
  };
}

}  // namespace

FormationSessionResult run_formation(const FormationConfig& config,
                                     const FormationSessionOptions& options) {
  controllers::FormationScenario sc = config.scenario;
  sc.faults = thruster_faults(config.faults);
  FormationSessionResult result;
  if (options.write_outputs) {
    result.dir = prepare_run_directory(config.out_dir, config.name, config.source,
                                       formation_config_toml(config));
  }
  const double orbit_s = 2.0 * std::numbers::pi / sc.orbit.mean_motion_rad_s();
  StepRecorder recorder(config, orbit_s, result.dir);
  std::unique_ptr<ProgressLine> progress;
  if (options.progress) {
    progress = std::make_unique<ProgressLine>([&](std::string& text, double& t_s) {
      t_s = recorder.progress_t_s();
      char line[96];
      std::snprintf(line, sizeof line, "%s: orbit %.2f of %.2f", config.name.c_str(),
                    t_s / orbit_s, sc.duration_orbits);
      text = line;
      return true;
    });
  }
  FormationStudy study(make_run(config, sc),
                      [&](const FormationStepRecord& r) { recorder.on_step(r); });
  timing::ManualClock clock;
  const auto start = std::chrono::steady_clock::now();
  if (study.run().step_count() > 0) {
    result.loop = run_session(
                      study, {.clock = clock,
                              .timing = {.period = timing::from_s(sc.step_s),
                                         .max_cycles = static_cast<std::uint64_t>(study.run().step_count())},
                              .stop_on_signals = false})
                      .loop;
  }
  result.run = study.run().result();
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  progress.reset();
  result.orbits = sc.duration_orbits;
  result.saturation_time_s = recorder.saturation_time_s();
  result.convergence_time_s = recorder.convergence_time_s();
  result.effort_t_orbits = recorder.plot_t_orbits();
  result.effort_m2_s3 = recorder.plot_effort_m2_s3();
  result.real_time_factor = sc.duration_orbits * orbit_s / std::max(result.wall_s, 1e-9);
  if (options.write_outputs) {
    recorder.write_plots();
    std::ofstream(result.dir / "summary.json") << summary_json(config, result).dump(2) << '\n';
  }
  return result;
}

int run_formation_session(const FormationConfig& config, bool progress) {
  const FormationSessionResult r = run_formation(config, {.write_outputs = true, .progress = progress});
  const Eigen::Vector3d& e = r.run.max_steady_error_m;
  const Eigen::Vector3d& dv = r.run.delta_v_per_orbit_m_s;
  std::fprintf(stderr,
               "%s: %s, %.1f orbits in %.2f s (%.0fx real time)\n"
               "  steady-state |e| x/y/z: %.3g / %.3g / %.3g m\n"
               "  Delta V per orbit x/y/z: %.3g / %.3g / %.3g m/s (total %.3g)\n"
               "  control effort J (Eq. 3.56): %.3g m^2/s^3\n"
               "  run directory: %s\n",
               config.name.c_str(), r.run.finite ? "completed" : "DIVERGED (non-finite state)",
               r.orbits, r.wall_s, r.real_time_factor, e.x(), e.y(), e.z(), dv.x(), dv.y(),
               dv.z(), r.total_delta_v_per_orbit_m_s(), r.run.control_effort_m2_s3,
               r.dir.string().c_str());
  return session_exit_code(r.run.finite ? "completed" : "diverged", 0);
}

}  // namespace hilstation::daemon
