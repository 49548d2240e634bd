#pragma once
// The Earth orbit every testbed shares (Table 4.2): mu_e, the 500 km circular orbit and its rate
// (Eq. 4.11 for the attitude chapter, Eq. 2.1 for the formation chapters).

#include <cmath>

namespace hilstation::sim {

inline constexpr double kEarthGravParam_m3_s2 = 398600.0e9;  // Table 4.2: 398600 km^3/s^2
inline constexpr double kThesisOrbitRadius_m = 6878.0e3;     // Table 4.2: Rc = 6878 km

// omega_0 = sqrt(mu_e / Rc^3) (Eq. 4.11, circular orbit). 1.10682e-3 rad/s for Table 4.2.
[[nodiscard]] inline double circular_orbit_rate_rad_s(double grav_param_m3_s2,
                                                      double orbit_radius_m) noexcept {
  return std::sqrt(grav_param_m3_s2 / (orbit_radius_m * orbit_radius_m * orbit_radius_m));
}

}  // namespace hilstation::sim
