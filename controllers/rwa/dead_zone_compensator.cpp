#include "controllers/rwa/dead_zone_compensator.hpp"

#include <cassert>
#include <cmath>

namespace hilstation::controllers {

Result<DeadZoneCompensator> DeadZoneCompensator::make(const WheelVector& dead_zone_V,
                                                      double ramp_V, DeadZoneShape shape) {
  if (dead_zone_V.size() < 1 || dead_zone_V.size() > kMaxWheels) {
    return unexpected(ConfigError::wheel_count_out_of_range);
  }
  if (!dead_zone_V.allFinite() || !std::isfinite(ramp_V)) {
    return unexpected(ConfigError::not_finite);
  }
  if (dead_zone_V.minCoeff() < 0.0 || ramp_V < 0.0) {
    return unexpected(ConfigError::gain_negative);
  }
  if (shape == DeadZoneShape::gap && ramp_V > dead_zone_V.minCoeff()) {
    return unexpected(ConfigError::limit_not_positive);
  }
  return DeadZoneCompensator(dead_zone_V, ramp_V, shape);
}

DeadZoneCompensator DeadZoneCompensator::table_4_1(int wheel_count, double ramp_V,
                                                   DeadZoneShape shape) {
  assert(wheel_count >= 1 && wheel_count <= 4 && ramp_V >= 0.0);
  WheelVector dz(wheel_count);
  for (int i = 0; i < wheel_count; ++i) {
    dz(i) = kTable41DeadZone_V[i];
  }
  return DeadZoneCompensator(dz, ramp_V, shape);
}

Result<DeadZoneCompensator> DeadZoneCompensator::from_motors(
    std::span<const sim::WheelMotorParams> motors, double ramp_V, DeadZoneShape shape) {
  if (motors.empty() || motors.size() > static_cast<std::size_t>(kMaxWheels)) {
    return unexpected(ConfigError::wheel_count_out_of_range);
  }
  WheelVector dz(static_cast<Eigen::Index>(motors.size()));
  for (std::size_t i = 0; i < motors.size(); ++i) {
    dz(static_cast<Eigen::Index>(i)) = motors[i].dead_zone_V;
  }
  return make(dz, ramp_V, shape);
}

double DeadZoneCompensator::apply(int wheel, double voltage_V, double back_emf_V) const noexcept {
  assert(wheel >= 0 && wheel < wheel_count());
  const double dz = dead_zone_V_(wheel);
  const double v = voltage_V;
  if (v == 0.0) {
    return 0.0;
  }
  if (shape_ == DeadZoneShape::shift) {
    if (std::abs(v) < ramp_V_) {  // then ramp_V_ > 0
      return v * (ramp_V_ + dz) / ramp_V_;
    }
    return v + std::copysign(dz, v);
  }
  // Gap: nearest reachable armature current. A command is kept kEdgeMargin_V clear of the band
  // edge: the voltage crosses the wire as float32 (1.15 becomes 1.1499999762) and a real board's
  // edge is not sharp, so a command exactly at the edge may leave the windings open.
  constexpr double kEdgeMargin_V = 0.01;
  const double outside_V = dz + kEdgeMargin_V;
  if (std::abs(v) >= outside_V) {
    return v;
  }
  if (std::abs(v) >= dz) {
    return std::copysign(outside_V, v);
  }
  const double drive_V = v - back_emf_V;  // Ra * demanded current
  if (std::abs(drive_V) < ramp_V_) {
    return 0.0;
  }
  const double edge_V = std::copysign(outside_V, v);
  return std::abs(edge_V - v) < std::abs(drive_V) ? edge_V : 0.0;
}

WheelVector DeadZoneCompensator::apply(const WheelVector& voltage_V,
                                       const WheelVector& back_emf_V) const noexcept {
  assert(voltage_V.size() == dead_zone_V_.size() && back_emf_V.size() == voltage_V.size());
  WheelVector out(voltage_V.size());
  for (Eigen::Index i = 0; i < voltage_V.size(); ++i) {
    out(i) = apply(static_cast<int>(i), voltage_V(i), back_emf_V(i));
  }
  return out;
}

}  // namespace hilstation::controllers
