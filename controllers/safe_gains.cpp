#include "controllers/safe_gains.hpp"

namespace hilstation::controllers {

SafeControlProfile safe_profile() noexcept { return SafeControlProfile{}; }

SafeForceCommand safe_control_law(SafeConfiguration configuration, const SafeBodyError& e,
                                  const SafeSpin& spin, const SafeSmcGains& gains) noexcept {
  return configuration == SafeConfiguration::fully_actuated
             ? safe_fully_actuated_law(e, spin, gains)
             : safe_underactuated_law(e, spin, gains);
}

}  // namespace hilstation::controllers
