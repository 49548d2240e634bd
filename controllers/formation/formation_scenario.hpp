#pragma once
// Thesis §2.3: one offline closed-loop run of a fully actuated formation controller on the true
// model (spec ch2 §6.5 per-step algorithm): reference -> law -> sat -> faults -> RK4 plant, the
// law held over each sample (zero-order hold), with Table 2.2 / 2.3 style metrics.
//
// "Orbit" as a time unit is T = 2 pi / n_ref with n_ref the references' rate (spec §7 [A]).

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <variant>
#include <vector>

#include "controllers/formation/formation_smc.hpp"
#include "controllers/formation/thruster_fault.hpp"
#include "controllers/formation/underactuated_formation.hpp"
#include "sim/orbit/formation_reference.hpp"
#include "sim/orbit/relative_orbit.hpp"

namespace hilstation::controllers {

enum class FormationDisturbance : std::uint8_t {
  None,
  Sinusoidal,      // Eq. 2.87 with n = n_ref (spec §5.3 [A])
  DifferentialJ2,  // Eqs. 2.10-2.15, times m_f (spec Q10)
};

struct FormationScenario {
  sim::LeaderOrbit orbit;
  double follower_mass_kg = 10.0;
  // Geometry k starts at start_orbits[k] orbits; same sizes, start_orbits[0] = 0 (assertion).
  std::vector<double> start_orbits = {0.0};
  std::vector<sim::FormationGeometry> geometries = {sim::FormationGeometry{}};
  // X(0) = X_d(0) + initial_offset (spec §4: 1 km or 100 m on each axis).
  sim::RelativeState initial_offset = sim::RelativeState::Zero();
  // Replaces X_d(0) + offset when set (F1: the follower starts at the leader).
  std::optional<sim::RelativeState> initial_state;
  FormationDisturbance disturbance = FormationDisturbance::Sinusoidal;
  std::vector<ThrusterFault> faults;  // times in s
  double duration_orbits = 10.0;
  double step_s = 0.1;                    // control sample = integration step
  double steady_state_from_orbits = 5.0;  // the max |e| window starts here (spec Q11)
};

// One sample, for observers (invariant checks, plots).
struct FormationStepRecord {
  double t_s = 0.0;
  sim::RelativeState state;  // X at t_s
  sim::FormationReferencePoint reference;
  FormationSmcOutput control;  // the law's output at t_s
  Eigen::Vector3d applied_thrust_N = Eigen::Vector3d::Zero();
  Eigen::Vector3d disturbance_N = Eigen::Vector3d::Zero();  // F_d at t_s
  FormationEstimates estimates;                             // before this sample's update
  double control_effort_m2_s3 = 0.0;  // J of Eq. 3.56 over [0, t_s): the Figs. 3.12-3.13 curve
};

struct FormationRunResult {
  double orbit_period_s = 0.0;
  Eigen::Vector3d max_steady_error_m = Eigen::Vector3d::Zero();  // Table 2.2
  // (1 / orbits) * integral |u_applied| / m_f dt per axis (spec Q11), Table 2.3.
  Eigen::Vector3d delta_v_per_orbit_m_s = Eigen::Vector3d::Zero();
  // Eq. 3.56: J = integral of |u_f|^2 dt over the run, u_f = applied thrust / m_f (the
  // specific force of Eq. 3.12), in m^2/s^3; Figs. 3.12-3.13 compare it over 10 orbits.
  double control_effort_m2_s3 = 0.0;
  Eigen::Vector3d final_error_m = Eigen::Vector3d::Zero();
  FormationEstimates final_estimates;
  bool finite = true;  // false if the state or command ever went non-finite (run stopped)
};

using FormationObserver = std::function<void(const FormationStepRecord&)>;

// Runs `controller` (a copy; its estimates start from its current ones) on `scenario`.
FormationRunResult run_formation_scenario(const FormationScenario& scenario,
                                          FormationSmcController controller,
                                          const FormationObserver& observer = {});

// Thesis §3.2: the same run for an underactuated follower. The law of Eq. 3.33 commands an
// acceleration (Eq. 3.12 has no 1/m_f); the thrusters deliver m_f times it, so the faults and
// the Delta V metric are the same as above. The record's surface is [S1, S2, 0] and its
// estimates stay at their defaults (the law adapts nothing).
FormationRunResult run_formation_scenario(const FormationScenario& scenario,
                                          const UnderactuatedFormationController& controller,
                                          const FormationObserver& observer = {});

// Thesis §3.2, Fig. 3.1: no control at all (the follower drifts on the true model).
struct NoFormationControl {};
FormationRunResult run_formation_scenario(const FormationScenario& scenario, NoFormationControl,
                                          const FormationObserver& observer = {});

// The same run one control sample at a time: run_formation_scenario() steps it to the end, and
// `hilstation simulate` steps it from the daemon's Scheduler on a manual clock (design.md §4).
class FormationRun {
 public:
  FormationRun(const FormationScenario& scenario, FormationSmcController controller);
  FormationRun(const FormationScenario& scenario, const UnderactuatedFormationController& controller);
  FormationRun(const FormationScenario& scenario, NoFormationControl);

