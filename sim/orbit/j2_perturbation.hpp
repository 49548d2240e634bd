#pragma once
// Thesis §2.1.5: differential J2 acting on the follower relative to the leader (Eqs. 2.10-2.15).
// SI units; R_e is not given by the thesis (spec Q8): 6378 km, consistent with r_p = 6878 km at
// 500 km altitude. Eq. 2.15 yields an acceleration; the force on the follower is m_f times it
// (spec Q10).

#include <Eigen/Core>

#include "sim/orbit/relative_orbit.hpp"

namespace hilstation::sim {

inline constexpr double kEarthJ2 = 1.08263e-3;      // Eq. 2.13
inline constexpr double kEarthRadius_m = 6378.0e3;  // spec Q8 [A]

// T_IB = T3(Omega) T1(i) T3(omega + theta) (Eqs. 2.2, 2.11): LVLH components -> ECI components.
Eigen::Matrix3d lvlh_to_eci(double raan_rad, double inclination_rad,
                            double argument_of_latitude_rad) noexcept;

// Eq. 2.13: J2 acceleration at ECI position R.
Eigen::Vector3d j2_acceleration_eci_m_s2(const Eigen::Vector3d& position_eci_m,
                                         double grav_param_m3_s2) noexcept;

// Eq. 2.15: T_IB^T [J2(R_f) - J2(R_l)], in LVLH, for the leader at (r_l, theta) on `orbit` and
// the follower at relative position rho (LVLH).
Eigen::Vector3d differential_j2_lvlh_m_s2(const LeaderOrbit& orbit, double leader_radius_m,
                                          double true_anomaly_rad,
                                          const Eigen::Vector3d& relative_position_m) noexcept;

}  // namespace hilstation::sim
