#include "controllers/rwa/pd_attitude_controller.hpp"

#include <Eigen/Eigenvalues>
#include <cassert>
#include <cmath>
#include <limits>

namespace hilstation::controllers {

Result<PdGains> PdGains::make(const PdConfig& config, const Eigen::Matrix3d& J) {
  // Thesis §4.4: PD gains from damping ratio and natural frequency.
  const double zeta = config.damping_ratio;
  const double omega_n = config.natural_frequency_rad_s;
  if (!std::isfinite(zeta) || !std::isfinite(omega_n) || !J.allFinite()) {
    return unexpected(ConfigError::not_finite);
  }
  if (!(zeta > 0.0) || !(omega_n > 0.0)) {
    return unexpected(ConfigError::gain_not_positive);
  }
  if (!J.isApprox(J.transpose(), 1e-12) ||
      !(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(J).eigenvalues().minCoeff() > 0.0)) {
    return unexpected(ConfigError::inertia_not_positive_definite);
  }
  const Eigen::Matrix3d D = 2.0 * zeta * omega_n * J;  // Eq. 4.62
  const Eigen::Matrix3d K = omega_n * omega_n * J;     // Eq. 4.62
  return PdGains(config, D, K);
}

double PdGains::settling_time_s() const noexcept {
  return 4.0 / (config_.damping_ratio * config_.natural_frequency_rad_s);  // Eq. 4.62
}

PdAttitudeController::PdAttitudeController(const PdGains& gains, const WheelDistribution& A,
                                           const WheelDriveStage& drive,
                                           const Eigen::Matrix3d& spacecraft_inertia_B_kg_m2,
                                           const WheelVector& wheel_inertia_kg_m2)
    : gains_(gains),
      A_(A),
      drive_(drive),
      Js_(spacecraft_inertia_B_kg_m2),
      Jw_(wheel_inertia_kg_m2),
      effectiveness_(all_healthy(A.wheel_count())) {
  assert(drive_.wheel_count() == A_.wheel_count());
  assert(Jw_.size() == A_.wheel_count());
  reset();
}

void PdAttitudeController::reset() noexcept {
  status_ = PdStatus{};
  status_.profile = gains_.config().profile;
}

void PdAttitudeController::set_wheel_effectiveness(const WheelVector& effectiveness) noexcept {
  assert(effectiveness.size() == A_.wheel_count());
  effectiveness_ = effectiveness.cwiseMax(0.0).cwiseMin(1.0);
}

AttitudeCommand PdAttitudeController::update(const AttitudeError& error,
                                             const WheelVector& wheel_speed_rad_s,
                                             double /*dt_s*/) noexcept {
  // Thesis §4.4: PD baseline with gyroscopic compensation (Eq. 4.60).
  const int n = A_.wheel_count();
  assert(wheel_speed_rad_s.size() == n);
  if (reject_non_finite_input(status_, error, wheel_speed_rad_s)) {
    return rejected_command(gains_.config().profile, n);
  }
  AttitudeCommand command;
  command.profile = gains_.config().profile;

  const Eigen::Vector3d& w = error.omega_BI_B_rad_s;
  const Eigen::Vector3d H_B_Nms =
      Js_ * w + A_.matrix() * Jw_.cwiseProduct(wheel_speed_rad_s);  // Eq. 4.60 (Js w + A Jw Omega)
  const Eigen::Vector3d u_B = w.cross(H_B_Nms)                            // Eq. 4.60
                              - gains_.damping_Nm_s() * error.omega_e_B_rad_s  // Eq. 4.60 -D w_e
                              - gains_.stiffness_Nm() * error.q_e_BBd.head<3>()  // Eq. 4.60 -K q_e
                              + error.feedforward_torque_B_Nm;                   // lab: guidance
  WheelVector u_r;
  if (gains_.config().allocation == Allocation::transpose) {
    u_r = A_.matrix().transpose() * u_B;  // Eq. 4.60: A^T [...]
  } else {
    u_r = allocate_pseudo_inverse(A_, u_B, effectiveness_).wheel_torque_Nm;
  }
  const WheelDriveOutput drive = drive_.apply(u_r, wheel_speed_rad_s);  // Eq. 4.28 + limits
  command.valid = true;
  command.torque_request_B_Nm = u_B;
  command.wheel_torque_Nm = drive.wheel_torque_Nm;
  command.wheel_voltage_V = drive.wheel_voltage_V;
  command.torque_delivered_B_Nm = A_.matrix() * effectiveness_.asDiagonal() * drive.wheel_torque_Nm;
  status_.torque_saturated = drive.torque_saturated;
  status_.voltage_saturated = drive.voltage_saturated;
  return command;
}

}  // namespace hilstation::controllers
