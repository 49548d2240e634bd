#pragma once
// Thesis §4.4: PD baseline used for comparison in numerical Cases I and II (Eqs. 4.60-4.62).
//
//   u_r = A^T [ omega_BI x (Js omega_BI + A Jw Omega) - D omega_e - K q_e ]     (4.60)
//   D = 2 zeta omega_n J,  K = omega_n^2 J,  t_s = 4 / (zeta omega_n)          (4.62)
//
// Stateless: dt_s is accepted for the common controller shape and ignored. The same output
// stage as the sliding-mode law (Eq. 4.28, limits, dead-zone compensation) follows.

#include <cstdint>

#include "controllers/rwa/attitude_command.hpp"
#include "controllers/rwa/attitude_error.hpp"
#include "controllers/rwa/sliding_mode_attitude_controller.hpp"
#include "controllers/rwa/wheel_distribution.hpp"
#include "controllers/rwa/wheel_drive.hpp"

namespace hilstation::controllers {

struct PdConfig {
  GainProfile profile = GainProfile::custom;
  double damping_ratio = 0.70;            // zeta (thesis, all simulations)
  double natural_frequency_rad_s = 0.35;  // omega_n (thesis, all simulations)
  Allocation allocation = Allocation::transpose;

  bool operator==(const PdConfig&) const = default;
};

// Validated PD gains for one inertia J (the J of Eq. 4.2 used in Eq. 4.61-4.62).
class PdGains {
 public:
  // zeta, omega_n > 0 and finite; J symmetric positive definite (FLAG-2: the printed
  // Js - A Jw A^T is not, for A1 and A2 with Jw = 1e-3).
  static Result<PdGains> make(const PdConfig& config, const Eigen::Matrix3d& inertia_B_kg_m2);

  [[nodiscard]] const PdConfig& config() const noexcept { return config_; }
  [[nodiscard]] const Eigen::Matrix3d& damping_Nm_s() const noexcept { return D_; }  // Eq. 4.62
  [[nodiscard]] const Eigen::Matrix3d& stiffness_Nm() const noexcept { return K_; }  // Eq. 4.62
  [[nodiscard]] double settling_time_s() const noexcept;                             // Eq. 4.62

 private:
  PdGains(const PdConfig& config, const Eigen::Matrix3d& D, const Eigen::Matrix3d& K)
      : config_(config), D_(D), K_(K) {}
  PdConfig config_;
  Eigen::Matrix3d D_;
  Eigen::Matrix3d K_;
};

struct PdStatus {
  GainProfile profile = GainProfile::custom;
  WheelMask torque_saturated;
  WheelMask voltage_saturated;
  bool input_rejected = false;
  std::uint64_t update_count = 0;
  std::uint64_t input_rejected_count = 0;
};

class PdAttitudeController {
 public:
  // spacecraft_inertia_B_kg_m2 is Js (with wheels), wheel_inertia_kg_m2 the axial Jw per wheel,
  // both for the gyroscopic term of Eq. 4.60. Wheel counts must match A (asserted).
  PdAttitudeController(const PdGains& gains, const WheelDistribution& A,
                       const WheelDriveStage& drive,
                       const Eigen::Matrix3d& spacecraft_inertia_B_kg_m2,
                       const WheelVector& wheel_inertia_kg_m2);

  AttitudeCommand update(const AttitudeError& error, const WheelVector& wheel_speed_rad_s,
                         double dt_s) noexcept;
  void reset() noexcept;
  [[nodiscard]] const PdStatus& status() const noexcept { return status_; }
  void set_wheel_effectiveness(const WheelVector& effectiveness) noexcept;

 private:
  PdGains gains_;
  WheelDistribution A_;
  WheelDriveStage drive_;
  Eigen::Matrix3d Js_;
  WheelVector Jw_;
  WheelVector effectiveness_;
  PdStatus status_;
};

}  // namespace hilstation::controllers
