// End to end: a run directory's effective-config.toml (the configuration after the command
// line's overrides) reproduces the session when it is simulated back, and `hilstation config`
// prints files the loaders accept.

#include <sys/wait.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "support/daemon_process.hpp"
#include "support/scratch_dir.hpp"

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::string read_all(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// Runs the binary with the arguments, stdout into `out` and stderr into `out`.err; the exit code.
int hilstation(const std::string& args, const fs::path& out) {
  const std::string command = std::string(HILSTATION_BINARY) + " " + args + " > '" + out.string() +
                              "' 2> '" + out.string() + ".err'";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// The summary without what a rerun cannot repeat: the loop's wall-clock timings, and the
// scenario preset's name (its faults are in the effective file's [faults]).
nlohmann::json physics_of(nlohmann::json summary) {
  summary.erase("loop");
  summary.erase("scenario");
  if (summary.contains("metrics")) summary["metrics"].erase("max_exec_time_us");
  return summary;
}

void expect_rerun_reproduces(const std::string& config, const std::string& overrides) {
  const hilstation::test::ScratchDir dir("effective_config_test");
  const std::string source = (fs::path(HILSTATION_SOURCE_DIR) / "config" / config).string();
  ASSERT_EQ(hilstation("simulate " + source + " " + overrides + " --quiet --out '" +
                           (dir / "first").string() + "'",
                       dir / "first.log"),
            0)
      << read_all(dir / "first.log.err");
  const fs::path effective = dir / "first" / "effective-config.toml";
  ASSERT_TRUE(fs::exists(effective));
  ASSERT_EQ(hilstation("simulate '" + effective.string() + "' --quiet --out '" +
                           (dir / "again").string() + "'",
                       dir / "again.log"),
            0)
      << read_all(dir / "again.log.err");
  const auto first = hilstation::test::read_summary(dir / "first");
  const auto again = hilstation::test::read_summary(dir / "again");
  EXPECT_EQ(physics_of(first), physics_of(again)) << config << " " << overrides;
  EXPECT_EQ(again["config"], first["config"]);  // session.name keeps the run's name
  EXPECT_EQ(read_all(dir / "again" / "effective-config.toml"), read_all(effective));
}

TEST(EffectiveConfig, RwaRerunWithTheOverridesOfTheCommandLineGivesTheSameSummary) {
  expect_rerun_reproduces("rwa_standard4.toml",
                          "--scenario 4.69 --duration 20 --profile lab --fault link:loss=0.05@12-14");
}

TEST(EffectiveConfig, SafeRerunGivesTheSameSummary) {
  expect_rerun_reproduces("safe_underactuated.toml",
                          "--duration 12 --start 0.4,-0.2 --fault valve3:fail@5");
}

TEST(EffectiveConfig, DefaultsOfEachKindAreASessionFileTheLoaderTakes) {
  const hilstation::test::ScratchDir dir("effective_config_test");
  for (const std::string kind : {"rwa", "safe", "formation"}) {
    const fs::path file = dir / (kind + ".toml");
    ASSERT_EQ(hilstation("config defaults " + kind, file), 0) << read_all(file.string() + ".err");
    EXPECT_THAT(read_all(file), HasSubstr("kind = \"" + kind + "\""));
    // `config show` of the defaults checks them and prints the same keys and values.
    ASSERT_EQ(hilstation("config show '" + file.string() + "'", dir / (kind + ".shown")), 0)
        << read_all(dir / (kind + ".shown.err"));
    const std::string shown = read_all(dir / (kind + ".shown"));
    const std::string listed = read_all(file);
    EXPECT_EQ(shown.substr(shown.find("\n[session]")), listed.substr(listed.find("\n[session]")));
  }
}

TEST(EffectiveConfig, AMissingSessionFileIsNamedWithWhereItWasLookedFor) {
  const hilstation::test::ScratchDir dir("effective_config_test");
  EXPECT_EQ(hilstation("simulate no_such_session", dir / "out"), 1);
  EXPECT_THAT(read_all(dir / "out.err"), HasSubstr("no session file \"no_such_session\""));
}

}  // namespace
