#include "sim/attitude/disturbances.hpp"

#include <cmath>

namespace hilstation::sim {

Eigen::Vector3d orbit_rate_B_rad_s(const Quaternion& q_BL, double orbit_rate_rad_s) noexcept {
  return orbit_rate_B_rad_s(dcm_from_quat(q_BL), orbit_rate_rad_s);
}

Eigen::Vector3d orbit_rate_B_rad_s(const Eigen::Matrix3d& C_BL, double orbit_rate_rad_s) noexcept {
  return C_BL * Eigen::Vector3d(0.0, -orbit_rate_rad_s, 0.0);  // Eq. 4.11
}

Eigen::Vector3d gravity_gradient_torque_B_Nm(const Quaternion& q_BL,
                                             const Eigen::Matrix3d& inertia_B_kg_m2,
                                             double orbit_rate_rad_s) noexcept {
  return gravity_gradient_torque_B_Nm(dcm_from_quat(q_BL), inertia_B_kg_m2, orbit_rate_rad_s);
}

Eigen::Vector3d gravity_gradient_torque_B_Nm(const Eigen::Matrix3d& C_BL,
                                             const Eigen::Matrix3d& inertia_B_kg_m2,
                                             double orbit_rate_rad_s) noexcept {
  // Thesis §4.1.4: gravity-gradient torque.
  const Eigen::Vector3d c3 = C_BL.col(2);  // Eq. 4.12: c3 = C_BL [0 0 1]^T
  return 3.0 * orbit_rate_rad_s * orbit_rate_rad_s *
         c3.cross(inertia_B_kg_m2 * c3);  // Eq. 4.12: 3 w0^2 [c3 x] Js c3
}

Eigen::Vector3d disturbance_waves(double t_s) noexcept {
  return Eigen::Vector3d(std::sin(0.8 * t_s), std::cos(0.5 * t_s), std::cos(0.3 * t_s));  // 4.13
}

Eigen::Vector3d sinusoidal_disturbance_B_Nm(double t_s, const Eigen::Vector3d& omega_BL_B_rad_s,
                                            double scale) noexcept {
  return sinusoidal_disturbance_B_Nm(disturbance_waves(t_s), omega_BL_B_rad_s, scale);
}

Eigen::Vector3d sinusoidal_disturbance_B_Nm(const Eigen::Vector3d& waves,
                                            const Eigen::Vector3d& omega_BL_B_rad_s,
                                            double scale) noexcept {
  // Thesis §4.1.4: sinusoidal disturbance of [Cai et al. 2008], scaled by k_d (FLAG-4).
  const double gain = 0.5 + omega_BL_B_rad_s.squaredNorm();  // Eq. 4.13: (1/2 + |w_BL|^2)
  return scale * gain * waves;                               // Eq. 4.13
}

}  // namespace hilstation::sim
