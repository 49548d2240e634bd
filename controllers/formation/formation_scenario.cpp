#include "controllers/formation/formation_scenario.hpp"

#include <cassert>
#include <cmath>
#include <numbers>

#include "sim/common/rk4_integrator.hpp"
#include "sim/orbit/j2_perturbation.hpp"

namespace hilstation::controllers {

namespace {

sim::FormationSchedule schedule_of(const FormationScenario& scenario, double rate_rad_s) {
  assert(scenario.start_orbits.size() == scenario.geometries.size());
  const double orbit_s = 2.0 * std::numbers::pi / rate_rad_s;
  std::vector<sim::FormationStep> steps;
  for (std::size_t k = 0; k < scenario.geometries.size(); ++k) {
    steps.push_back({scenario.start_orbits[k] * orbit_s, scenario.geometries[k]});
  }
  return sim::FormationSchedule(rate_rad_s, std::move(steps));
}

Eigen::Vector3d disturbance_N(const FormationScenario& scenario, double rate_rad_s, double t_s,
                              const sim::TrueOrbitState& s) {
  switch (scenario.disturbance) {
    case FormationDisturbance::None:
      return Eigen::Vector3d::Zero();
    case FormationDisturbance::Sinusoidal:
      return sim::sinusoidal_formation_disturbance_N(t_s, rate_rad_s);  // Eq. 2.87
    case FormationDisturbance::DifferentialJ2:
      return scenario.follower_mass_kg *
             sim::differential_j2_lvlh_m_s2(scenario.orbit, s[sim::kLeaderRadius],
                                            s[sim::kTrueAnomaly],
                                            sim::relative_state_of(s).head<3>());  // Eq. 2.15
  }
  return Eigen::Vector3d::Zero();
}

}  // namespace

FormationRun::FormationRun(const FormationScenario& scenario, FormationSmcController controller)
    : FormationRun(scenario, Law(std::move(controller))) {}

FormationRun::FormationRun(const FormationScenario& scenario,
                           const UnderactuatedFormationController& controller)
    : FormationRun(scenario, Law(UnderactuatedStep{controller, scenario.follower_mass_kg})) {}

FormationRun::FormationRun(const FormationScenario& scenario, NoFormationControl)
    : FormationRun(scenario, Law(ZeroStep{})) {}

FormationRun::FormationRun(const FormationScenario& scenario, Law law)
    : scenario_(scenario),
      law_(std::move(law)),
      n_ref_(scenario.orbit.mean_motion_rad_s()),
      schedule_(schedule_of(scenario, n_ref_)),
      faults_(scenario.faults) {
  result_.orbit_period_s = 2.0 * std::numbers::pi / n_ref_;
  step_count_ = static_cast<long>(
      std::llround(scenario.duration_orbits * result_.orbit_period_s / scenario.step_s));
  steady_from_s_ = scenario.steady_state_from_orbits * result_.orbit_period_s;
  const sim::RelativeState X0 =
      scenario.initial_state.value_or(schedule_.at(0.0).state() + scenario.initial_offset);
  state_ = sim::true_state_at_perigee(scenario.orbit, X0);
}

FormationEstimates FormationRun::estimates() const {
  return std::visit([](const auto& law) { return law.estimates(); }, law_);
}

bool FormationRun::step(const FormationObserver& observer) {
  return sense() && control() && actuate(observer);
}

bool FormationRun::sense() {
  if (done()) return false;
  const double t_s = static_cast<double>(k_) * scenario_.step_s;
  rec_.t_s = t_s;
  rec_.state = sim::relative_state_of(state_);
  rec_.reference = schedule_.at(t_s);
  rec_.estimates = estimates();
  rec_.control_effort_m2_s3 = result_.control_effort_m2_s3;
  const Eigen::Vector3d error_m = rec_.state.head<3>() - rec_.reference.position_m;
  if (t_s >= steady_from_s_) {
    result_.max_steady_error_m = result_.max_steady_error_m.cwiseMax(error_m.cwiseAbs());
  }
  return true;
}

bool FormationRun::control() {
  const double dt_s = scenario_.step_s;
  rec_.control =
      std::visit([&](auto& law) { return law.step(rec_.state, rec_.reference, dt_s); }, law_);
  rec_.applied_thrust_N = faults_.apply(rec_.t_s, rec_.control.thrust_N);
  rec_.disturbance_N = disturbance_N(scenario_, n_ref_, rec_.t_s, state_);
  if (!rec_.state.allFinite() || !rec_.control.thrust_N.allFinite()) {
    result_.finite = false;
    return false;
  }
  return true;
}

bool FormationRun::actuate(const FormationObserver& observer) {
  const double dt_s = scenario_.step_s;
  if (observer) observer(rec_);
  const Eigen::Vector3d specific_force_m_s2 = rec_.applied_thrust_N / scenario_.follower_mass_kg;
  impulse_m_s_ += specific_force_m_s2.cwiseAbs() * dt_s;
  result_.control_effort_m2_s3 += specific_force_m_s2.squaredNorm() * dt_s;  // Eq. 3.56, ZOH
  const Eigen::Vector3d applied_N = rec_.applied_thrust_N;
  const auto f = [&](double t, const sim::TrueOrbitState& x) {
    const Eigen::Vector3d force_N = applied_N + disturbance_N(scenario_, n_ref_, t, x);
    return sim::true_model_derivative(scenario_.orbit.grav_param_m3_s2, x, force_N,
                                      scenario_.follower_mass_kg);
  };
  state_ = sim::Rk4Integrator::step(f, rec_.t_s, state_, dt_s);
  ++k_;
  return !done();
}

FormationRunResult FormationRun::result() const {
  FormationRunResult r = result_;
  const double end_s = static_cast<double>(k_) * scenario_.step_s;
  r.final_error_m = sim::relative_state_of(state_).head<3>() - schedule_.at(end_s).position_m;
  r.delta_v_per_orbit_m_s = impulse_m_s_ / scenario_.duration_orbits;
  r.final_estimates = estimates();
  return r;
}

namespace {

template <class Controller>
FormationRunResult run_to_end(const FormationScenario& scenario, Controller&& controller,
                              const FormationObserver& observer) {
  FormationRun run(scenario, std::forward<Controller>(controller));
  while (run.step(observer)) {
  }
  return run.result();
}

}  // namespace

FormationRunResult run_formation_scenario(const FormationScenario& scenario,
                                          FormationSmcController controller,
                                          const FormationObserver& observer) {
  return run_to_end(scenario, std::move(controller), observer);
}

FormationRunResult run_formation_scenario(const FormationScenario& scenario,
                                          const UnderactuatedFormationController& controller,
                                          const FormationObserver& observer) {
  return run_to_end(scenario, controller, observer);
}

FormationRunResult run_formation_scenario(const FormationScenario& scenario, NoFormationControl,
                                          const FormationObserver& observer) {
  return run_to_end(scenario, NoFormationControl{}, observer);
}

}  // namespace hilstation::controllers
