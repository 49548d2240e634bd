#pragma once
// The wheel speed bias an RWA session holds (lab profile, docs/thesis-deviations.md), and the
// spin-up law that brings the wheels to it before the session starts.
//
// Above the speed where the back-EMF equals the dead band (band/Kb, about 134 rad/s) every small
// torque of either sign is reachable with a voltage outside the band (regenerative braking below
// Kb*Omega, drive above it); below it small accelerating torques fall into the gap. Each wheel
// gets at least kBiasOverBandSpeed x band/Kb, room for the momentum it trades with the body. With
// a redundant wheel the bias lies along the null space of A Jw, so it stores no momentum and a
// slew does not move it between wheels; with three wheels it is a momentum bias (all wheels the
// same way).

#include <optional>
#include <span>

#include "controllers/common/controller_types.hpp"
#include "controllers/rwa/wheel_distribution.hpp"
#include "sim/attitude/wheel_motor.hpp"

namespace hilstation::controllers {

inline constexpr double kBiasOverBandSpeed = 1.4;

// Each wheel's bias speed: `bias_rad_s` (the session file's) when given; otherwise the lab
// profile's kBiasOverBandSpeed x dead band / Kb and the thesis profile's 0 (its HIL ran zero-bias
// wheels, L9630); then, with more than three wheels, scaled along the null space of A Jw to at
// least that speed on every wheel.
[[nodiscard]] WheelVector wheel_bias_rad_s(const WheelDistribution& A,
                                           std::span<const sim::WheelMotorParams> motors,
                                           std::optional<double> bias_rad_s, GainProfile profile);

// Spin-up: a wheel's voltage toward `target_rad_s`, the feed-forward of its back-EMF and friction
// at the target plus a proportional term on the speed error, within its voltage limit.
[[nodiscard]] double spin_up_voltage_V(const sim::WheelMotorParams& m, double target_rad_s,
                                       double speed_rad_s) noexcept;
// A wheel within this of its bias speed counts as spun up.
inline constexpr double kSpinUpBand_rad_s = 5.0;

}  // namespace hilstation::controllers
