#pragma once
// The SAFE control set-up as data (thesis §3.3.3 and the team's choices for what it omits), in
// the way gain_profiles.hpp does it for the RWA testbed.
//
// Printed (§3.3.3): c1 = 0.1, c2 = 0.2, eta_x = 1, eta_y = 2, eta_xy = 5,
// P = [0.0051, -0.0014, 1.4702], design spin 0.0033 rad/s, target (0, 0), start (0.06, -0.08).
// Chosen (spec G7, G17, G22, G23; docs/thesis-deviations.md "SAFE controllers (ch3 §3.3)"):
// delta = 6 mm/s, camera 20 Hz, control 10 Hz, pose tracker bandwidth 0.3 Hz, m_s = 12 kg.

#include <Eigen/Core>

#include "controllers/safe/safe_sliding_mode.hpp"

namespace hilstation::controllers {

enum class SafeConfiguration : std::uint8_t {
  fully_actuated,  // Eqs. 3.65-3.67, test A
  underactuated,   // Eqs. 3.68-3.73 (no body-x thrust), test B
};

struct SafeControlProfile {
  GainProfile profile = GainProfile::thesis;  // the printed gains; delta and rates are ours
  SafeSmcGains gains;
  double design_spin_rate_rad_s = 0.0033;  // §3.3.3, used to design P (Eq. 3.72)
  Eigen::Vector2d target_I_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d start_I_m = Eigen::Vector2d(0.06, -0.08);
  double camera_rate_Hz = 20.0;
  double control_rate_Hz = 10.0;
  double estimator_bandwidth_Hz = 0.3;
};

// The printed set-up (GainProfile::thesis).
SafeControlProfile safe_profile() noexcept;

// thesis: safe_profile(). lab: what the testbed runs with the vision tracker's 0.03 mm pose
// noise instead of the thesis' 25 mm camera (docs/thesis-deviations.md, "SAFE controllers"):
//   * the pose tracker at 2 Hz (0.3 Hz is for a 25 mm camera) and a dead band of 1 mm/s;
//   * underactuated: the printed design on a time scale kSafeLabTimeScale faster: the platform
//     spins k times faster (0.33 rad/s, a turn in 19 s), P1 and P2 [1/s] are k times larger,
//     P3 is unchanged, so every eigenvalue of the sliding dynamics (Eq. 3.72) is k times the
//     printed one (the slowest mode takes 10.2 s instead of 17 min). k also sets the hold band:
//     a platform at rest at r from the target, seen from the body spinning at w, has
//     x~' = w y~, y~' = -w x~, so Eq. 3.70 reads S_xy = (P1 - w) x~ + (P2 + P3 w) y~, a sinusoid
//     of amplitude k |(0.0051 - 0.0033, -0.0014 + 1.4702 * 0.0033)| r = k * 0.003893 r [1/s].
//     While that stays inside delta no valve fires, so the platform may come to rest anywhere
//     within r = delta / (k * 0.003893) of the target: 4.3 mm at k = 60 (the earlier choice,
//     whose 17 s mode had not even reached that by the end of a one-minute session), 2.57 mm at
//     k = 100. A larger k costs robustness: at rest the sliding mode needs
//     |U_eq| = m_s sqrt(1 + P3^2) w^2 r within the 0.1 N of a valve pair, r <= 43 mm at k = 100,
//     25 mm at k = 130 (whose band, 1.98 mm, meets 2 mm, but which diverged in the 2 of 4 HIL
//     runs made while the unit suite loaded the machine; docs/performance.md, "SAFE
//     underactuated hold"). The fully actuated law keeps the printed spin: its surfaces
//     (Eq. 3.65, c = 0.1-0.2 1/s) would read a fast spin as error rate and chase it;
//   * fully actuated: c1, c2 three times the printed 0.1, 0.2 1/s. At rest a surface
//     S = c x~ inside the dead band fires nothing, so the law holds |x~| <= delta / c: 10 mm with
//     the printed c and 1 mm/s, 3.3 mm with 0.3 1/s.
inline constexpr double kSafeLabTimeScale = 100.0;
inline constexpr double kSafeLabSurfaceScale = 3.0;
SafeControlProfile safe_profile(GainProfile profile, SafeConfiguration configuration) noexcept;

// The law of a configuration applied to one body-frame error.
SafeForceCommand safe_control_law(SafeConfiguration configuration, const SafeBodyError& e,
                                  const SafeSpin& spin, const SafeSmcGains& gains) noexcept;

}  // namespace hilstation::controllers
