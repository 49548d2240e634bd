#include "sim/orbit/j2_perturbation.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace hilstation::sim {

Eigen::Matrix3d lvlh_to_eci(double raan_rad, double inclination_rad,
                            double argument_of_latitude_rad) noexcept {
  using Eigen::AngleAxisd;
  // T3 and T1 of Eq. 2.2 are the active rotations about z and x.
  return (AngleAxisd(raan_rad, Eigen::Vector3d::UnitZ()) *
          AngleAxisd(inclination_rad, Eigen::Vector3d::UnitX()) *
          AngleAxisd(argument_of_latitude_rad, Eigen::Vector3d::UnitZ()))
      .toRotationMatrix();  // Eq. 2.2
}

Eigen::Vector3d j2_acceleration_eci_m_s2(const Eigen::Vector3d& position_eci_m,
                                         double grav_param_m3_s2) noexcept {
  const double r = position_eci_m.norm();
  const double z2_r2 = position_eci_m.z() * position_eci_m.z() / (r * r);
  const double k =
      -1.5 * grav_param_m3_s2 * kEarthJ2 * kEarthRadius_m * kEarthRadius_m / std::pow(r, 5);
  return k * Eigen::Vector3d((1.0 - 5.0 * z2_r2) * position_eci_m.x(),
                             (1.0 - 5.0 * z2_r2) * position_eci_m.y(),
                             (3.0 - 5.0 * z2_r2) * position_eci_m.z());  // Eq. 2.13
}

Eigen::Vector3d differential_j2_lvlh_m_s2(const LeaderOrbit& orbit, double leader_radius_m,
                                          double true_anomaly_rad,
                                          const Eigen::Vector3d& relative_position_m) noexcept {
  const Eigen::Matrix3d T_IB =
      lvlh_to_eci(orbit.raan_rad, orbit.inclination_rad, orbit.arg_perigee_rad + true_anomaly_rad);
  const Eigen::Vector3d r_l(leader_radius_m, 0.0, 0.0);  // Eq. 2.10
  const Eigen::Vector3d R_l = T_IB * r_l;                // Eq. 2.12
  const Eigen::Vector3d R_f = T_IB * (r_l + relative_position_m);
  const Eigen::Vector3d dJ2 = j2_acceleration_eci_m_s2(R_f, orbit.grav_param_m3_s2) -
                              j2_acceleration_eci_m_s2(R_l, orbit.grav_param_m3_s2);
  return T_IB.transpose() * dJ2;  // Eq. 2.15 (Eq. 2.14 is Eq. 2.13 at R_f)
}

}  // namespace hilstation::sim
