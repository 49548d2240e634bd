#include "controllers/rwa/attitude_error.hpp"

namespace hilstation::controllers {

AttitudeError make_attitude_error(const sim::Quaternion& q_BL,
                                  const Eigen::Vector3d& omega_BL_B_rad_s,
                                  const Eigen::Vector3d& omega_LI_B_rad_s,
                                  const sim::Quaternion& q_BdL,
                                  const Eigen::Vector3d& omega_BdL_Bd_rad_s) noexcept {
  // Thesis §4.1.5: tracking error of B relative to B_d.
  AttitudeError error;
  error.q_e_BBd = sim::quat_error(q_BL, q_BdL);         // Eq. 4.14
  error.C_e_BBd = sim::dcm_from_quat(error.q_e_BBd);     // Eq. 4.15
  error.omega_e_B_rad_s = omega_BL_B_rad_s - error.C_e_BBd * omega_BdL_Bd_rad_s;  // Eq. 4.16
  error.q_BL = q_BL;
  error.omega_BL_B_rad_s = omega_BL_B_rad_s;
  error.omega_BI_B_rad_s = omega_BL_B_rad_s + omega_LI_B_rad_s;  // Eq. 4.9
  return error;
}

bool all_finite(const AttitudeError& error) noexcept {
  return error.q_e_BBd.allFinite() && error.C_e_BBd.allFinite() &&
         error.omega_e_B_rad_s.allFinite() && error.q_BL.allFinite() &&
         error.omega_BL_B_rad_s.allFinite() && error.omega_BI_B_rad_s.allFinite() &&
         error.feedforward_torque_B_Nm.allFinite();
}

}  // namespace hilstation::controllers
