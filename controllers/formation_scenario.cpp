#include "controllers/formation_scenario.hpp"

#include <cassert>
#include <cmath>
#include <numbers>

#include "sim/j2_perturbation.hpp"
#include "sim/rk4_integrator.hpp"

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

// The underactuated law behind the step()/estimates() interface of FormationSmcController.
struct UnderactuatedStep {
  const UnderactuatedFormationController& law;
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

template <class Law>
FormationRunResult run_scenario(const FormationScenario& scenario, Law& controller,
                                const FormationObserver& observer) {
  const double n_ref = scenario.orbit.mean_motion_rad_s();
  const sim::FormationSchedule schedule = schedule_of(scenario, n_ref);
  ThrusterFaultModel faults(scenario.faults);
  FormationRunResult result;
  result.orbit_period_s = 2.0 * std::numbers::pi / n_ref;
  const double dt_s = scenario.step_s;
  const auto step_count =
      static_cast<long>(std::llround(scenario.duration_orbits * result.orbit_period_s / dt_s));
  const double steady_from_s = scenario.steady_state_from_orbits * result.orbit_period_s;

  const sim::RelativeState X0 =
      scenario.initial_state.value_or(schedule.at(0.0).state() + scenario.initial_offset);
  sim::TrueOrbitState s = sim::true_state_at_perigee(scenario.orbit, X0);
  Eigen::Vector3d impulse_m_s = Eigen::Vector3d::Zero();
  for (long k = 0; k < step_count; ++k) {
    const double t_s = static_cast<double>(k) * dt_s;
    FormationStepRecord rec{t_s, sim::relative_state_of(s), schedule.at(t_s), {}, {},
                            {},  controller.estimates()};
    const Eigen::Vector3d error_m = rec.state.head<3>() - rec.reference.position_m;
    if (t_s >= steady_from_s) {
      result.max_steady_error_m = result.max_steady_error_m.cwiseMax(error_m.cwiseAbs());
    }
    rec.control = controller.step(rec.state, rec.reference, dt_s);
    rec.applied_thrust_N = faults.apply(t_s, rec.control.thrust_N);
    rec.disturbance_N = disturbance_N(scenario, n_ref, t_s, s);
    if (!rec.state.allFinite() || !rec.control.thrust_N.allFinite()) {
      result.finite = false;
      break;
    }
    if (observer) {
      observer(rec);
    }
    impulse_m_s += rec.applied_thrust_N.cwiseAbs() * dt_s / scenario.follower_mass_kg;
    const auto f = [&](double t, const sim::TrueOrbitState& x) {
      const Eigen::Vector3d force_N = rec.applied_thrust_N + disturbance_N(scenario, n_ref, t, x);
      return sim::true_model_derivative(scenario.orbit.grav_param_m3_s2, x, force_N,
                                        scenario.follower_mass_kg);
    };
    s = sim::Rk4Integrator::step(f, t_s, s, dt_s);
  }
  const double end_s = static_cast<double>(step_count) * dt_s;
  result.final_error_m = sim::relative_state_of(s).head<3>() - schedule.at(end_s).position_m;
  result.delta_v_per_orbit_m_s = impulse_m_s / scenario.duration_orbits;
  result.final_estimates = controller.estimates();
  return result;
}

}  // namespace

FormationRunResult run_formation_scenario(const FormationScenario& scenario,
                                          FormationSmcController controller,
                                          const FormationObserver& observer) {
  return run_scenario(scenario, controller, observer);
}

FormationRunResult run_formation_scenario(const FormationScenario& scenario,
                                          const UnderactuatedFormationController& controller,
                                          const FormationObserver& observer) {
  UnderactuatedStep law{controller, scenario.follower_mass_kg};
  return run_scenario(scenario, law, observer);
}

FormationRunResult run_formation_scenario(const FormationScenario& scenario, NoFormationControl,
                                          const FormationObserver& observer) {
  ZeroStep law;
  return run_scenario(scenario, law, observer);
}

}  // namespace hilstation::controllers
