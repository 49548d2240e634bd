#include "controllers/rwa/wheel_drive.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>

namespace hilstation::controllers {

namespace {

double sgn0(double x) noexcept { return x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : 0.0); }

}  // namespace

double inverse_model_friction_Nm(const sim::WheelMotorParams& motor, double torque_Nm,
                                 double wheel_speed_rad_s) noexcept {
  if (wheel_speed_rad_s != 0.0) {
    return sim::friction_torque_Nm(motor, wheel_speed_rad_s, 0.0);  // Eq. 4.25
  }
  return -motor.coulomb_friction_Nm * sgn0(torque_Nm);  // break-away direction (FLAG-5)
}

Result<TorqueToVoltage> TorqueToVoltage::make(std::span<const sim::WheelMotorParams> motors) {
  if (motors.empty() || motors.size() > static_cast<std::size_t>(kMaxMotors)) {
    return unexpected(ConfigError::wheel_count_out_of_range);
  }
  TorqueToVoltage map;
  for (std::size_t i = 0; i < motors.size(); ++i) {
    const sim::WheelMotorParams& m = motors[i];
    if (!std::isfinite(m.back_emf_constant_V_s_rad) || !std::isfinite(m.torque_constant_Nm_A) ||
        !std::isfinite(m.armature_resistance_ohm) || !std::isfinite(m.coulomb_friction_Nm) ||
        !std::isfinite(m.viscous_friction_Nm_s_rad)) {
      return unexpected(ConfigError::not_finite);
    }
    if (m.back_emf_constant_V_s_rad <= 0.0 || m.torque_constant_Nm_A <= 0.0 ||
        m.armature_resistance_ohm <= 0.0) {
      return unexpected(ConfigError::motor_constant_not_positive);
    }
    if (m.coulomb_friction_Nm < 0.0 || m.viscous_friction_Nm_s_rad < 0.0) {
      return unexpected(ConfigError::gain_negative);
    }
    map.motors_[i] = m;
  }
  map.count_ = static_cast<int>(motors.size());
  return map;
}

TorqueToVoltage TorqueToVoltage::table_4_1(int wheel_count) noexcept {
  assert(wheel_count >= 1 && wheel_count <= 4);
  TorqueToVoltage map;
  for (int i = 0; i < wheel_count; ++i) {
    map.motors_[i] = sim::wheel_motor_params(i + 1, sim::ModelProfile::Lab);
  }
  map.count_ = wheel_count;
  return map;
}

const sim::WheelMotorParams& TorqueToVoltage::motor(int wheel) const noexcept {
  assert(wheel >= 0 && wheel < count_);
  return motors_[wheel];
}

double TorqueToVoltage::voltage_V(int wheel, double torque_Nm,
                                  double wheel_speed_rad_s) const noexcept {
  // Thesis §4.1.6: voltage that makes the reaction torque of Eq. 4.27 equal u_r.
  const sim::WheelMotorParams& m = motor(wheel);
  const double tau_f = inverse_model_friction_Nm(m, torque_Nm, wheel_speed_rad_s);  // Eq. 4.25
  return m.back_emf_constant_V_s_rad * wheel_speed_rad_s -
         m.armature_resistance_ohm / m.torque_constant_Nm_A * (torque_Nm - tau_f);  // Eq. 4.28
}

WheelVector TorqueToVoltage::voltage_V(const WheelVector& torque_Nm,
                                       const WheelVector& wheel_speed_rad_s) const noexcept {
  assert(torque_Nm.size() == count_ && wheel_speed_rad_s.size() == count_);
  WheelVector e_a(count_);
  for (int i = 0; i < count_; ++i) {
    e_a(i) = voltage_V(i, torque_Nm(i), wheel_speed_rad_s(i));
  }
  return e_a;
}

Result<WheelDriveStage> WheelDriveStage::make(const TorqueToVoltage& motors,
                                              const WheelDriveLimits& limits,
                                              const std::optional<DeadZoneCompensator>& dead_zone) {
  if (std::isnan(limits.torque_limit_Nm) || std::isnan(limits.voltage_limit_V)) {
    return unexpected(ConfigError::not_finite);
  }
  if (!(limits.torque_limit_Nm > 0.0) || !(limits.voltage_limit_V > 0.0)) {
    return unexpected(ConfigError::limit_not_positive);
  }
  if (dead_zone.has_value() && dead_zone->wheel_count() != motors.wheel_count()) {
    return unexpected(ConfigError::wheel_count_out_of_range);
  }
  return WheelDriveStage(motors, limits, dead_zone);
}

WheelDriveOutput WheelDriveStage::apply(const WheelVector& torque_Nm,
                                        const WheelVector& wheel_speed_rad_s) const noexcept {
  const int n = wheel_count();
  assert(torque_Nm.size() == n && wheel_speed_rad_s.size() == n);
  WheelDriveOutput out;
  out.wheel_torque_Nm = torque_Nm;
  for (int i = 0; i < n; ++i) {
    const double limit = limits_.torque_limit_Nm;
    if (std::abs(torque_Nm(i)) > limit) {
      out.wheel_torque_Nm(i) = std::clamp(torque_Nm(i), -limit, limit);
      out.torque_saturated.set(static_cast<std::size_t>(i));
    }
  }
  out.wheel_voltage_V = motors_.voltage_V(out.wheel_torque_Nm, wheel_speed_rad_s);  // Eq. 4.28
  if (dead_zone_.has_value()) {
    WheelVector back_emf_V(n);
    for (int i = 0; i < n; ++i) {
      back_emf_V(i) = motors_.motor(i).back_emf_constant_V_s_rad * wheel_speed_rad_s(i);  // Eq. 4.22
    }
    out.wheel_voltage_V = dead_zone_->apply(out.wheel_voltage_V, back_emf_V);
  }
  for (int i = 0; i < n; ++i) {
    const double limit = limits_.voltage_limit_V;
    if (std::abs(out.wheel_voltage_V(i)) > limit) {
      out.wheel_voltage_V(i) = std::clamp(out.wheel_voltage_V(i), -limit, limit);
      out.voltage_saturated.set(static_cast<std::size_t>(i));
    }
  }
  return out;
}

}  // namespace hilstation::controllers
