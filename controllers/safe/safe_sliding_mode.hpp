#pragma once
// Thesis §3.3.2.2: the SAFE sliding-mode laws on the body-frame errors of Eq. 3.64.
//
// Fully actuated (two-layer linear surface):
//   S_x = x~' + c1 x~ ,  S_y = y~' + c2 y~                                         (3.65)
//   f_x = U_eqx - eta_x sgn(S_x) if |S_x| > delta, else 0                           (3.66)
//   f_y = U_eqy - eta_y sgn(S_y) if |S_y| > delta, else 0                           (3.67)
//   U_eqx = -m_s (2 w y~' + w^2 x~ + w' y~ + c1 x~')   (spec §10.5 [U]: S_x' = 0 with
//   U_eqy = -m_s (-2 w x~' + w^2 y~ - w' x~ + c2 y~')   Eqs. 3.62-3.63, target fixed)
// Underactuated (f_x = 0; Eqs. 3.68-3.73), x1 = [x~, y~, x~'], x2 = y~', w' = 0:
//   S_xy = x2 + P x1 = y~' + P1 x~ + P2 y~ + P3 x~'                                 (3.70)
//   f_y  = U_eq - eta_xy sgn(S_xy) if |S_xy| > delta, else 0                         (3.73)
//   U_eq = -m_s [(P A11 + A21) x1 + (P A12 + A22) x2]                 (spec §10.5 [U])
// w = theta' is the estimated spin rate, w' = theta'' (0 unless the caller knows better).
//
// The valves are on/off, so only the sign of each force reaches the thrusters (§10.6): every
// command carries a ThrustDirection per axis (off inside the dead band). A NaN or infinity in
// the input gives valid = false and both axes off (valves closed: the safe state).

#include <Eigen/Core>
#include <cstdint>
#include <optional>

#include "controllers/common/controller_types.hpp"
#include "controllers/safe/safe_tracking_error.hpp"

namespace hilstation::controllers {

struct SafeSmcGains {
  double c1_1_s = 0.1;  // §3.3.3
  double c2_1_s = 0.2;
  double eta_x_N = 1.0;
  double eta_y_N = 2.0;
  double eta_xy_N = 5.0;
  Eigen::RowVector3d P = Eigen::RowVector3d(0.0051, -0.0014, 1.4702);  // [1/s, 1/s, 1]
  double deadband_m_s = 0.006;  // delta, not given (spec G23): safe_gains.hpp
  double mass_kg = 12.0;        // m_s in U_eq
};

// gain_not_positive (c, eta, delta, mass) or not_finite.
[[nodiscard]] std::optional<ConfigError> check_gains(const SafeSmcGains& gains) noexcept;

enum class ThrustDirection : std::int8_t { negative = -1, off = 0, positive = 1 };

struct SafeSpin {
  double rate_rad_s = 0.0;    // theta'
  double accel_rad_s2 = 0.0;  // theta''
};

struct SafeForceCommand {
  bool valid = false;
  double surface_x_m_s = 0.0;  // S_x (fully actuated) or S_xy (underactuated)
  double surface_y_m_s = 0.0;  // S_y (fully actuated); 0 underactuated
  Eigen::Vector2d equivalent_force_B_N = Eigen::Vector2d::Zero();  // U_eq
  Eigen::Vector2d force_B_N = Eigen::Vector2d::Zero();             // f_x, f_y
  ThrustDirection x = ThrustDirection::off;
  ThrustDirection y = ThrustDirection::off;
};

// Eqs. 3.65-3.67.
SafeForceCommand safe_fully_actuated_law(const SafeBodyError& e, const SafeSpin& spin,
                                         const SafeSmcGains& gains) noexcept;
// Eqs. 3.70, 3.73 (f_x = 0 always).
SafeForceCommand safe_underactuated_law(const SafeBodyError& e, const SafeSpin& spin,
                                        const SafeSmcGains& gains) noexcept;

// Eq. 3.69 blocks for spin rate w: A11 (3x3), A12 (3x1), A21 (1x3); A22 = 0.
struct SafeUnderactuatedModel {
  Eigen::Matrix3d A11;
  Eigen::Vector3d A12;
  Eigen::RowVector3d A21;
};
SafeUnderactuatedModel safe_underactuated_model(double spin_rate_rad_s) noexcept;

// The sliding dynamics x~1' = (A11 - A12 P) x~1 on S_xy = 0 (Eq. 3.71).
Eigen::Matrix3d safe_sliding_matrix(double spin_rate_rad_s, const Eigen::RowVector3d& P) noexcept;

}  // namespace hilstation::controllers
