#include "controllers/safe/safe_sliding_mode.hpp"

#include <cmath>

namespace hilstation::controllers {
namespace {

bool finite(const SafeBodyError& e, const SafeSpin& spin) noexcept {
  return std::isfinite(e.x_m) && std::isfinite(e.y_m) && std::isfinite(e.x_dot_m_s) &&
         std::isfinite(e.y_dot_m_s) && std::isfinite(spin.rate_rad_s) &&
         std::isfinite(spin.accel_rad_s2);
}

double sgn(double value) noexcept { return value > 0.0 ? 1.0 : (value < 0.0 ? -1.0 : 0.0); }

ThrustDirection direction_of(double force_N) noexcept {
  if (force_N > 0.0) return ThrustDirection::positive;
  if (force_N < 0.0) return ThrustDirection::negative;
  return ThrustDirection::off;
}

// f = U_eq - eta sgn(S) outside the dead band, 0 inside (the common shape of 3.66, 3.67, 3.73).
double switched_force_N(double surface, double equivalent_N, double eta_N,
                        double deadband) noexcept {
  return std::abs(surface) > deadband ? equivalent_N - eta_N * sgn(surface) : 0.0;
}

}  // namespace

std::optional<ConfigError> check_gains(const SafeSmcGains& g) noexcept {
  const double positives[] = {g.c1_1_s,   g.c2_1_s,       g.eta_x_N, g.eta_y_N,
                              g.eta_xy_N, g.deadband_m_s, g.mass_kg};
  for (double value : positives) {
    if (!std::isfinite(value)) return ConfigError::not_finite;
    if (value <= 0.0) return ConfigError::gain_not_positive;
  }
  if (!g.P.allFinite()) return ConfigError::not_finite;
  return std::nullopt;
}

// Thesis §3.3.2.2: fully actuated two-layer linear sliding surface and switching law.
SafeForceCommand safe_fully_actuated_law(const SafeBodyError& e, const SafeSpin& spin,
                                         const SafeSmcGains& g) noexcept {
  SafeForceCommand cmd;
  if (!finite(e, spin)) return cmd;
  const double w = spin.rate_rad_s;
  const double w_dot = spin.accel_rad_s2;
  cmd.valid = true;
  cmd.surface_x_m_s = e.x_dot_m_s + g.c1_1_s * e.x_m;  // Eq. 3.65
  cmd.surface_y_m_s = e.y_dot_m_s + g.c2_1_s * e.y_m;  // Eq. 3.65
  cmd.equivalent_force_B_N.x() =                       // S_x' = 0 with Eq. 3.62
      -g.mass_kg * (2.0 * w * e.y_dot_m_s + w * w * e.x_m + w_dot * e.y_m + g.c1_1_s * e.x_dot_m_s);
  cmd.equivalent_force_B_N.y() =  // S_y' = 0 with Eq. 3.63
      -g.mass_kg *
      (-2.0 * w * e.x_dot_m_s + w * w * e.y_m - w_dot * e.x_m + g.c2_1_s * e.y_dot_m_s);
  cmd.force_B_N.x() = switched_force_N(cmd.surface_x_m_s, cmd.equivalent_force_B_N.x(), g.eta_x_N,
                                       g.deadband_m_s);  // Eq. 3.66
  cmd.force_B_N.y() = switched_force_N(cmd.surface_y_m_s, cmd.equivalent_force_B_N.y(), g.eta_y_N,
                                       g.deadband_m_s);  // Eq. 3.67
  cmd.x = direction_of(cmd.force_B_N.x());
  cmd.y = direction_of(cmd.force_B_N.y());
  return cmd;
}

// Thesis §3.3.2.2: underactuated surface (Eq. 3.70) and switching law (Eq. 3.73), f_x = 0.
SafeForceCommand safe_underactuated_law(const SafeBodyError& e, const SafeSpin& spin,
                                        const SafeSmcGains& g) noexcept {
  SafeForceCommand cmd;
  if (!finite(e, spin)) return cmd;
  const SafeUnderactuatedModel model = safe_underactuated_model(spin.rate_rad_s);
  const Eigen::Vector3d x1(e.x_m, e.y_m, e.x_dot_m_s);
  const double x2 = e.y_dot_m_s;
  cmd.valid = true;
  cmd.surface_x_m_s = x2 + g.P.dot(x1);  // Eq. 3.70: S_xy = x2 + P x1
  // U_eq = -m_s [(P A11 + A21) x1 + (P A12 + A22) x2], A22 = 0 (spec §10.5)
  cmd.equivalent_force_B_N.y() =
      -g.mass_kg * ((g.P * model.A11 + model.A21).dot(x1) + g.P.dot(model.A12) * x2);
  cmd.force_B_N.y() = switched_force_N(cmd.surface_x_m_s, cmd.equivalent_force_B_N.y(), g.eta_xy_N,
                                       g.deadband_m_s);  // Eq. 3.73
  cmd.y = direction_of(cmd.force_B_N.y());
  return cmd;
}

// Eq. 3.69: x1 = [x, y, x'], x2 = y', constant spin w (w' = 0).
SafeUnderactuatedModel safe_underactuated_model(double w) noexcept {
  SafeUnderactuatedModel m;
  m.A11 << 0.0, 0.0, 1.0,  //
      0.0, 0.0, 0.0,       //
      w * w, 0.0, 0.0;
  m.A12 << 0.0, 1.0, 2.0 * w;
  m.A21 << 0.0, w * w, -2.0 * w;
  return m;
}

Eigen::Matrix3d safe_sliding_matrix(double spin_rate_rad_s, const Eigen::RowVector3d& P) noexcept {
  const SafeUnderactuatedModel m = safe_underactuated_model(spin_rate_rad_s);
  return m.A11 - m.A12 * P;  // Eq. 3.71
}

}  // namespace hilstation::controllers
