#pragma once
// Null-space momentum management for redundant wheel sets (n > rank A; not in the thesis).
//
// With 4 wheels, A has a one-dimensional null space: wheel torques along it change no body
// torque, so nothing in the attitude law controls the wheel momentum along it, and it drifts
// (friction, bias faults, the A^T distribution) until a wheel saturates at 5000 rpm. This term
// adds, in that null space only,
//
//   tau_null = k * P * (J_w (Omega - Omega_target)),   P = S (I - A_e^+ A_e) S
//
// with A_e = A diag(e) the effective distribution and S the healthy-wheel selector, so that
// A_e * tau_null == 0 (the body torque is unchanged) and failed wheels get zero. tau_null is a
// reaction torque on the body (the tau_rw sign of Eq. 4.27); the wheel momentum changes by
// -tau_null, so the null-space part of J_w (Omega - Omega_target) decays with rate k.

#include "controllers/rwa/wheel_distribution.hpp"

namespace hilstation::controllers {

class NullSpaceMomentumManager {
 public:
  // gain_1_s >= 0 (0 disables); wheel_inertia_kg_m2 > 0 per wheel; target speed per wheel.
  static Result<NullSpaceMomentumManager> make(const WheelDistribution& A, double gain_1_s,
                                               const WheelVector& wheel_inertia_kg_m2,
                                               const WheelVector& target_speed_rad_s);

  // The null-space wheel torque [N m] for the given speeds and effectiveness (1 = healthy).
  [[nodiscard]] WheelVector torque_Nm(const WheelVector& wheel_speed_rad_s,
                                      const WheelVector& effectiveness) const noexcept;
  // The same from P = projector(effectiveness), for a caller that keeps P while the
  // effectiveness holds.
  [[nodiscard]] WheelVector torque_Nm(const WheelVector& wheel_speed_rad_s,
                                      const WheelMatrix& projector) const noexcept;
  // P of the header comment (n x n), exposed for tests.
  [[nodiscard]] WheelMatrix projector(const WheelVector& effectiveness) const noexcept;

  [[nodiscard]] double gain_1_s() const noexcept { return gain_1_s_; }

 private:
  NullSpaceMomentumManager(const WheelDistribution& A, double gain_1_s,
                           const WheelVector& wheel_inertia_kg_m2,
                           const WheelVector& target_speed_rad_s)
      : A_(A),
        gain_1_s_(gain_1_s),
        wheel_inertia_kg_m2_(wheel_inertia_kg_m2),
        target_speed_rad_s_(target_speed_rad_s) {}
  WheelDistribution A_;
  double gain_1_s_ = 0.0;
  WheelVector wheel_inertia_kg_m2_;
  WheelVector target_speed_rad_s_;
};

}  // namespace hilstation::controllers
