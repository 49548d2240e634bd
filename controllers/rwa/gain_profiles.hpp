#pragma once
// The two named controller set-ups of design.md §8, as data.
//
// thesis: the printed chapter. alpha = 0.1, beta = 0.6, b1 = 0.5, b2 = 2.5, p0 = 1, p1 = 2
//         (FLAG-12), pure sgn, u_r = A^T u_B, rho0 = 0, no rho limit, no torque or voltage limit,
//         no dead-zone compensation, no null-space term; PD zeta = 0.7, omega_n = 0.35.
//         Reproduces the printed law; at a 50 Hz sampled loop it chatters between whatever limits
//         the hardware has (spec §14.6) and demands >= 1 N m (FLAG-13).
// lab:    what a 50 Hz testbed with Table 4.3 wheels runs (docs/thesis-deviations.md has the
//         reasoning): eta scaled to the wheels, a boundary layer, rho limited, conditional
//         integration, pseudo-inverse allocation, +-8.68 mNm and +-5 V clamps, Table 4.1
//         dead-zone compensation, null-space momentum management for redundant sets.

#include <optional>
#include <span>

#include "controllers/rwa/dead_zone_compensator.hpp"
#include "controllers/rwa/null_space_momentum.hpp"
#include "controllers/rwa/pd_attitude_controller.hpp"
#include "controllers/rwa/sliding_mode_attitude_controller.hpp"
#include "controllers/rwa/wheel_drive.hpp"

namespace hilstation::controllers {

struct AttitudeControlProfile {
  GainProfile profile = GainProfile::custom;
  SmcConfig smc;
  PdConfig pd;
  WheelDriveLimits drive_limits;
  bool dead_zone_compensation = false;
  DeadZoneShape dead_zone_shape = DeadZoneShape::gap;
  double dead_zone_ramp_V = 0.0;
  double null_space_gain_1_s = 0.0;   // 0 = off; only acts when n > rank(A)
  // Wheel speeds the null-space term steers toward (size n; empty = all zero), e.g. a bias
  // that keeps the wheels out of the board's dead zone.
  WheelVector null_space_target_rad_s;
  double nominal_rate_Hz = 0.0;       // the loop rate the gains were sized for (0 = unstated)
};

AttitudeControlProfile thesis_profile() noexcept;
AttitudeControlProfile lab_profile() noexcept;
AttitudeControlProfile control_profile(GainProfile profile) noexcept;  // custom -> thesis data

// The shared output stage for a profile and a set of wheel motors (one per column of A).
Result<WheelDriveStage> make_wheel_drive(const AttitudeControlProfile& profile,
                                         std::span<const sim::WheelMotorParams> motors);

// A sliding-mode controller for a profile, a distribution and its wheel motors. The null-space
// term is added when the profile asks for it and the set is redundant (n > 3); its wheel
// inertias come from motors[i].rotor_inertia_kg_m2, target speed 0 (the thesis' nominal speed).
Result<SlidingModeAttitudeController> make_sliding_mode_controller(
    const AttitudeControlProfile& profile, const WheelDistribution& A,
    std::span<const sim::WheelMotorParams> motors);

// A PD controller for a profile; J for the gains, Js for the gyroscopic term.
Result<PdAttitudeController> make_pd_controller(const AttitudeControlProfile& profile,
                                                const WheelDistribution& A,
                                                std::span<const sim::WheelMotorParams> motors,
                                                const Eigen::Matrix3d& inertia_B_kg_m2,
                                                const Eigen::Matrix3d& spacecraft_inertia_B_kg_m2);

}  // namespace hilstation::controllers
