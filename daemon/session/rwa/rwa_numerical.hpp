#pragma once
// Thesis §4.4: the numerical study of the reaction-wheel attitude laws (Cases I-III, faults of
// Eqs. 4.63, 4.65, 4.67; spec §11, §13.2). The plant is the spacecraft model with the DC-motor
// wheels of Eq. 4.27 integrated inside it (sim::WheelDrive::Voltage): the controller's voltages
// go straight into the motor model, with no board, tachometer or link. It runs through the same
// Scheduler as the HIL session on a ManualClock (design.md §4), one cycle per control step.
//
// Faults (spec §8.3), applied between the controller and the plant, unknown to the controller:
//   wheelN:bias=V   e_a,N += V                                    ("v_N = 0.1 + v_N")
//   wheelN:scale=G  gamma_N = 1 - G: the wheel delivers G of its torque   (FLAG-8 option a)
//   wheelN:fail     e_a,N = 0 and gamma_N = 1; Omega_N reported 0        (FLAG-9)
//   wheelN:short    shorted armature, back-EMF braking (FLAG-9 alternative)
// "Reported" speeds (what the controller and telemetry see) are the model's, except 0 for a
// failed wheel.
//
// Output in the run directory: config.toml (copy), telemetry.csv (daemon/telemetry/telemetry_recorder.hpp
// layout, one row per numerical.record_interval_s), summary.json (profile, step, limits, faults,
// the S1-S10 figures, Table 4.3 rating monitor, speed), numerical.png (Figs. 4.5-4.14 set).

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "daemon/config/rwa_config.hpp"
#include "daemon/core/fault_spec.hpp"
#include "daemon/core/scheduler.hpp"
#include "daemon/session/rwa/rwa_metrics.hpp"
#include "daemon/session/rwa/rwa_telemetry.hpp"

namespace hilstation::daemon {

struct NumericalRunRequest {
  RwaConfig config;               // plant must be Numerical; out_dir empty: runs/<name>-<UTC>
  std::vector<FaultSpec> faults;  // wheel bias, scale, fail or short only
  std::string scenario;           // preset name, for the summary
  bool write_plots = true;
};

// Table 4.3 ratings, checked on every step (S10). The thesis profile has no limiter, so
// exceeding them is reported, not prevented.
struct RatingMonitor {
  double speed_rating_rad_s = 0.0;  // 5000 rpm
  double torque_rating_Nm = 0.0;    // 8.68 mNm
  double max_abs_wheel_speed_rad_s = 0.0;
  double max_abs_reaction_torque_Nm = 0.0;
  double max_abs_voltage_V = 0.0;
  double time_over_speed_rating_s = 0.0;
  double time_over_torque_rating_s = 0.0;
  std::optional<double> first_over_speed_s;
  std::optional<double> first_over_torque_s;

  [[nodiscard]] bool exceeded() const noexcept {
    return first_over_speed_s.has_value() || first_over_torque_s.has_value();
  }
};

struct NumericalRunResult {
  std::filesystem::path dir;
  std::vector<RwaTelemetry> records;
  RwaRunMetrics metrics;
  RatingMonitor ratings;
  std::optional<double> diverged_at_s;  // state not finite or |omega_BL| > diverged_rate_rad_s
  std::uint64_t plant_steps = 0;        // RK4 steps
  TimingSnapshot loop;
  double wall_s = 0.0;
  double real_time_factor = 0.0;  // simulated seconds per wall-clock second
  double steps_per_s = 0.0;       // RK4 steps per wall-clock second
};

// Runs the study into the run directory. Throws std::invalid_argument / std::runtime_error for
// a request it cannot run (wrong plant, unsupported fault, J not positive definite, ...).
[[nodiscard]] NumericalRunResult run_rwa_numerical(const NumericalRunRequest& request);

// The CLI form: runs, prints the run directory and the headline numbers on stderr and returns
// the exit code (0 completed, 2 diverged).
int run_numerical_session(const NumericalRunRequest& request);

// |q_e| settling: the time of the first record after the last one with |q_e| > band (the first
// record's time if none is); nullopt if the last record is outside the band.
[[nodiscard]] std::optional<double> qe_settling_time_s(std::span<const RwaTelemetry> records,
                                                       double band);

// Envelope decay rate of a linear second-order response (zeta omega_n of Eq. 4.62) from the
// q_e components between t_from_s and t_to_s, sampled every sample_s: a least-squares fit of
// q[k+2] = a1 q[k+1] + a2 q[k] over the three axes gives a2 = -exp(-2 zeta omega_n h) for any
// pair of poles, damped oscillation or not. NaN if the window holds fewer than 4 samples.
[[nodiscard]] double envelope_decay_rate_1_s(std::span<const RwaTelemetry> records, double t_from_s,
                                             double t_to_s, double sample_s);

}  // namespace hilstation::daemon
