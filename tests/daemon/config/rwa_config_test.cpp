#include "daemon/config/rwa_config.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>


#include "support/scratch_dir.hpp"

namespace hilstation::daemon {
namespace {

using ::testing::HasSubstr;

std::string error_of(const std::string& text) {
  const test::ScratchDir dir("rwa_config_test");
  try {
    (void)load_rwa_config(dir.write("bad_config.toml", text));
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

TEST(RwaConfig, LoadsEveryShippedConfig) {
  for (const char* name : {"rwa_orthogonal3", "rwa_standard4", "rwa_pyramid4"}) {
    const auto c =
        load_rwa_config(std::filesystem::path(HILSTATION_SOURCE_DIR) / "config" / (std::string(name) + ".toml"));
    EXPECT_EQ(c.name, name);
    EXPECT_EQ(c.profile, controllers::GainProfile::lab);
    EXPECT_EQ(c.link, "emulate");
  }
  EXPECT_EQ(load_rwa_config(std::filesystem::path(HILSTATION_SOURCE_DIR) / "config/rwa_standard4.toml")
                .wheel_count(),
            4);
}

TEST(RwaConfig, EmptyFileGivesDefaults) {
  const test::ScratchDir dir("rwa_config_test");
  const auto c = load_rwa_config(dir.write("empty_config.toml", ""));
  EXPECT_EQ(c.wheel_count(), 3);
  EXPECT_DOUBLE_EQ(c.rate_Hz, 50.0);
  EXPECT_FALSE(c.disturbance_scale.has_value());
}

TEST(RwaConfig, RefusesUnknownKeyWithFileLineAndAllowedKeys) {
  const auto error = error_of("[loop]\nrate_hz = 50\nrate = 20\n");
  EXPECT_THAT(error, HasSubstr("bad_config.toml:3: unknown key loop.rate"));
  EXPECT_THAT(error, HasSubstr("allowed: overrun, rate_hz, realtime_priority"));
}

TEST(RwaConfig, RefusesUnknownTable) {
  EXPECT_THAT(error_of("[wheel]\nspeed_filter_hz = 3\n"), HasSubstr(":1: unknown table [wheel]"));
}

TEST(RwaConfig, RefusesOutOfRangeValueWithTheAllowedRange) {
  EXPECT_THAT(error_of("[loop]\n\nrate_hz = 0\n"),
              HasSubstr(":3: loop.rate_hz = 0 is out of range (allowed 1 to 10000 Hz)"));
  EXPECT_THAT(error_of("[session]\nprofile = \"fast\"\n"),
              HasSubstr(":2: session.profile = \"fast\" is not allowed (allowed: lab, thesis)"));
  EXPECT_THAT(error_of("[link]\nboard_id = 1.5\n"), HasSubstr("link.board_id must be an integer"));
  EXPECT_THAT(error_of("[initial]\nq_vector = [0.9, 0.9, 0.9]\n"), HasSubstr("norm <= 1"));
  EXPECT_THAT(error_of("[wheels]\noffset_observer_hz = 30\n"),
              HasSubstr(":2: wheels.offset_observer_hz = 30.000000 must be below half of loop.rate_hz"));
}

TEST(RwaConfig, ReadsTheGuidanceAndRefusesABadOne) {
  const test::ScratchDir dir("rwa_config_test");
  const auto c = load_rwa_config(
      dir.write("guided.toml", "[guidance]\nenabled = true\nslew_rate_rad_s = 0.1\n"));
  EXPECT_TRUE(c.guidance.enabled);
  EXPECT_EQ(c.guidance.slew_rate_rad_s, 0.1);
  EXPECT_FALSE(c.guidance.slew_accel_rad_s2.has_value());
  EXPECT_FALSE(load_rwa_config(dir.write("plain.toml", "")).guidance.enabled);
  EXPECT_THAT(error_of("[guidance]\nenabled = \"yes\"\n"),
              HasSubstr(":2: guidance.enabled must be true or false"));
  EXPECT_THAT(error_of("[controller]\nintegral_gain_nm = -1\n"),
              HasSubstr(":2: controller.integral_gain_nm = -1 is out of range"));
}

TEST(RwaConfig, ReadsTheOutputTableBothOnByDefault) {
  const test::ScratchDir dir("rwa_config_test");
  const auto defaults = load_rwa_config(dir.write("plain.toml", ""));
  EXPECT_TRUE(defaults.output.telemetry);
  EXPECT_TRUE(defaults.output.figures);
  const auto bare = load_rwa_config(
      dir.write("bare.toml", "[output]\ntelemetry = false\nfigures = false\n"));
  EXPECT_FALSE(bare.output.telemetry);
  EXPECT_FALSE(bare.output.figures);
  EXPECT_TRUE(load_rwa_config(dir.write("csv.toml", "[output]\nfigures = false\n")).output.telemetry);
  EXPECT_THAT(error_of("[output]\ntelemetry = 0\n"),
              HasSubstr(":2: output.telemetry must be true or false"));
  EXPECT_THAT(error_of("[output]\nplots = false\n"), HasSubstr("unknown key output.plots"));
}

TEST(RwaConfig, ReadsTheFirmwareRelativeToTheFileAndRefusesAMissingOne) {
  const test::ScratchDir dir("rwa_config_test");
  const auto elf =
      dir.write("wheel_board.elf", "");  // existence is checked here, the ELF by the emulator
  const auto c =
      load_rwa_config(dir.write("fil.toml", "[emulator]\nfirmware = \"wheel_board.elf\"\n"));
  EXPECT_EQ(c.emulator.firmware, elf);
  EXPECT_TRUE(load_rwa_config(dir.write("plain.toml", "")).emulator.firmware.empty());
  EXPECT_THAT(error_of("[emulator]\nfirmware = \"no/such/wheel_board.elf\"\n"),
              HasSubstr(":2: emulator.firmware = \""));
  EXPECT_THAT(error_of("[emulator]\nfirmware = \"no/such/wheel_board.elf\"\n"),
              HasSubstr("no/such/wheel_board.elf\": no such file (build it with "
                        "./scripts/build-firmware.sh"));
  EXPECT_THAT(error_of("[emulator]\nfirmware = \".\"\n"), HasSubstr("not a regular file"));
  EXPECT_THAT(error_of("[emulator]\nfirmware = 3\n"), HasSubstr("emulator.firmware"));
}

TEST(RwaConfig, RefusesAWatchdogShorterThanTwoControlPeriods) {
  EXPECT_THAT(error_of("[loop]\nrate_hz = 10\n[emulator]\nwatchdog_ms = 150\n"),
              HasSubstr("emulator.watchdog_ms = 150.000000 is shorter than two control periods "
                        "(200.000000 ms at loop.rate_hz): the board would zero the wheels "
                        "between commands"));
}

TEST(RwaConfig, ReadsTheSpinMarginOfTheHybridWait) {
  const test::ScratchDir dir("rwa_config_test");
  EXPECT_EQ(load_rwa_config(dir.write("plain.toml", "")).spin_margin_us, 0);
  EXPECT_EQ(
      load_rwa_config(dir.write("hybrid.toml", "[loop]\nrate_hz = 1000\nspin_margin_us = 200\n"))
          .spin_margin_us,
      200);
}

TEST(RwaConfig, RefusesASpinMarginThatIsNegativeOrNotShorterThanThePeriod) {
  EXPECT_THAT(error_of("[loop]\nspin_margin_us = -1\n"),
              HasSubstr("bad_config.toml:2: loop.spin_margin_us = -1 is out of range (allowed 0 to "
                        "999999 us)"));
  EXPECT_THAT(error_of("[loop]\nspin_margin_us = 50.5\n"),
              HasSubstr("bad_config.toml:2: loop.spin_margin_us must be an integer"));
  EXPECT_THAT(error_of("[loop]\nrate_hz = 1000\nspin_margin_us = 1000\n"),
              HasSubstr("bad_config.toml:3: loop.spin_margin_us = 1000 is not shorter than the "
                        "control period (1000.000000 us at loop.rate_hz)"));
  EXPECT_EQ(error_of("[loop]\nrate_hz = 1000\nspin_margin_us = 999\n"), "no error");
}

TEST(RwaConfig, ReportsEveryProblemAtOnce) {
  const auto error = error_of("[loop]\nrate_hz = -1\n[link]\nbaud = 3\ntypo = 1\n");
  EXPECT_THAT(error, HasSubstr(":2:"));
  EXPECT_THAT(error, HasSubstr(":4:"));
  EXPECT_THAT(error, HasSubstr(":5:"));
}

TEST(RwaConfig, ReportsTomlSyntaxErrorsWithLine) {
  EXPECT_THAT(error_of("[loop]\nrate_hz = = 5\n"), HasSubstr("bad_config.toml:2:"));
}

TEST(RwaConfig, ThesisScenarioPresetsMatchEquations4_68To4_70) {
  const auto s68 = thesis_fault_scenario("4.68");
  ASSERT_TRUE(s68.has_value());
  EXPECT_EQ(s68->configuration, controllers::WheelConfiguration::orthogonal3);
  EXPECT_THAT(s68->faults, ::testing::ElementsAre("wheel1:bias=0.1@10-30", "wheel2:scale=0.5@10"));
  EXPECT_EQ(thesis_fault_scenario("4.69")->faults.size(), 3u);
  EXPECT_EQ(thesis_fault_scenario("4.70")->configuration, controllers::WheelConfiguration::pyramid4);
  EXPECT_FALSE(thesis_fault_scenario("4.71").has_value());
}

}  // namespace
}  // namespace hilstation::daemon
