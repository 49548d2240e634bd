// End to end: the real `hilstation simulate` process on a short formation study (thesis §3.2,
// Case I and Case II from Eq. 3.55 for two orbits), `hilstation run` refusing it, and
// `hilstation report formation` regenerating the committed results file.

#include <sys/wait.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "support/scratch_dir.hpp"

namespace {

namespace fs = std::filesystem;

// Runs the binary with the arguments, stderr into `log`; returns the exit code.
int hilstation(const std::string& args, const fs::path& log) {
  const std::string command =
      std::string(HILSTATION_BINARY) + " " + args + " 2> '" + log.string() + "'";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

nlohmann::json simulate_two_orbits(const hilstation::test::ScratchDir& dir, const std::string& file) {
  const fs::path config = fs::path(HILSTATION_SOURCE_DIR) / "config" / file;
  const fs::path out = dir / file;
  const int code = hilstation("simulate " + config.string() + " --duration 11353.62 --out '" +
                                  out.string() + "' --quiet",
                              dir / (file + ".log"));
  EXPECT_EQ(code, 0) << hilstation::test::read_text(dir / (file + ".log"));
  for (const char* f : {"summary.json", "telemetry.csv", "events.log", "errors.png", "thrust.png",
                        "trajectory.png"}) {
    EXPECT_TRUE(fs::exists(out / f)) << f;
  }
  return nlohmann::json::parse(hilstation::test::read_text(out / "summary.json"));
}

TEST(FormationSimulate, CaseIAndCaseIIRunOfflineAndCaseIIsCheaper) {
  hilstation::test::ScratchDir dir("hilstation-e2e-formation");
  const nlohmann::json one = simulate_two_orbits(dir, "formation_s1_case1.toml");
  const nlohmann::json two = simulate_two_orbits(dir, "formation_s3_case2.toml");
  for (const nlohmann::json* s : {&one, &two}) {
    EXPECT_EQ((*s)["kind"], "formation");
    EXPECT_TRUE((*s)["finite"].get<bool>());
    EXPECT_NEAR((*s)["orbits"].get<double>(), 2.0, 1e-3);
    EXPECT_NEAR((*s)["steady_state_from_orbits"].get<double>(), 1.0, 1e-3);  // --duration halves it
    for (const char* axis : {"x", "y", "z"}) {
      const double e = (*s)["steady_state_error_m"][axis].get<double>();
      EXPECT_TRUE(std::isfinite(e) && e > 0.0 && e < 10.0) << axis << " " << e;
    }
  }
  EXPECT_EQ(one["delta_v_per_orbit_m_s"]["x"].get<double>(), 0.0);  // no radial thruster
  EXPECT_EQ(two["delta_v_per_orbit_m_s"]["y"].get<double>(), 0.0);  // no along-track thruster
  EXPECT_LT(one["delta_v_per_orbit_m_s"]["total"].get<double>(),
            two["delta_v_per_orbit_m_s"]["total"].get<double>());
}

TEST(FormationSimulate, RunRefusesAnOfflineStudy) {
  hilstation::test::ScratchDir dir("hilstation-e2e-formation");
  const fs::path config = fs::path(HILSTATION_SOURCE_DIR) / "config" / "formation_nominal.toml";
  EXPECT_NE(hilstation("run " + config.string() + " --quiet", dir / "run.log"), 0);
  EXPECT_NE(hilstation::test::read_text(dir / "run.log").find("run it with `hilstation simulate`"), std::string::npos);
}

// The results file in docs/ is what the code computes today: 46 runs, compared byte for byte.
// Numerics are judged in the plain suite (under ASan the floating-point code is built -O1).
TEST(FormationReport, RegeneratesTheCommittedResultsFileAndItsFigures) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "the results' numbers are judged in the plain suite";
#endif
  hilstation::test::ScratchDir dir("hilstation-e2e-report");
  const fs::path source(HILSTATION_SOURCE_DIR);
  const fs::path out = dir / "results-formation.md";
  ASSERT_EQ(hilstation("report formation --out '" + out.string() + "' --config-dir '" +
                           (source / "config").string() + "'",
                       dir / "report.log"),
            0)
      << hilstation::test::read_text(dir / "report.log");
  EXPECT_EQ(hilstation::test::read_text(out), hilstation::test::read_text(source / "docs" / "results-formation.md"))
      << "docs/results-formation.md is stale: regenerate it with `hilstation report formation`";
  for (const char* figure : {"results-formation-fig3_12.png", "results-formation-fig3_13.png"}) {
    EXPECT_GT(fs::file_size(dir / figure), 10'000u) << figure;
  }
}

TEST(FormationReport, AMissingOutputDirectoryIsRefusedBeforeAnyRun) {
  hilstation::test::ScratchDir dir("hilstation-e2e-report");
  const fs::path out = dir / "no-such-dir" / "results.md";
  EXPECT_EQ(hilstation("report formation --out '" + out.string() + "'", dir / "report.log"), 1);
  const std::string log = hilstation::test::read_text(dir / "report.log");
  EXPECT_NE(log.find("no directory " + (dir / "no-such-dir").string()), std::string::npos) << log;
  EXPECT_EQ(log.find("[ 1]"), std::string::npos) << log;  // refused before the first run
}

}  // namespace
