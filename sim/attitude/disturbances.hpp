#pragma once
// Thesis §4.1.4 and Eq. 4.11: the orbit rate in the body frame, gravity-gradient torque and the
// sinusoidal disturbance of [Cai et al. 2008]. Pure functions of time and state.

#include <Eigen/Core>

#include "sim/common/circular_orbit.hpp"
#include "sim/common/quaternion.hpp"

namespace hilstation::sim {


// Scale k_d multiplying the whole of Eq. 4.13 (spec FLAG-4). Thesis: 1 (as printed, >= 0.5 Nm per
// axis, ~60x the wheels' 8.68 mNm). Lab: 1e-4 (50 uNm amplitude). Torque is not the only limit:
// the 0.3 rad/s term stores 0.05 mNm / 0.3 rad/s = 1.7e-4 Nms, a +-17 rad/s swing of a 1e-5
// kg m^2 wheel, which keeps biased wheels clear of zero speed and their dead zone; 1e-3 swings
// them +-170 rad/s, through zero, every period.
inline constexpr double kThesisDisturbanceScale = 1.0;
inline constexpr double kLabDisturbanceScale = 1.0e-4;

// omega_LI in B components: C_BL [0, -omega_0, 0]^T (Eq. 4.11; y_o is minus the orbit normal).
Eigen::Vector3d orbit_rate_B_rad_s(const Quaternion& q_BL, double orbit_rate_rad_s) noexcept;
// The same from C_BL = dcm_from_quat(q_BL), for a caller that needs C_BL for more than this.
Eigen::Vector3d orbit_rate_B_rad_s(const Eigen::Matrix3d& C_BL, double orbit_rate_rad_s) noexcept;

// tau_g = 3 omega_0^2 [c3 x] Js c3, c3 = C_BL [0 0 1]^T the nadir direction in B (Eq. 4.12).
// inertia_B_kg_m2 is Js, the full spacecraft inertia (wheels included).
Eigen::Vector3d gravity_gradient_torque_B_Nm(const Quaternion& q_BL,
                                             const Eigen::Matrix3d& inertia_B_kg_m2,
                                             double orbit_rate_rad_s) noexcept;
Eigen::Vector3d gravity_gradient_torque_B_Nm(const Eigen::Matrix3d& C_BL,
                                             const Eigen::Matrix3d& inertia_B_kg_m2,
                                             double orbit_rate_rad_s) noexcept;

// tau_d = k_d (1/2 + |omega_BL|^2) [sin(0.8 t); cos(0.5 t); cos(0.3 t)] (Eq. 4.13), in N m
// (the thesis gives no unit; FLAG-4), t in s, omega_BL in rad/s.
Eigen::Vector3d sinusoidal_disturbance_B_Nm(double t_s, const Eigen::Vector3d& omega_BL_B_rad_s,
                                            double scale) noexcept;
// Eq. 4.13's time terms [sin(0.8 t); cos(0.5 t); cos(0.3 t)], and tau_d from them: an integrator
// evaluating several stages at one time computes the sines once.
Eigen::Vector3d disturbance_waves(double t_s) noexcept;
Eigen::Vector3d sinusoidal_disturbance_B_Nm(const Eigen::Vector3d& waves,
                                            const Eigen::Vector3d& omega_BL_B_rad_s,
                                            double scale) noexcept;

}  // namespace hilstation::sim
