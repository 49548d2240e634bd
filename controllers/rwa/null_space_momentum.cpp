#include "controllers/rwa/null_space_momentum.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace hilstation::controllers {

Result<NullSpaceMomentumManager> NullSpaceMomentumManager::make(
    const WheelDistribution& A, double gain_1_s, const WheelVector& wheel_inertia_kg_m2,
    const WheelVector& target_speed_rad_s) {
  const int n = A.wheel_count();
  if (wheel_inertia_kg_m2.size() != n || target_speed_rad_s.size() != n) {
    return unexpected(ConfigError::wheel_count_out_of_range);
  }
  if (!std::isfinite(gain_1_s) || !wheel_inertia_kg_m2.allFinite() ||
      !target_speed_rad_s.allFinite()) {
    return unexpected(ConfigError::not_finite);
  }
  if (gain_1_s < 0.0) {
    return unexpected(ConfigError::gain_negative);
  }
  if (wheel_inertia_kg_m2.minCoeff() <= 0.0) {
    return unexpected(ConfigError::gain_not_positive);
  }
  return NullSpaceMomentumManager(A, gain_1_s, wheel_inertia_kg_m2, target_speed_rad_s);
}

WheelMatrix NullSpaceMomentumManager::projector(const WheelVector& effectiveness) const noexcept {
  const int n = A_.wheel_count();
  assert(effectiveness.size() == n);
  WheelVector e(n);
  WheelVector s(n);
  for (int i = 0; i < n; ++i) {
    const bool healthy = effectiveness(i) > kExcludedEffectiveness;
    e(i) = healthy ? std::min(effectiveness(i), 1.0) : 0.0;
    s(i) = healthy ? 1.0 : 0.0;
  }
  const DistributionMatrix A_e = A_.matrix() * e.asDiagonal();
  const WheelMatrix I = WheelMatrix::Identity(n, n);
  const WheelMatrix P_full = I - pseudo_inverse_3xn(A_e) * A_e;
  return s.asDiagonal() * P_full * s.asDiagonal();
}

WheelVector NullSpaceMomentumManager::torque_Nm(const WheelVector& wheel_speed_rad_s,
                                                const WheelVector& effectiveness) const noexcept {
  if (gain_1_s_ == 0.0) {
    return WheelVector::Zero(A_.wheel_count());
  }
  return torque_Nm(wheel_speed_rad_s, projector(effectiveness));
}

WheelVector NullSpaceMomentumManager::torque_Nm(const WheelVector& wheel_speed_rad_s,
                                                const WheelMatrix& projector) const noexcept {
  const int n = A_.wheel_count();
  assert(wheel_speed_rad_s.size() == n);
  if (gain_1_s_ == 0.0) {
    return WheelVector::Zero(n);
  }
  const WheelVector momentum_error_Nms =
      wheel_inertia_kg_m2_.cwiseProduct(wheel_speed_rad_s - target_speed_rad_s_);
  return gain_1_s_ * (projector * momentum_error_Nms);
}

}  // namespace hilstation::controllers
