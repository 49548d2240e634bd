#pragma once
// Shared value types of the controllers/ library: wheel-sized vectors without heap allocation,
// the gain-profile tag that every status and result carries, and the enum-coded config errors.

#include <Eigen/Core>
#include <bitset>
#include <cstdint>
#include <string_view>

#include "protocol/result.hpp"

namespace hilstation::controllers {

// Largest wheel count the library handles. The testbed has 3 or 4 wheels; the general 3 x n
// distribution allows a few more. All wheel-sized Eigen types have this as their fixed maximum,
// so they live on the stack and the control loop never allocates.
inline constexpr int kMaxWheels = 6;

using WheelVector = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxWheels, 1>;
using WheelMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor,
                                  kMaxWheels, kMaxWheels>;
// A (spec §7): 3 x n, column i is wheel i's unit spin axis in body (B) components.
using DistributionMatrix =
    Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::ColMajor, 3, kMaxWheels>;
// Bit i set = wheel i believed healthy (usable).
using WheelMask = std::bitset<kMaxWheels>;

// Which gain set produced a result (design.md §8: results say which profile made them).
enum class GainProfile : std::uint8_t {
  thesis,  // printed thesis gains and structure (pure sgn, A^T, no limits)
  lab,     // what a 50 Hz testbed runs: boundary layer, wheel-sized eta, voltage clamp
  custom,  // anything built by hand
};

constexpr std::string_view to_string(GainProfile profile) noexcept {
  switch (profile) {
    case GainProfile::thesis:
      return "thesis";
    case GainProfile::lab:
      return "lab";
    case GainProfile::custom:
      return "custom";
  }
  return "unknown";
}

// Enum-coded construction errors (no strings on any path; see style.md "Errors").
enum class ConfigError : std::uint8_t {
  wheel_count_out_of_range,  // n < 1 or n > kMaxWheels, or a vector of the wrong length
  axis_not_unit,             // a distribution column is not a unit vector
  not_finite,                // a NaN or infinity where a finite number is required
  gain_not_positive,         // alpha, beta, b1, p0, ... must be > 0
  gain_negative,             // b2, p1, rho0, null-space gain, ... must be >= 0
  boundary_layer_not_positive,
  rho_limit_below_rho0,
  limit_not_positive,        // torque / voltage / dt limits must be > 0 (may be +inf)
  adaptation_step_unstable,  // b1 * max_dt_s must be < 1 for the forward-Euler rho update
  motor_constant_not_positive,
  inertia_not_positive_definite,
  bandwidth_above_nyquist,   // a filter bandwidth >= half the sampling rate
  terminal_exponent_invalid,  // NTSM p, q: positive odd integers with 1 < p/q < 2 (Eq. 2.74)
};

constexpr std::string_view to_string(ConfigError error) noexcept {
  switch (error) {
    case ConfigError::wheel_count_out_of_range:
      return "wheel count out of range";
    case ConfigError::axis_not_unit:
      return "distribution column is not a unit vector";
    case ConfigError::not_finite:
      return "value is not finite";
    case ConfigError::gain_not_positive:
      return "gain must be > 0";
    case ConfigError::gain_negative:
      return "gain must be >= 0";
    case ConfigError::boundary_layer_not_positive:
      return "boundary layer width must be > 0";
    case ConfigError::rho_limit_below_rho0:
      return "rho_max must be >= rho0";
    case ConfigError::limit_not_positive:
      return "limit must be > 0";
    case ConfigError::adaptation_step_unstable:
      return "b1 * max_dt_s must be < 1";
    case ConfigError::motor_constant_not_positive:
      return "motor constant must be > 0";
    case ConfigError::inertia_not_positive_definite:
      return "inertia matrix must be symmetric positive definite";
    case ConfigError::bandwidth_above_nyquist:
      return "bandwidth must be below half the sampling rate";
    case ConfigError::terminal_exponent_invalid:
      return "terminal exponents p, q must be positive odd integers with 1 < p/q < 2";
  }
  return "unknown";
}

template <class T>
using Result = protocol::Result<T, ConfigError>;
using protocol::unexpected;

}  // namespace hilstation::controllers
