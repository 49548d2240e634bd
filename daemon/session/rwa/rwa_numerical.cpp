#include "daemon/session/rwa/rwa_numerical.hpp"

#include <Eigen/Dense>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <variant>

#include "daemon/session/host_faults.hpp"
#include "daemon/session/rwa/rwa_model.hpp"
#include "daemon/session/rwa/rwa_numerical_report.hpp"
#include "daemon/session/session_runner.hpp"
#include "daemon/session/session_support.hpp"
#include "sim/common/units.hpp"

namespace hilstation::daemon {
namespace {

constexpr double kMaxRecordedRows = 1e6;  // the recorder queue holds every row (288 B each)

bool numerical_fault_applies(const FaultSpec& f, int wheels) {
  const bool wheel_kind = f.kind == FaultKind::Bias || f.kind == FaultKind::Scale ||
                          f.kind == FaultKind::Fail || f.kind == FaultKind::Short;
  return f.target == FaultTarget::Wheel && wheel_kind && f.channel >= 1 && f.channel <= wheels;
}

// The faults active at one instant as plant input changes (spec §8.3), applied between the
// controller and the plant: e_a += bias, gamma = 1 - scale (FLAG-8 a), a failed wheel at 0 V
// with gamma = 1 (FLAG-9), a shorted one braking on its back-EMF (FLAG-9 alternative).
sim::SpacecraftInput plant_input(const ActiveHostFaults& a, const controllers::WheelVector& volts,
                                 int n) noexcept {
  sim::SpacecraftInput u;
  u.drive = sim::WheelDrive::Voltage;
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    u.voltage_V(i) = a.failed[k] ? 0.0 : volts(i) + a.bias[k];  // v_i = 0.1 + v_i
    u.loss_of_effectiveness(i) = a.failed[k] ? 1.0 : 1.0 - a.scale[k];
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
  const Eigen::Vector3d euler_deg = sim::euler321_from_quat(s.x.q_BL) * sim::kRadToDeg;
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

// The closed loop of one run, one control step per scheduler cycle:
//   read    the faults of this instant, the reported speeds and the attitude error (4.14-4.16)
//   update  the law (Eqs. 4.39/4.60 with 4.28)
//   write   faults between the law and the plant, the telemetry row, the plant over the step
//           (Eqs. 4.4, 4.7, S-1 with e_a held), and the divergence check.
class NumericalStudy final : public SessionBody {
 public:
  NumericalStudy(const NumericalSetup& setup, const std::vector<FaultSpec>& faults,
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
    ratings_.speed_rating_rad_s = sim::kRatedSpeed_rad_s;
    ratings_.torque_rating_Nm = sim::kRatedTorque_Nm;
  }

  CycleResult read(const CycleTick& tick) noexcept override;
  CycleResult update(const CycleTick& tick) noexcept override;
  CycleResult write(const CycleTick& tick) noexcept override;
  std::string stop_reason() const override { return diverged_at_s_ ? "diverged" : "completed"; }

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
  std::mt19937_64 loss_rng_;  // never drawn: check_host_faults refuses link:loss here
  sim::SpacecraftState x_;
  RatingMonitor ratings_;
  std::optional<double> diverged_at_s_;
  std::uint64_t plant_steps_ = 0;
  // Handed from phase to phase within one step.
  double t_s_ = 0.0;
  ActiveHostFaults active_;
  sim::WheelVector reported_;
  controllers::AttitudeError error_;
  controllers::AttitudeCommand command_;
};

CycleResult NumericalStudy::read(const CycleTick& tick) noexcept {
  t_s_ = static_cast<double>(tick.index) * dt_s_;
  active_ = active_host_faults(faults_, t_s_, loss_rng_);
  reported_ = x_.wheel_speed_rad_s;
  for (int i = 0; i < n_; ++i) {
    if (active_.failed[static_cast<std::size_t>(i)]) reported_(i) = 0.0;  // FLAG-9: Omega_i = 0
  }
  const double omega_0 = model_.params().orbit_rate_rad_s;
  error_ = controllers::make_attitude_error(x_.q_BL, model_.omega_BL_B_rad_s(x_),
                                            sim::orbit_rate_B_rad_s(x_.q_BL, omega_0));  // 4.14-4.16
  return CycleResult::Ok;
}

CycleResult NumericalStudy::update(const CycleTick&) noexcept {
  const controllers::WheelVector speeds = reported_;
  command_ = std::visit([&](auto& law) { return law.update(error_, speeds, dt_s_); }, law_);  // 4.39/4.60 + 4.28
  return CycleResult::Ok;
}

CycleResult NumericalStudy::write(const CycleTick& tick) noexcept {
  const sim::SpacecraftInput u = plant_input(active_, command_.wheel_voltage_V, n_);
  const sim::WheelVector tau_rw = model_.reaction_torque_Nm(x_, u);  // Eq. 4.27
  monitor(ratings_, t_s_, dt_s_, x_.wheel_speed_rad_s, tau_rw, u.voltage_V.head(n_));
  if (tick.index % record_every_ == 0) {
    const auto* smc = std::get_if<controllers::SlidingModeAttitudeController>(&law_);
    const Eigen::Vector3d sigma = smc ? smc->status().sigma_B_rad_s : Eigen::Vector3d::Zero();
    const Eigen::Vector3d torque_B = setup_.A.matrix() * tau_rw;
    std::uint32_t status = 0;
    if (x_.wheel_speed_rad_s.cwiseAbs().maxCoeff() > sim::kRatedSpeed_rad_s) {
      status |= rwa_status::kSpeedLimited;
    }
    if (std::visit([](const auto& law) { return law.status().voltage_saturated.any(); }, law_)) {
      status |= rwa_status::kVoltageLimited;
    }
    (void)recorder_.try_push(telemetry_row({t_s_, x_, error_, reported_, u, tau_rw, torque_B,
                                            smc ? smc->status().rho : 0.0, sigma, active_.flags,
                                            status},
                                           n_));
  }
  const double h = dt_s_ / setup_.cfg.numerical.substeps;
  for (int k = 0; k < setup_.cfg.numerical.substeps; ++k) {
    x_ = model_.step(t_s_ + k * h, x_, u, h);  // Eqs. 4.4, 4.7, S-1 with e_a held
    ++plant_steps_;
  }
  const bool finite =
      x_.q_BL.allFinite() && x_.omega_BI_B_rad_s.allFinite() && x_.wheel_speed_rad_s.allFinite();
  if (!finite || model_.omega_BL_B_rad_s(x_).norm() > setup_.cfg.numerical.diverged_rate_rad_s) {
    diverged_at_s_ = t_s_ + dt_s_;
    return CycleResult::Stop;
  }
  return CycleResult::Ok;
}

}  // namespace

NumericalRunResult run_rwa_numerical(const NumericalRunRequest& request) {
  const RwaConfig& cfg = request.config;
  if (cfg.plant != SessionPlant::Numerical) {
    throw std::invalid_argument(cfg.source.string() +
                                ": session.plant is not \"numerical\" (the numerical study)");
  }
  const NumericalSetup setup = resolve_numerical_setup(cfg);
  const int wheels = setup.A.wheel_count();
  const std::string study = "the numerical study with " + std::to_string(wheels) + " wheels";
  check_host_faults(request.faults,
                    {.session = study,
                     .takes = "the numerical plant has no board or link: it takes wheelN:bias, "
                              "wheelN:scale, wheelN:fail and wheelN:short for the wheels it has",
                     .applies = numerical_fault_applies,
                     .channels = wheels});
  const double rows = cfg.duration_s / cfg.numerical.record_interval_s;
  if (rows > kMaxRecordedRows) {
    throw std::invalid_argument(cfg.source.string() + ": " + std::to_string(rows) +
                                " telemetry rows (duration_s / numerical.record_interval_s); at "
                                "most 1e6: raise numerical.record_interval_s");
  }

  NumericalRunResult result;
  RwaConfig as_run = cfg;
  as_run.host_faults = fault_texts(request.faults);
  result.dir = prepare_run_directory(cfg.out_dir, cfg.name, cfg.source, rwa_config_toml(as_run));
  RecorderOptions recorder_options;
  if (cfg.output.telemetry) recorder_options.csv_path = result.dir / "telemetry.csv";
  recorder_options.channel_count = wheels;
  // Room for every row: the manual clock outruns the recorder thread, nothing may be dropped.
  recorder_options.queue_capacity = static_cast<std::size_t>(rows) + 16;
  recorder_options.fault_labels = fault_texts(request.faults);
  RwaTelemetryRecorder recorder(recorder_options);
  recorder.start();

  NumericalStudy study_loop(setup, request.faults, recorder);
  timing::ManualClock clock;
  const auto cycles =
      static_cast<std::uint64_t>(std::llround(cfg.duration_s / cfg.numerical.step_s));
  const auto wall_start = std::chrono::steady_clock::now();
  result.loop = run_session(study_loop, {.clock = clock,
                                         .timing = {.period = timing::from_s(cfg.numerical.step_s),
                                                    .overrun = OverrunPolicy::CatchUp,
                                                    .max_cycles = cycles},
                                         .stop_on_signals = false})
                    .loop;
  result.wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  recorder.stop();

  result.records = recorder.take_records();
  result.metrics = compute_rwa_metrics(result.records, cfg.settle_band_deg, 10.0);
  result.ratings = study_loop.ratings();
  result.diverged_at_s = study_loop.diverged_at_s();
  result.plant_steps = study_loop.plant_steps();
  const double simulated_s = static_cast<double>(result.loop.cycles) * cfg.numerical.step_s;
  result.real_time_factor = simulated_s / result.wall_s;
  result.steps_per_s = static_cast<double>(result.plant_steps) / result.wall_s;
  write_numerical_summary(result.dir, setup, request, result);
  if (request.write_plots && cfg.output.figures) {
    std::vector<std::string> errors;
    write_numerical_figure(result.dir, setup, request.faults, result.records, errors);
    for (const auto& e : errors) std::fprintf(stderr, "plot not written: %s\n", e.c_str());
  }
  return result;
}

int run_numerical_session(const NumericalRunRequest& request) {
  const NumericalRunResult r = run_rwa_numerical(request);
  const NumericalSetup setup = resolve_numerical_setup(request.config);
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
