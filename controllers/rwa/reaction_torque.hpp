#pragma once
// Thesis §4.3: the reaction torque of a wheel on the body, from its measured (smoothed and
// differentiated) speed, as the HIL loop feeds it into the simulated spacecraft.

#include <Eigen/Core>

namespace hilstation::controllers {

// S-1 (FLAG-1): tau_rw,i = -Jw,i (dOmega_i/dt + a_i^T domega_BI/dt), with the body's angular
// acceleration of the previous step (the current one is not known before the integration).
[[nodiscard]] inline double reaction_torque_Nm(double wheel_inertia_kg_m2,
                                               double wheel_accel_rad_s2,
                                               const Eigen::Vector3d& axis_B,
                                               const Eigen::Vector3d& omega_dot_BI_B_rad_s2) noexcept {
  return -wheel_inertia_kg_m2 * (wheel_accel_rad_s2 + axis_B.dot(omega_dot_BI_B_rad_s2));
}

}  // namespace hilstation::controllers
