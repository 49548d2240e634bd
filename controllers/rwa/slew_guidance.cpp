#include "controllers/rwa/slew_guidance.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>

namespace hilstation::controllers {

EigenaxisSlew::EigenaxisSlew(const sim::Quaternion& q_start_BL, const sim::Quaternion& q_target_BL,
                             const SlewLimits& limits) noexcept
    : q_target_BL_(q_target_BL), accel_rad_s2_(limits.accel_rad_s2) {
  assert(limits.rate_rad_s > 0.0 && limits.accel_rad_s2 > 0.0);
  // The start relative to the target, q_BT = q_BL (x) conj(q_TL) (Eq. 4.14), with q4 >= 0: the
  // short way round.
  sim::Quaternion q_BT = sim::quat_error(q_start_BL, q_target_BL);
  if (q_BT.w() < 0.0) q_BT = -q_BT;
  const double s = q_BT.head<3>().norm();
  angle_rad_ = 2.0 * std::atan2(s, q_BT.w());
  if (s > 0.0) axis_T_ = q_BT.head<3>() / s;
  // Rest to rest: accelerate and decelerate each cover w T_a / 2 = w^2 / a_peak.
  rate_rad_s_ = std::min(limits.rate_rad_s, std::sqrt(0.5 * angle_rad_ * accel_rad_s2_));
  accel_s_ = rate_rad_s_ > 0.0 ? 2.0 * rate_rad_s_ / accel_rad_s2_ : 0.0;
  coast_s_ = rate_rad_s_ > 0.0 ? std::max(0.0, angle_rad_ / rate_rad_s_ - accel_s_) : 0.0;
}

EigenaxisSlew::Progress EigenaxisSlew::progress_at(double t_s) const noexcept {
  const double pi = std::numbers::pi;
  const double a = accel_rad_s2_, Ta = accel_s_;
  // Accelerating: dv/dt = a sin^2(pi t / Ta), v = a (t/2 - Ta sin(2 pi t / Ta) / (4 pi)), x its
  // integral.
  const auto accelerating = [&](double t) {
    const double s = std::sin(pi * t / Ta);
    return Progress{
        .covered_rad = a * (0.25 * t * t + Ta * Ta * (std::cos(2.0 * pi * t / Ta) - 1.0) / (8.0 * pi * pi)),
        .rate_rad_s = a * (0.5 * t - Ta * std::sin(2.0 * pi * t / Ta) / (4.0 * pi)),
        .accel_rad_s2 = a * s * s};
  };
  if (t_s <= 0.0 || angle_rad_ <= 0.0) return {};
  if (t_s >= duration_s()) return {.covered_rad = angle_rad_};
  if (t_s < Ta) return accelerating(t_s);
  if (t_s < Ta + coast_s_) {
    return {.covered_rad = 0.5 * rate_rad_s_ * Ta + rate_rad_s_ * (t_s - Ta), .rate_rad_s = rate_rad_s_};
  }
  const Progress left = accelerating(duration_s() - t_s);  // the mirror image
  return {.covered_rad = angle_rad_ - left.covered_rad,
          .rate_rad_s = left.rate_rad_s,
          .accel_rad_s2 = -left.accel_rad_s2};
}

SlewReference EigenaxisSlew::at(double t_s) const noexcept {
  const Progress p = progress_at(t_s);
  SlewReference r;
  r.angle_to_go_rad = angle_rad_ - p.covered_rad;
  const sim::Quaternion q_DT = sim::quat_from_axis_angle(axis_T_, r.angle_to_go_rad);
  r.q_DL = sim::quat_multiply(q_DT, q_target_BL_);
  r.omega_DL_D_rad_s = -p.rate_rad_s * axis_T_;  // about e, toward the target
  r.omega_dot_DL_D_rad_s2 = -p.accel_rad_s2 * axis_T_;
  return r;
}

}  // namespace hilstation::controllers
