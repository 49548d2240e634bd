#pragma once
// Thesis §2.3 and §3.2 offline: one formation study from a session file (daemon/config/formation_config),
// run by `hilstation simulate config/formation_X.toml` through controllers::run_formation_scenario
// (true model, RK4, the law held over each step). Offline only: `hilstation run` refuses it.
//
// Output in the run directory (daemon/session/session_support):
//   config.toml   the session file
//   telemetry.csv one row per record_interval_s: t, state, reference, error, thrust (commanded and
//                 applied), estimates
//   events.log    faults activating and clearing, saturation start and end per axis
//   summary.json  kind "formation": steady-state error per axis, Delta V per orbit per axis and in
//                 total, saturation time per axis, convergence time, orbits, speed, finite
//   errors.png    errors per axis vs orbits (Figs. 2.4, 2.6, 2.8-2.10, 3.2-3.7)
//   thrust.png    thrust per axis vs orbits
//   trajectory.png x-y plane against the reference (Figs. 2.7, 3.8-3.11 projected)

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <vector>

#include "controllers/formation/formation_scenario.hpp"
#include "daemon/config/formation_config.hpp"
#include "daemon/core/scheduler.hpp"

namespace hilstation::daemon {

struct FormationSessionOptions {
  bool write_outputs = true;  // false: metrics only (the results report)
  bool progress = false;      // progress line on stderr
};

struct FormationSessionResult {
  std::filesystem::path dir;  // empty when no outputs were written
  controllers::FormationRunResult run;
  double orbits = 0.0;
  Eigen::Vector3d saturation_time_s = Eigen::Vector3d::Zero();  // |commanded thrust| at N_i
  std::optional<double> convergence_time_s;  // |e| <= converged_band_m from here to the end
  double wall_s = 0.0;
  double real_time_factor = 0.0;  // simulated seconds per wall-clock second
  TimingSnapshot loop;            // the scheduler's, with the read / update / write phases
  // J(t) of Eq. 3.56 at the plot points (at most kMaxPlotPoints), time in orbits.
  std::vector<double> effort_t_orbits, effort_m2_s3;
  [[nodiscard]] double total_delta_v_per_orbit_m_s() const noexcept {
    return run.delta_v_per_orbit_m_s.sum();
  }
};

// Runs the study. Throws std::invalid_argument for a law the configuration cannot build.
[[nodiscard]] FormationSessionResult run_formation(const FormationConfig& config,
                                                   const FormationSessionOptions& options);

// The CLI form: runs with outputs, prints the run directory and the headline numbers, returns
// 0 (completed) or 2 (the state went non-finite).
int run_formation_session(const FormationConfig& config, bool progress);

}  // namespace hilstation::daemon
