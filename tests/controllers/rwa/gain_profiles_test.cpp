// The thesis and lab profiles as data, and the factories that build controllers from them.
#include "controllers/rwa/gain_profiles.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace hilstation::controllers {
namespace {

std::vector<sim::WheelMotorParams> table_motors(int n) {
  std::vector<sim::WheelMotorParams> m;
  for (int i = 0; i < n; ++i) {
    m.push_back(sim::wheel_motor_params(i + 1, sim::ModelProfile::Lab));
  }
  return m;
}

TEST(GainProfiles, EachProfileIsTaggedWithItsName) {
  EXPECT_EQ(thesis_profile().profile, GainProfile::thesis);
  EXPECT_EQ(thesis_profile().smc.profile, GainProfile::thesis);
  EXPECT_EQ(thesis_profile().pd.profile, GainProfile::thesis);
  EXPECT_EQ(lab_profile().profile, GainProfile::lab);
  EXPECT_EQ(lab_profile().smc.profile, GainProfile::lab);
  EXPECT_EQ(lab_profile().pd.profile, GainProfile::lab);
  EXPECT_EQ(control_profile(GainProfile::lab).smc, lab_profile().smc);
  EXPECT_EQ(control_profile(GainProfile::thesis).smc, thesis_profile().smc);
}

TEST(GainProfiles, ThesisProfileHasNoLimitsAndPrintedSgn) {
  const AttitudeControlProfile p = thesis_profile();
  EXPECT_TRUE(std::isinf(p.drive_limits.torque_limit_Nm));
  EXPECT_TRUE(std::isinf(p.drive_limits.voltage_limit_V));
  EXPECT_FALSE(p.dead_zone_compensation);
  EXPECT_EQ(p.null_space_gain_1_s, 0.0);
  EXPECT_EQ(p.pd.damping_ratio, 0.70);
  EXPECT_EQ(p.pd.natural_frequency_rad_s, 0.35);
}

TEST(GainProfiles, LabProfileUsesBoundaryLayerAndTable4_3Limits) {
  const AttitudeControlProfile p = lab_profile();
  EXPECT_EQ(p.smc.switching, SwitchingFunction::boundary_layer);
  EXPECT_GT(p.smc.boundary_layer_rad_s, 0.0);
  EXPECT_EQ(p.drive_limits.voltage_limit_V, 5.0);
  EXPECT_EQ(p.drive_limits.torque_limit_Nm, 8.68e-3);
  EXPECT_TRUE(std::isfinite(p.smc.rho_max));
  EXPECT_TRUE(p.smc.freeze_rho_when_saturated);
  EXPECT_EQ(p.nominal_rate_Hz, 50.0);
}

TEST(GainProfiles, LabVoltagesStayWithinTheModuleRangeForAnyError) {
  const auto A = WheelDistribution::of(WheelConfiguration::pyramid4);
  auto c = make_sliding_mode_controller(lab_profile(), A, table_motors(4)).value();
  const sim::Quaternion q = sim::quat_normalized(sim::Quaternion(0.9, -0.3, 0.2, 0.1));
  WheelVector omega(4);
  omega << 500.0, -500.0, 250.0, 0.0;
  for (int k = 0; k < 50; ++k) {
    const AttitudeCommand cmd =
        c.update(make_attitude_error(q, Eigen::Vector3d(2.0, -1.0, 0.5), Eigen::Vector3d::Zero()),
                 omega, 0.02);
    ASSERT_TRUE(cmd.valid);
    EXPECT_LE(cmd.wheel_voltage_V.cwiseAbs().maxCoeff(), 5.0);
    EXPECT_LE(cmd.wheel_torque_Nm.cwiseAbs().maxCoeff(), 8.68e-3);
  }
  EXPECT_TRUE(c.status().any_saturated());
  EXPECT_LE(c.status().rho, lab_profile().smc.rho_max);
}

TEST(GainProfiles, FactoryRejectsMotorCountThatDoesNotMatchA) {
  const auto A = WheelDistribution::of(WheelConfiguration::pyramid4);
  EXPECT_EQ(make_sliding_mode_controller(lab_profile(), A, table_motors(3)).error(),
            ConfigError::wheel_count_out_of_range);
}

}  // namespace
}  // namespace hilstation::controllers
