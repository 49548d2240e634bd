#pragma once
// Thesis §4.1.5: attitude tracking errors (Eqs. 4.14-4.16), the one input type of the attitude
// controllers. Built once per cycle from the estimated and desired states.

#include <Eigen/Core>

#include "sim/common/quaternion.hpp"

namespace hilstation::controllers {

struct AttitudeError {
  sim::Quaternion q_e_BBd = sim::quat_identity();            // [q_e; q_4e], Eq. 4.14
  Eigen::Matrix3d C_e_BBd = Eigen::Matrix3d::Identity();     // Eq. 4.15, maps B_d -> B
  Eigen::Vector3d omega_e_B_rad_s = Eigen::Vector3d::Zero();  // Eq. 4.16
  // Raw states the laws also need: X = [q_v; omega_BL] of Eq. 4.38 (FLAG-11) and the
  // gyroscopic term of the PD law (Eq. 4.60).
  sim::Quaternion q_BL = sim::quat_identity();
  Eigen::Vector3d omega_BL_B_rad_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d omega_BI_B_rad_s = Eigen::Vector3d::Zero();
  // Lab (slew guidance): the torque the reference's own acceleration asks for, Js C_e
  // d(omega_d)/dt, which the laws add to their output; zero for a fixed target (the thesis).
  Eigen::Vector3d feedforward_torque_B_Nm = Eigen::Vector3d::Zero();

  bool operator==(const AttitudeError&) const = default;
};

// q_BL: body relative to LVLH; omega_BL_B: body rate relative to L in B; omega_LI_B: L's rate
// relative to inertial in B (Eq. 4.11); q_BdL, omega_BdL_Bd: desired attitude relative to L and
// desired rate in B_d components (spec §5).
AttitudeError make_attitude_error(const sim::Quaternion& q_BL,
                                  const Eigen::Vector3d& omega_BL_B_rad_s,
                                  const Eigen::Vector3d& omega_LI_B_rad_s,
                                  const sim::Quaternion& q_BdL = sim::quat_identity(),
                                  const Eigen::Vector3d& omega_BdL_Bd_rad_s =
                                      Eigen::Vector3d::Zero()) noexcept;

// True if every number in the error is finite.
bool all_finite(const AttitudeError& error) noexcept;

}  // namespace hilstation::controllers
