#pragma once
// Thesis §4.1.6: demanded wheel reaction torque -> armature voltage (Eq. 4.28), and the output
// stage that every attitude law shares: torque limit -> Eq. 4.28 -> dead-zone compensation ->
// voltage clamp, with per-wheel saturation flags.
//
// Eq. 4.28 is the exact inverse of the DC-motor model Eq. 4.27 with La neglected:
//   tau_rw = tau_f - Kt Ra^-1 (e_a - Kb Omega)     (4.27, reaction torque on the body)
//   e_a    = Kb Omega - Ra Kt^-1 (u_r - tau_f)      (4.28, so that tau_rw = u_r)
//   tau_f  = Nc sgn(s) + f s,  s = Omega * 60 / (2 pi) rpm, sgn(0) = 0 (4.25, FLAG-5)

#include <limits>
#include <optional>
#include <span>

#include "controllers/common/controller_types.hpp"
#include "controllers/rwa/dead_zone_compensator.hpp"
#include "sim/attitude/wheel_motor.hpp"

namespace hilstation::controllers {

// Friction torque Eq. 4.28 uses [N m]: Eq. 4.25 (sim::friction_torque_Nm) for Omega != 0; at
// Omega == 0 the wheel will break away in the direction of the motor torque, so tau_f is taken as
// -Nc sgn(u_r) (the friction the moving wheel will see; FLAG-5 decision). This keeps Eq. 4.28 the
// exact inverse of sim's wheel model (which has stiction at rest) for every Omega.
double inverse_model_friction_Nm(const sim::WheelMotorParams& motor, double torque_Nm,
                                 double wheel_speed_rad_s) noexcept;

// Eq. 4.28 for a set of wheels.
class TorqueToVoltage {
 public:
  static constexpr int kMaxMotors = kMaxWheels;
  // One entry per wheel (1..kMaxWheels); Kb, Kt, Ra > 0 and finite, Nc, f >= 0 and finite.
  // Only Kt, Kb, Ra, Nc and f are used: limits and dead zone belong to WheelDriveStage.
  static Result<TorqueToVoltage> make(std::span<const sim::WheelMotorParams> motors);
  // Table 4.1 wheels 1..wheel_count (wheel_count <= 4) via sim::wheel_motor_params.
  static TorqueToVoltage table_4_1(int wheel_count) noexcept;

  [[nodiscard]] int wheel_count() const noexcept { return count_; }
  [[nodiscard]] const sim::WheelMotorParams& motor(int wheel) const noexcept;

  // e_a(i) so that the Eq. 4.27 reaction torque equals torque_Nm(i) at speed Omega(i).
  [[nodiscard]] double voltage_V(int wheel, double torque_Nm,
                                 double wheel_speed_rad_s) const noexcept;
  [[nodiscard]] WheelVector voltage_V(const WheelVector& torque_Nm,
                                      const WheelVector& wheel_speed_rad_s) const noexcept;

 private:
  TorqueToVoltage() = default;
  sim::WheelMotorParams motors_[kMaxMotors]{};
  int count_ = 0;
};

struct WheelDriveLimits {
  double torque_limit_Nm = kUnlimited;  // per-wheel |u_r| clamp (Table 4.3: 8.68 mNm)
  double voltage_limit_V = kUnlimited;  // per-wheel |e_a| clamp (Table 4.3 module: 5 V)
  static constexpr double kUnlimited = std::numeric_limits<double>::infinity();

  bool operator==(const WheelDriveLimits&) const = default;
};

struct WheelDriveOutput {
  WheelVector wheel_torque_Nm;  // u_r after the torque limit (what Eq. 4.28 was fed)
  WheelVector wheel_voltage_V;  // final e_a: Eq. 4.28, dead-zone compensation, clamp
  WheelMask torque_saturated;
  WheelMask voltage_saturated;
};

class WheelDriveStage {
 public:
  // Limits must be > 0 (may be +inf); a dead-zone compensator must match the wheel count.
  static Result<WheelDriveStage> make(const TorqueToVoltage& motors, const WheelDriveLimits& limits,
                                      const std::optional<DeadZoneCompensator>& dead_zone);

  [[nodiscard]] WheelDriveOutput apply(const WheelVector& torque_Nm,
                                       const WheelVector& wheel_speed_rad_s) const noexcept;

  [[nodiscard]] int wheel_count() const noexcept { return motors_.wheel_count(); }
  [[nodiscard]] const TorqueToVoltage& motors() const noexcept { return motors_; }
  [[nodiscard]] const WheelDriveLimits& limits() const noexcept { return limits_; }
  [[nodiscard]] const std::optional<DeadZoneCompensator>& dead_zone() const noexcept {
    return dead_zone_;
  }

 private:
  WheelDriveStage(const TorqueToVoltage& motors, const WheelDriveLimits& limits,
                  const std::optional<DeadZoneCompensator>& dead_zone)
      : motors_(motors), limits_(limits), dead_zone_(dead_zone) {}
  TorqueToVoltage motors_;
  WheelDriveLimits limits_;
  std::optional<DeadZoneCompensator> dead_zone_;
};

}  // namespace hilstation::controllers
