// The control set-up a session file describes: the profile with its [controller] overrides.
#include "daemon/session/rwa/rwa_model.hpp"

#include <gtest/gtest.h>

#include "support/scratch_dir.hpp"

namespace hilstation::daemon {
namespace {

TEST(AttitudeControlProfile, IsTheProfileWhenTheFileSaysNothing) {
  const test::ScratchDir dir("rwa_model_test");
  const RwaConfig cfg = load_rwa_config(dir.write("plain.toml", ""));
  EXPECT_EQ(attitude_control_profile(cfg).smc, controllers::lab_profile().smc);
}

TEST(AttitudeControlProfile, TakesEachControllerKeyOverTheProfile) {
  const test::ScratchDir dir("rwa_model_test");
  const RwaConfig cfg = load_rwa_config(
      dir.write("tuned.toml",
                "[session]\nprofile = \"thesis\"\n[controller]\nalpha_nm_s = 0.03\nbeta_1_s = 1.5\n"
                "boundary_layer_rad_s = 0.05\nintegral_gain_nm = 0.1\n"
                "surface_rate_limit_rad_s = 0.2\n"));
  const controllers::SmcConfig smc = attitude_control_profile(cfg).smc;
  EXPECT_EQ(smc.alpha_Nm_s, 0.03);
  EXPECT_EQ(smc.beta_1_s, 1.5);
  // The thesis' sign switching becomes the layer the key sizes.
  EXPECT_EQ(smc.switching, controllers::SwitchingFunction::boundary_layer);
  EXPECT_EQ(smc.boundary_layer_rad_s, 0.05);
  EXPECT_EQ(smc.integral_gain_Nm, 0.1);
  EXPECT_EQ(smc.surface_rate_limit_rad_s, 0.2);
  EXPECT_EQ(smc.p0_Nm, controllers::thesis_profile().smc.p0_Nm);  // the rest is the profile's
}

}  // namespace
}  // namespace hilstation::daemon
