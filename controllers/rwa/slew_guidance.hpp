#pragma once
// Slew guidance (lab profile; docs/thesis-deviations.md): the reference attitude the attitude law
// tracks (Eqs. 4.14-4.16 with a desired frame D) on the way from the initial attitude to the
// target, an eigenaxis rotation whose rate and acceleration stay inside what the wheels give.
// The thesis steps the reference to the target at t = 0: the law then saturates, the rate error
// jumps and rings, and the slew is as fast as the switching term pushes it. Here the angle left
// to go, phi(t), runs from phi0 to 0 about the fixed axis e with a rate profile that is smooth in
// acceleration:
//     accelerate  a(t) = a_peak sin^2(pi t / T_a), 0 <= t <= T_a,  T_a = 2 w_max / a_peak
//     coast       at w_max
//     decelerate  the mirror image of the acceleration
// (a shorter slew peaks below w_max: w = sqrt(phi0 a_peak / 2)). The torque it asks for is
// J a_peak at most, the momentum J w_max.
//
//     q_DT(t) = [e sin(phi/2); cos(phi/2)],  q_DL = q_DT (x) q_TL,  omega_DL_D = -e |dphi/dt|
// Pure: no clock (the caller passes the session time).

#include <Eigen/Core>

#include "sim/common/quaternion.hpp"

namespace hilstation::controllers {

struct SlewLimits {
  double rate_rad_s = 0.15;    // w_max
  double accel_rad_s2 = 0.2;   // a_peak
};

struct SlewReference {
  sim::Quaternion q_DL = sim::quat_identity();              // desired attitude relative to L
  Eigen::Vector3d omega_DL_D_rad_s = Eigen::Vector3d::Zero();  // desired rate, in D
  Eigen::Vector3d omega_dot_DL_D_rad_s2 = Eigen::Vector3d::Zero();  // its derivative, in D
  double angle_to_go_rad = 0.0;                                // phi(t)
};

class EigenaxisSlew {
 public:
  // From q_start_BL to q_target_BL the short way round. Precondition: both limits > 0.
  EigenaxisSlew(const sim::Quaternion& q_start_BL, const sim::Quaternion& q_target_BL,
                const SlewLimits& limits) noexcept;

  // The reference at t_s seconds after the start (the target itself from duration_s() on).
  [[nodiscard]] SlewReference at(double t_s) const noexcept;

  [[nodiscard]] double duration_s() const noexcept { return 2.0 * accel_s_ + coast_s_; }
  [[nodiscard]] double angle_rad() const noexcept { return angle_rad_; }
  [[nodiscard]] double peak_rate_rad_s() const noexcept { return rate_rad_s_; }

 private:
  struct Progress {
    double covered_rad = 0.0, rate_rad_s = 0.0, accel_rad_s2 = 0.0;
  };
  // Angle covered, rate and acceleration at t along the profile.
  [[nodiscard]] Progress progress_at(double t_s) const noexcept;

  sim::Quaternion q_target_BL_;
  Eigen::Vector3d axis_T_ = Eigen::Vector3d::UnitX();  // e, in T (= in D: it is the fixed axis)
  double angle_rad_ = 0.0;   // phi0
  double rate_rad_s_ = 0.0;  // peak rate reached
  double accel_rad_s2_ = 0.0;
  double accel_s_ = 0.0;     // T_a
  double coast_s_ = 0.0;
};

}  // namespace hilstation::controllers