  // One sample: law, faults, RK4 over step_s. False once the run is over (its duration
  // reached, or a non-finite state or command, which is not integrated). The same sample in the
  // three phases of a control cycle, as the daemon's Scheduler calls them (read, update, write):
  //   sense()    the state, the reference and the estimates at t (the steady-state error);
  //   control()  the law, the thruster faults and the disturbance; false for a non-finite state
  //              or command, which ends the run;
  //   actuate()  the record to `observer`, the Delta V and J sums, RK4 over step_s.
  // Each returns false once the run is over; step() is the three in order.
  bool step(const FormationObserver& observer = {});
  bool sense();
  bool control();
  bool actuate(const FormationObserver& observer = {});
  [[nodiscard]] bool done() const noexcept { return k_ >= step_count_ || !result_.finite; }
  [[nodiscard]] long step_count() const noexcept { return step_count_; }
  // The metrics so far (final error and Delta V per orbit of the whole scenario duration).
  [[nodiscard]] FormationRunResult result() const;

 private:
  // The underactuated law behind the step()/estimates() interface of FormationSmcController.
  struct UnderactuatedStep {
    UnderactuatedFormationController law;
    double mass_kg;
    FormationSmcOutput step(const sim::RelativeState& X, const sim::FormationReferencePoint& ref,
                            double /*dt_s*/) const noexcept {
      const UnderactuatedOutput u = law.command(X, ref);  // Eq. 3.33, clipped per axis
      FormationSmcOutput out;
      out.thrust_N = mass_kg * u.accel_cmd_m_s2;
      out.thrust_demand_N = out.thrust_N;
      out.surface.head<2>() = u.surface_m_s;
      return out;
    }
    [[nodiscard]] FormationEstimates estimates() const noexcept { return {}; }
  };
  struct ZeroStep {
    FormationSmcOutput step(const sim::RelativeState&, const sim::FormationReferencePoint&,
                            double) const noexcept {
      return {};
    }
    [[nodiscard]] FormationEstimates estimates() const noexcept { return {}; }
  };
  using Law = std::variant<FormationSmcController, UnderactuatedStep, ZeroStep>;
  FormationRun(const FormationScenario& scenario, Law law);
  [[nodiscard]] FormationEstimates estimates() const;

  FormationScenario scenario_;
  Law law_;
  double n_ref_;
  sim::FormationSchedule schedule_;
  ThrusterFaultModel faults_;
  FormationRunResult result_;
  long step_count_ = 0;
  long k_ = 0;
  double steady_from_s_ = 0.0;
  sim::TrueOrbitState state_;
  Eigen::Vector3d impulse_m_s_ = Eigen::Vector3d::Zero();
  FormationStepRecord rec_;  // the sample in progress, from sense() to actuate()
};

}  // namespace hilstation::controllers
