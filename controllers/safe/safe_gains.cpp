#include "controllers/safe/safe_gains.hpp"

namespace hilstation::controllers {

SafeControlProfile safe_profile() noexcept { return SafeControlProfile{}; }

SafeControlProfile safe_profile(GainProfile profile, SafeConfiguration configuration) noexcept {
  SafeControlProfile p;
  if (profile == GainProfile::thesis) return p;
  p.profile = GainProfile::lab;
  p.estimator_bandwidth_Hz = 2.0;
  p.gains.deadband_m_s = 0.001;
  if (configuration == SafeConfiguration::underactuated) {
    const double k = kSafeLabTimeScale;
    p.design_spin_rate_rad_s *= k;
    p.gains.P(0) *= k;
    p.gains.P(1) *= k;
  } else {
    p.gains.c1_1_s *= kSafeLabSurfaceScale;
    p.gains.c2_1_s *= kSafeLabSurfaceScale;
  }
  return p;
}

SafeForceCommand safe_control_law(SafeConfiguration configuration, const SafeBodyError& e,
                                  const SafeSpin& spin, const SafeSmcGains& gains) noexcept {
  return configuration == SafeConfiguration::fully_actuated
             ? safe_fully_actuated_law(e, spin, gains)
             : safe_underactuated_law(e, spin, gains);
}

}  // namespace hilstation::controllers
