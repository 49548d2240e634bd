#include "controllers/formation/formation_smc.hpp"

#include <algorithm>
#include <cmath>

namespace hilstation::controllers {

struct FormationSmcController::Errors {
  Eigen::Vector3d eps;              // q - q_d
  Eigen::Vector3d deps;             // dq - dq_d
  Eigen::Vector3d drift_minus_ref;  // M(q, dq) - ddq_d
};

double formation_switching(FormationSwitching kind, double surface, double width) noexcept {
  switch (kind) {
    case FormationSwitching::Sign:
      return surface > 0.0 ? 1.0 : (surface < 0.0 ? -1.0 : 0.0);
    case FormationSwitching::Saturation:
      return std::clamp(surface / width, -1.0, 1.0);
    case FormationSwitching::Sigmoid:
      return surface / (std::abs(surface) + width);
  }
  return 0.0;
}

double signed_power(double value, double exponent) noexcept {
  return std::copysign(std::pow(std::abs(value), exponent), value);
}

FormationSmcConfig table_2_1_config(FormationLaw law) noexcept {
  FormationSmcConfig c;  // the defaults are Table 2.1's ASMC column
  c.law = law;
  if (law == FormationLaw::Antsmc) {
    c.surface_gain = Eigen::Vector3d::Constant(1e-3);
  }
  return c;
}

FormationSmcConfig lab_config(FormationLaw law) noexcept {
  FormationSmcConfig c = table_2_1_config(law);
  c.profile = GainProfile::lab;
  c.length_unit_m = 1.0;
  c.mass_adaptation_gain = 0.08e-6;                            // S.Y scales with L^2
  c.bound_adaptation_gain = Eigen::Vector3d::Constant(1e-10);  // S scales with L
  if (law == FormationLaw::Asmc) {
    c.surface_gain = Eigen::Vector3d::Constant(2e-3);
    c.boundary_layer = Eigen::Vector3d::Constant(1e-3);
  } else {
    c.surface_gain = Eigen::Vector3d::Constant(700.0);
    c.boundary_layer = Eigen::Vector3d::Constant(0.1);
  }
  return c;
}

namespace {

bool is_positive_odd(int v) { return v > 0 && v % 2 == 1; }

bool all_positive(const Eigen::Vector3d& v) { return (v.array() > 0.0).all(); }

}  // namespace

Result<FormationSmcController> FormationSmcController::make(const FormationSmcConfig& c,
                                                            const sim::DesignModel& model) {
  const bool finite = c.surface_gain.allFinite() && c.bound_adaptation_gain.allFinite() &&
                      c.switching_gain_N.allFinite() && c.boundary_layer.allFinite() &&
                      c.initial_bound_N.allFinite() && std::isfinite(c.mass_adaptation_gain) &&
                      std::isfinite(c.thrust_limit_N) && std::isfinite(c.length_unit_m) &&
                      std::isfinite(c.initial_mass_kg) && std::isfinite(model.orbit_rate_rad_s) &&
                      std::isfinite(model.leader_radius_m);
  if (!finite) {
    return unexpected(ConfigError::not_finite);
  }
  if (!all_positive(c.surface_gain) || !(c.mass_adaptation_gain > 0.0) ||
      !all_positive(c.bound_adaptation_gain) || !all_positive(c.switching_gain_N) ||
      !(c.length_unit_m > 0.0) || !(c.initial_mass_kg > 0.0) || !(model.leader_radius_m > 0.0)) {
    return unexpected(ConfigError::gain_not_positive);
  }
  if (c.switching != FormationSwitching::Sign && !all_positive(c.boundary_layer)) {
    return unexpected(ConfigError::boundary_layer_not_positive);
  }
  if (!(c.thrust_limit_N > 0.0)) {
    return unexpected(ConfigError::limit_not_positive);
  }
  if (c.law == FormationLaw::Antsmc &&
      (!is_positive_odd(c.p) || !is_positive_odd(c.q) || c.p <= c.q || c.p >= 2 * c.q)) {
    return unexpected(ConfigError::terminal_exponent_invalid);  // Eqs. 2.65, 2.74
  }
  return FormationSmcController(c, model);
}

FormationSmcController::FormationSmcController(const FormationSmcConfig& config,
                                               const sim::DesignModel& model)
    : config_(config), model_(model), estimates_{config.initial_mass_kg, config.initial_bound_N} {}

FormationSmcController::Errors FormationSmcController::errors_in_length_unit(
    const sim::RelativeState& X, const sim::FormationReferencePoint& ref) const noexcept {
  const double L = config_.length_unit_m;
  const Eigen::Vector3d M = sim::design_unforced_acceleration_m_s2(model_, X);  // Eq. 2.62
  return Errors{(X.head<3>() - ref.position_m) / L, (X.tail<3>() - ref.velocity_m_s) / L,
                (M - ref.acceleration_m_s2) / L};
}

Eigen::Vector3d FormationSmcController::switching_term_N(
    const Eigen::Vector3d& surface) const noexcept {
  Eigen::Vector3d sw;
  for (int i = 0; i < 3; ++i) {
    sw[i] = formation_switching(config_.switching, surface[i], config_.boundary_layer[i]);
  }
  return config_.switching_gain_N.cwiseProduct(sw);  // eta sgn(S), spec §6.4
}

// Thesis §2.2.3, with C = [Lambda I] on X-ordered errors (spec Q4) so that CB = I.
void FormationSmcController::asmc(const Errors& e, FormationSmcOutput& out) const noexcept {
  const Eigen::Vector3d& lambda = config_.surface_gain;
  const Eigen::Vector3d S = lambda.cwiseProduct(e.eps) + e.deps;              // Eqs. 2.32-2.33
  const Eigen::Vector3d Y = lambda.cwiseProduct(e.deps) + e.drift_minus_ref;  // C[AX+E-dX_d]
  out.surface = S;
  out.thrust_demand_N = -estimates_.mass_kg * config_.length_unit_m * Y - estimates_.bound_N -
                        switching_term_N(S);                             // Eq. 2.40
  out.estimate_rates.mass_kg = config_.mass_adaptation_gain * S.dot(Y);  // Eq. 2.41
  out.estimate_rates.bound_N = config_.bound_adaptation_gain.cwiseProduct(S);
}

// Thesis §2.2.4 with real odd roots (spec §6.3).
void FormationSmcController::antsmc(const Errors& e, FormationSmcOutput& out) const noexcept {
  const Eigen::Vector3d& C = config_.surface_gain;
  const double p = config_.p;
  const double q = config_.q;
  Eigen::Vector3d S;
  Eigen::Vector3d terminal_accel;  // (q/p) C^-1 deps^(2-p/q)
  Eigen::Vector3d gain;            // C deps^(p/q-1)
  for (int i = 0; i < 3; ++i) {
    S[i] = e.eps[i] + C[i] * signed_power(e.deps[i], p / q);  // Eq. 2.64
    terminal_accel[i] = (q / p) / C[i] * signed_power(e.deps[i], 2.0 - p / q);
    gain[i] = C[i] * std::pow(std::abs(e.deps[i]), (p - q) / q);  // Eq. 2.73
  }
  out.surface = S;
  out.thrust_demand_N =
      -estimates_.mass_kg * config_.length_unit_m * (e.drift_minus_ref + terminal_accel) -
      estimates_.bound_N - switching_term_N(S);  // Eq. 2.71
  const Eigen::Vector3d regressor = e.deps + (p / q) * gain.cwiseProduct(e.drift_minus_ref);
  out.estimate_rates.mass_kg = config_.mass_adaptation_gain * S.dot(regressor);  // Eq. 2.72
  out.estimate_rates.bound_N =
      (p / q) * config_.bound_adaptation_gain.cwiseProduct(gain).cwiseProduct(S);
}

FormationSmcOutput FormationSmcController::evaluate(
    const sim::RelativeState& X, const sim::FormationReferencePoint& ref) const noexcept {
  const Errors e = errors_in_length_unit(X, ref);
  FormationSmcOutput out;
  if (config_.law == FormationLaw::Asmc) {
    asmc(e, out);
  } else {
    antsmc(e, out);
  }
  out.thrust_N = sim::saturate_per_axis(out.thrust_demand_N, config_.thrust_limit_N);  // 2.27
  return out;
}

FormationSmcOutput FormationSmcController::step(const sim::RelativeState& X,
                                                const sim::FormationReferencePoint& ref,
                                                double dt_s) noexcept {
  const FormationSmcOutput out = evaluate(X, ref);
  estimates_.mass_kg += dt_s * out.estimate_rates.mass_kg;
  estimates_.bound_N += dt_s * out.estimate_rates.bound_N;
  return out;
}

}  // namespace hilstation::controllers
