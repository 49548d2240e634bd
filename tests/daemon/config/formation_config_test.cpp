// Tests for daemon/config/formation_config.hpp: every shipped formation session file loads, bad files
// are refused with every problem at once as FILE:LINE, thruster faults map onto the controllers'
// fault model.
#include "daemon/config/formation_config.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "daemon/config/rwa_config.hpp"
#include "daemon/config/toml_checker.hpp"
#include "support/scratch_dir.hpp"

namespace hilstation::daemon {
namespace {

using ::testing::HasSubstr;

const std::filesystem::path kConfigDir = std::filesystem::path(HILSTATION_SOURCE_DIR) / "config";

std::string error_of(const std::filesystem::path& file) {
  try {
    (void)load_formation_config(file);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

TEST(FormationConfig, EveryShippedScenarioFileLoadsAsAFormationSession) {
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kConfigDir)) {
    if (!entry.path().filename().string().starts_with("formation_")) continue;
    EXPECT_EQ(session_kind(entry.path()), "formation") << entry.path();
    EXPECT_NO_THROW((void)load_formation_config(entry.path())) << error_of(entry.path());
    ++files;
  }
  EXPECT_EQ(files, 18);  // §2.3: N1, N2, F1-F3, Tables 2.2/2.3 x 2; §3.2: S0-S6, S7/S8 x 2 cases
}

TEST(FormationConfig, ReconfigurationFileGivesTheN2Schedule) {
  const FormationConfig c = load_formation_config(kConfigDir / "formation_reconfiguration.toml");
  EXPECT_EQ(c.law, FormationLawChoice::Antsmc);
  ASSERT_EQ(c.scenario.geometries.size(), 3u);
  EXPECT_EQ(c.scenario.start_orbits, (std::vector<double>{0.0, 2.0, 6.0}));
  EXPECT_EQ(c.scenario.geometries[2].shape, sim::FormationShape::Circular);
  EXPECT_DOUBLE_EQ(c.scenario.geometries[2].radius_m, 20000.0);
  EXPECT_DOUBLE_EQ(c.scenario.orbit.eccentricity, 0.2);
  EXPECT_EQ(c.scenario.initial_offset.head<3>(), Eigen::Vector3d::Constant(1000.0));
}

TEST(FormationConfig, FaultFilesMapOntoTheThesisFaultModels) {
  const FormationConfig loe = load_formation_config(kConfigDir / "formation_fault_loe.toml");
  const auto faults = thruster_faults(loe.faults);
  ASSERT_EQ(faults.size(), 3u);
  for (int a = 0; a < 3; ++a) {
    EXPECT_EQ(faults[static_cast<std::size_t>(a)].axis, a);
    EXPECT_EQ(faults[static_cast<std::size_t>(a)].kind,
              controllers::ThrusterFaultKind::LossOfEffectiveness);
    EXPECT_DOUBLE_EQ(faults[static_cast<std::size_t>(a)].effectiveness, 0.1);
  }
  EXPECT_TRUE(loe.scenario.initial_state.has_value());  // F1 starts at the leader
  const auto lock = thruster_faults(
      load_formation_config(kConfigDir / "formation_fault_lock.toml").faults);
  EXPECT_EQ(lock[0].kind, controllers::ThrusterFaultKind::LockInPlace);
  EXPECT_EQ(lock[0].end_s, 17453.89);  // 2.2 elliptic orbits
  const auto floating = thruster_faults(
      load_formation_config(kConfigDir / "formation_fault_float.toml").faults);
  EXPECT_EQ(floating[2].kind, controllers::ThrusterFaultKind::Float);
  EXPECT_THROW((void)thruster_faults({parse_fault_spec("wheel1:fail@1")}), std::invalid_argument);
}

TEST(FormationConfig, ReportsEveryProblemWithFileAndLine) {
  test::ScratchDir dir;
  const auto file = dir.write("bad.toml",
                              "[session]\n"
                              "kind = \"formation\"\n"
                              "law = \"pid\"\n"
                              "step_s = -1\n"
                              "colour = \"red\"\n"
                              "[formation]\n"
                              "shapes = [\"pcf\", \"ellipse\"]\n"
                              "radii_m = [1000.0]\n"
                              "[faults]\n"
                              "thrusters = [\"wheel1:fail@3\", \"thruster4:float@1\"]\n"
                              "[camera]\n");
  const std::string e = error_of(file);
  EXPECT_THAT(e, HasSubstr("bad.toml:3: session.law = \"pid\" is not allowed (allowed: asmc, "
                           "antsmc, case1, case2, none)"));
  EXPECT_THAT(e, HasSubstr("bad.toml:4: session.step_s = -1 is out of range (allowed 0.001 to 10 s)"));
  EXPECT_THAT(e, HasSubstr("bad.toml:5: unknown key session.colour"));
  EXPECT_THAT(e, HasSubstr("bad.toml:7: formation.shapes, radii_m and start_orbits must have the "
                           "same length"));
  EXPECT_THAT(e, HasSubstr("bad.toml:7: formation.shapes entry \"ellipse\" is not allowed"));
  EXPECT_THAT(e, HasSubstr("bad.toml:10: faults.thrusters: \"wheel1:fail@3\" is not a thruster"));
  EXPECT_THAT(e, HasSubstr("thruster number must be 1..3"));
  EXPECT_THAT(e, HasSubstr("bad.toml:11: unknown table [camera]"));
}

TEST(FormationConfig, RefusesAnRwaFileAndASyntaxError) {
  EXPECT_THAT(error_of(kConfigDir / "rwa_orthogonal3.toml"),
              HasSubstr("session.kind = \"rwa\" is not a formation study"));
  test::ScratchDir dir;
  const auto broken = dir.write("broken.toml", "[session]\nkind = \"formation\n");
  EXPECT_THAT(error_of(broken), HasSubstr("broken.toml:2:"));
  EXPECT_THROW((void)session_kind(broken), ConfigError);
  EXPECT_EQ(session_kind(kConfigDir / "rwa_pyramid4.toml"), "rwa");
}

}  // namespace
}  // namespace hilstation::daemon
