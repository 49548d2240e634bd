#include "controllers/rwa/gain_profiles.hpp"

namespace hilstation::controllers {

AttitudeControlProfile thesis_profile() noexcept {
  AttitudeControlProfile p;
  p.profile = GainProfile::thesis;
  p.smc = SmcConfig{
      .profile = GainProfile::thesis,
      .alpha_Nm_s = 0.1,  // §4.4 "same gains" (L8070, L9496, L9586)
      .beta_1_s = 0.6,
      .b1_1_s = 0.5,
      .b2_1_Nm = 2.5,
      .p0_Nm = 1.0,  // FLAG-12: printed "p1 = 1, p2 = 2"
      .p1_Nm = 2.0,
      .eta_state = EtaState::thesis_qv_omega_BL,
      .switching = SwitchingFunction::sign,
      .boundary_layer_rad_s = 0.0,
      .allocation = Allocation::transpose,
      .rho0 = 0.0,  // not stated; spec §9.3
      .rho_max = std::numeric_limits<double>::infinity(),
      .freeze_rho_when_saturated = false,
      .max_dt_s = 0.5,
  };
  p.pd = PdConfig{.profile = GainProfile::thesis,
                  .damping_ratio = 0.70,
                  .natural_frequency_rad_s = 0.35,
                  .allocation = Allocation::transpose};
  p.drive_limits = WheelDriveLimits{};  // none
  p.dead_zone_compensation = false;
  p.null_space_gain_1_s = 0.0;
  p.nominal_rate_Hz = 0.0;
  return p;
}

AttitudeControlProfile lab_profile() noexcept {
  AttitudeControlProfile p;
  p.profile = GainProfile::lab;
  p.smc = SmcConfig{
      .profile = GainProfile::lab,
      // Chosen on the emulator at 50 Hz with its 20 ms radio round trip (docs/performance.md,
      // "RWA gain choice"): alpha dt / J ~ 0.3, and a surface steeper than the thesis' 0.6 for
      // stiffness; beta = 4 held +-0.5 deg through the bias fault in process but limit-cycled
      // (0.7 deg) behind the radio delay.
      .alpha_Nm_s = 0.025,
      .beta_1_s = 2.0,
      .b1_1_s = 0.5,
      // eta scaled by 5e-4 (p1/p0 = 2 kept) so that (rho + 1) eta ~ 1 mNm, a fraction of the
      // 8.68 mNm rating; b2 scaled by 1/5e-4 so that b2 eta, and with it rho(t), is the thesis'.
      .b2_1_Nm = 5000.0,
      .p0_Nm = 5e-4,
      .p1_Nm = 1e-3,
      .eta_state = EtaState::thesis_qv_omega_BL,
      .switching = SwitchingFunction::boundary_layer,
      // Inside the layer the loop gain is (alpha + (rho + 1) eta / eps) dt / J ~ 0.3-0.6 at
      // 50 Hz (rho <= 2): stable with margin for a sample of radio delay.
      .boundary_layer_rad_s = 0.04,
      .allocation = Allocation::pseudo_inverse,
      .rho0 = 0.0,
      .rho_max = 2.0,
      .freeze_rho_when_saturated = true,
      .max_dt_s = 0.5,
      .surface_rate_limit_rad_s = 0.15,  // slew at <= 0.15 rad/s: 2.4e-4 Nms, ~25 rad/s of wheel
      // k_i on the integral of sigma: it takes out what the observer leaves of the wheels'
      // friction and the bias fault's 1.37 mNm; 0.04 left a 0.06 deg tail, 0.2 leaves 0.02 deg,
      // 0.4 makes the loop ring (docs/performance.md, "Control quality").
      .integral_gain_Nm = 0.2,
      .integral_limit_Nm = 4e-3,
  };
  p.pd = PdConfig{.profile = GainProfile::lab,
                  .damping_ratio = 0.70,
                  .natural_frequency_rad_s = 0.35,
                  .allocation = Allocation::pseudo_inverse};
  p.drive_limits = WheelDriveLimits{.torque_limit_Nm = sim::kRatedTorque_Nm,  // Table 4.3
                                    .voltage_limit_V = 5.0};     // Table 4.3 module voltage
  p.dead_zone_compensation = true;
  p.dead_zone_shape = DeadZoneShape::gap;  // as sim/attitude/wheel_motor.hpp models the board
  p.dead_zone_ramp_V = 0.05;               // ~0.7 mNm residual band, about Nc
  p.null_space_gain_1_s = 0.1;             // 10 s time constant on the null-space momentum
  p.nominal_rate_Hz = 50.0;
  return p;
}

AttitudeControlProfile control_profile(GainProfile profile) noexcept {
  return profile == GainProfile::lab ? lab_profile() : thesis_profile();
}

Result<WheelDriveStage> make_wheel_drive(const AttitudeControlProfile& profile,
                                         std::span<const sim::WheelMotorParams> motors) {
  auto map = TorqueToVoltage::make(motors);
  if (!map) {
    return unexpected(map.error());
  }
  std::optional<DeadZoneCompensator> dead_zone;
  if (profile.dead_zone_compensation) {
    auto dz = DeadZoneCompensator::from_motors(motors, profile.dead_zone_ramp_V,
                                               profile.dead_zone_shape);
    if (!dz) {
      return unexpected(dz.error());
    }
    dead_zone = *dz;
  }
  return WheelDriveStage::make(*map, profile.drive_limits, dead_zone);
}

Result<SlidingModeAttitudeController> make_sliding_mode_controller(
    const AttitudeControlProfile& profile, const WheelDistribution& A,
    std::span<const sim::WheelMotorParams> motors) {
  if (motors.size() != static_cast<std::size_t>(A.wheel_count())) {
    return unexpected(ConfigError::wheel_count_out_of_range);
  }
  auto gains = SmcGains::make(profile.smc);
  if (!gains) {
    return unexpected(gains.error());
  }
  auto drive = make_wheel_drive(profile, motors);
  if (!drive) {
    return unexpected(drive.error());
  }
  std::optional<NullSpaceMomentumManager> null_space;
  if (profile.null_space_gain_1_s > 0.0 && A.wheel_count() > 3) {
    WheelVector Jw(A.wheel_count());
    for (int i = 0; i < A.wheel_count(); ++i) {
      Jw(i) = motors[static_cast<std::size_t>(i)].rotor_inertia_kg_m2;
    }
    const WheelVector target = profile.null_space_target_rad_s.size() == A.wheel_count()
                                   ? profile.null_space_target_rad_s
                                   : WheelVector::Zero(A.wheel_count());
    auto ns = NullSpaceMomentumManager::make(A, profile.null_space_gain_1_s, Jw, target);
    if (!ns) {
      return unexpected(ns.error());
    }
    null_space = *ns;
  }
  return SlidingModeAttitudeController(*gains, A, *drive, null_space);
}

Result<PdAttitudeController> make_pd_controller(const AttitudeControlProfile& profile,
                                                const WheelDistribution& A,
                                                std::span<const sim::WheelMotorParams> motors,
                                                const Eigen::Matrix3d& inertia_B_kg_m2,
                                                const Eigen::Matrix3d& spacecraft_inertia_B_kg_m2) {
  if (motors.size() != static_cast<std::size_t>(A.wheel_count())) {
    return unexpected(ConfigError::wheel_count_out_of_range);
  }
  auto gains = PdGains::make(profile.pd, inertia_B_kg_m2);
  if (!gains) {
    return unexpected(gains.error());
  }
  auto drive = make_wheel_drive(profile, motors);
  if (!drive) {
    return unexpected(drive.error());
  }
  WheelVector Jw(A.wheel_count());
  for (int i = 0; i < A.wheel_count(); ++i) {
    Jw(i) = motors[static_cast<std::size_t>(i)].rotor_inertia_kg_m2;
  }
  return PdAttitudeController(*gains, A, *drive, spacecraft_inertia_B_kg_m2, Jw);
}

}  // namespace hilstation::controllers
