#include "daemon/config/safe_config.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "daemon/config/toml_checker.hpp"
#include "support/scratch_dir.hpp"

namespace hilstation::daemon {
namespace {

using ::testing::HasSubstr;
using controllers::SafeConfiguration;

std::string error_of(const std::string& text) {
  const test::ScratchDir dir("safe_config_test");
  try {
    (void)load_safe_config(dir.write("bad_safe.toml", text));
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

TEST(SafeConfig, LoadsBothShippedSessionsWithTheirConfigurationAndFiles) {
  const std::filesystem::path config = std::filesystem::path(HILSTATION_SOURCE_DIR) / "config";
  const SafeConfig full = load_safe_config(config / "safe_full.toml");
  const SafeConfig under = load_safe_config(config / "safe_underactuated.toml");
  EXPECT_EQ(full.configuration, SafeConfiguration::fully_actuated);
  EXPECT_EQ(under.configuration, SafeConfiguration::underactuated);
  EXPECT_EQ(full.calibration, config / "safe_camera.toml");  // relative to the session file
  EXPECT_EQ(full.marker, config / "safe_marker.toml");
  EXPECT_EQ(session_kind(config / "safe_full.toml"), "safe");
  EXPECT_EQ(session_kind(config / "rwa_orthogonal3.toml"), "rwa");
  // The lab profile: underactuated spins 100x faster than printed, fully actuated does not.
  EXPECT_DOUBLE_EQ(under.control_profile().design_spin_rate_rad_s, 100.0 * 0.0033);
  EXPECT_DOUBLE_EQ(full.control_profile().design_spin_rate_rad_s, 0.0033);
}

TEST(SafeConfig, OverridesReachTheControlProfile) {
  const test::ScratchDir dir("safe_config_test");
  const SafeConfig c = load_safe_config(dir.write(
      "s.toml",
      "[session]\nkind = \"safe\"\nprofile = \"thesis\"\n[acquisition]\nstart_m = [0.5, 0.25]\ntarget_m = [-0.1, 0.2]\n"
      "spin_rate_rad_s = 0.01\n[control]\ndeadband_m_s = 0.002\n[camera]\nestimator_bandwidth_hz = 1.5\n"));
  const controllers::SafeControlProfile p = c.control_profile();
  EXPECT_EQ(p.profile, controllers::GainProfile::thesis);
  EXPECT_DOUBLE_EQ(p.start_I_m.x(), 0.5);
  EXPECT_DOUBLE_EQ(p.target_I_m.y(), 0.2);
  EXPECT_DOUBLE_EQ(p.design_spin_rate_rad_s, 0.01);
  EXPECT_DOUBLE_EQ(p.gains.deadband_m_s, 0.002);
  EXPECT_DOUBLE_EQ(p.estimator_bandwidth_Hz, 1.5);
  EXPECT_TRUE(c.calibration.empty());  // nominal camera
}

TEST(SafeConfig, RefusesEveryProblemAtOnceWithFileAndLine) {
  const std::string error = error_of(
      "[session]\nkind = \"rwa\"\nconfiguration = \"half\"\n[acquisition]\nstart_m = [2.0, 0.0]\n"
      "[camera]\nlens = 3\n");
  EXPECT_THAT(error, HasSubstr("bad_safe.toml:2: session.kind = \"rwa\" is not a SAFE session"));
  EXPECT_THAT(error, HasSubstr(":3: session.configuration = \"half\" is not allowed (allowed: fully_actuated, underactuated)"));
  EXPECT_THAT(error, HasSubstr(":5: acquisition.start_m[0] is out of range (allowed -1.5 to 1.5)"));
  EXPECT_THAT(error, HasSubstr(":7: unknown key camera.lens"));
}

TEST(SafeConfig, RefusesASpinMarginNotShorterThanThePeriod) {
  EXPECT_THAT(error_of("[loop]\nspin_margin_us = 100000\n"),
              HasSubstr("bad_safe.toml:2: loop.spin_margin_us = 100000 is not shorter than the "
                        "control period (100000.000000 us at loop.rate_hz)"));
}

TEST(SafeConfig, RefusesTimeoutsThatCannotWork) {
  EXPECT_THAT(error_of("[emulator]\nwatchdog_ms = 150\n"),
              HasSubstr("emulator.watchdog_ms = 150.000000 is shorter than two control periods "
                        "(200.000000 ms at loop.rate_hz): the board would close the valves"));
  EXPECT_THAT(error_of("[camera]\npose_timeout_s = 0.05\n"),
              HasSubstr("camera.pose_timeout_s must cover at least two camera frames"));
  EXPECT_THAT(error_of("[camera]\nlost_s = 0.2\n"),
              HasSubstr("camera.lost_s must be at least camera.pose_timeout_s"));
  EXPECT_THAT(error_of("[session]\nduration_s = 5\n"),
              HasSubstr("session.tail_window_s must not be longer than session.duration_s"));
}

}  // namespace
}  // namespace hilstation::daemon
