// The key tables run backwards: the TOML a configuration writes (`config defaults`, a run's
// effective-config.toml) is accepted by its loader and reads back to the same configuration.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "daemon/config/formation_config.hpp"
#include "daemon/config/rwa_config.hpp"
#include "daemon/config/safe_config.hpp"
#include "daemon/config/toml_checker.hpp"
#include "support/scratch_dir.hpp"

namespace hilstation::daemon {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// The text a file's configuration writes, after loading it.
std::string written_after_loading(const fs::path& file) {
  const std::string kind = session_kind(file);
  if (kind == "safe") return safe_config_toml(load_safe_config(file));
  if (kind == "formation") return formation_config_toml(load_formation_config(file));
  return rwa_config_toml(load_rwa_config(file));
}

TEST(ConfigToml, DefaultsOfEveryKindReadBackToTheDefaults) {
  const test::ScratchDir dir("config_toml_test");
  RwaConfig rwa;
  rwa.name = "rwa";
  SafeConfig safe;
  safe.name = "safe";
  FormationConfig formation;
  formation.name = formation.title = "formation";
  for (const auto& [kind, text] : {std::pair{"rwa", rwa_config_toml(rwa)},
                                   std::pair{"safe", safe_config_toml(safe)},
                                   std::pair{"formation", formation_config_toml(formation)}}) {
    const fs::path file = dir.write(std::string(kind) + "_defaults.toml", text);
    EXPECT_EQ(written_after_loading(file), text) << kind;
  }
  // Spot checks that the text holds the defaults, not merely something self-consistent.
  const RwaConfig loaded = load_rwa_config(dir / "rwa_defaults.toml");
  EXPECT_EQ(loaded.name, "rwa");
  EXPECT_EQ(loaded.rate_Hz, rwa.rate_Hz);
  EXPECT_EQ(loaded.inertia_kg_m2, rwa.inertia_kg_m2);
  EXPECT_EQ(loaded.speed_filter_Hz, rwa.speed_filter_Hz);
  EXPECT_FALSE(loaded.offset_observer_Hz.has_value());
  EXPECT_EQ(load_safe_config(dir / "safe_defaults.toml").board_id, safe.board_id);
}

TEST(ConfigToml, OutputTableIsWrittenWithItsMeaningAndReadsBackTurnedOff) {
  const test::ScratchDir dir("config_toml_test");
  RwaConfig rwa;
  rwa.name = "rwa";
  const std::string defaults = rwa_config_toml(rwa);
  EXPECT_THAT(defaults, HasSubstr("[output]\ntelemetry = true  # true or false: write telemetry.csv"));
  EXPECT_THAT(defaults, HasSubstr("figures = true  # true or false: write the PNG figures"));
  // A campaign case's file: both off, read back off, by RWA and SAFE loaders alike.
  rwa.output = {.telemetry = false, .figures = false};
  const RwaConfig rwa_back = load_rwa_config(dir.write("rwa_bare.toml", rwa_config_toml(rwa)));
  EXPECT_FALSE(rwa_back.output.telemetry);
  EXPECT_FALSE(rwa_back.output.figures);
  SafeConfig safe;
  safe.name = "safe";
  EXPECT_THAT(safe_config_toml(safe), HasSubstr("[output]\ntelemetry = true"));
  safe.output = {.telemetry = false, .figures = true};
  const SafeConfig safe_back = load_safe_config(dir.write("safe_bare.toml", safe_config_toml(safe)));
  EXPECT_FALSE(safe_back.output.telemetry);
  EXPECT_TRUE(safe_back.output.figures);
}

// Numbers compare as doubles (an integer may come back as a float), arrays element by element.
bool same_value(const toml::node& a, const toml::node& b) {
  if (a.is_number()) return b.is_number() && a.value<double>() == b.value<double>();
  if (a.is_string()) return b.is_string() && a.value<std::string>() == b.value<std::string>();
  if (a.is_boolean()) return b.is_boolean() && a.value<bool>() == b.value<bool>();
  const toml::array* x = a.as_array();
  const toml::array* y = b.as_array();
  if (x == nullptr || y == nullptr || x->size() != y->size()) return false;
  for (std::size_t i = 0; i < x->size(); ++i) {
    if (!same_value((*x)[i], (*y)[i])) return false;
  }
  return true;
}

// Every key the file sets holds the same value in the written file (file names resolved).
void expect_same_keys(const fs::path& file, const toml::table& original, const toml::table& written) {
  for (const auto& [table_name, table] : original) {
    for (const auto& [key, value] : *table.as_table()) {
      const std::string where = file.filename().string() + ": " + std::string(table_name.str()) +
                                "." + std::string(key.str());
      const toml::node* out = written[table_name][key].node();
      ASSERT_NE(out, nullptr) << where << " was not written";
      if (key == "calibration" || key == "marker") {
        EXPECT_EQ(fs::path(*out->value<std::string>()),
                  fs::absolute(file.parent_path() / *value.value<std::string>()))
            << where;
      } else {
        EXPECT_TRUE(same_value(value, *out)) << where << " changed";
      }
    }
  }
}

TEST(ConfigToml, EveryShippedSessionFileWritesWhatItReads) {
  const test::ScratchDir dir("config_toml_test");
  int files = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(HILSTATION_SOURCE_DIR) / "config")) {
    if (entry.path().extension() != ".toml") continue;
    const toml::table original = parse_toml_file(entry.path());
    if (original["session"].as_table() == nullptr) continue;  // vision files
    const std::string first = written_after_loading(entry.path());
    const fs::path copy = dir.write(entry.path().filename().string(), first);
    expect_same_keys(entry.path(), original, parse_toml_file(copy));
    EXPECT_EQ(written_after_loading(copy), first) << entry.path();
    ++files;
  }
  EXPECT_GE(files, 20);
}

TEST(ConfigToml, WritesEachKeyWithItsRangeUnitOrChoices) {
  RwaConfig c;
  c.name = "rwa";
  c.controller.alpha_Nm_s = 0.25;
  const std::string text = rwa_config_toml(c);
  EXPECT_THAT(text, HasSubstr("[loop]\nrate_hz = 50.0  # allowed 1.0 to 10000.0 Hz\n"));
  EXPECT_THAT(text, HasSubstr("board_id = 1  # allowed 1 to 254\n"));
  EXPECT_THAT(text, HasSubstr("law = \"smc\"  # one of smc, pd\n"));
  EXPECT_THAT(text, HasSubstr("alpha_nm_s = 0.25  # allowed 1e-06 to 10.0\n"));
  EXPECT_THAT(text, HasSubstr("# beta_1_s: not set, the session derives it"));
}

TEST(ConfigToml, StringsAndPathsSurviveTheRoundTrip) {
  const test::ScratchDir dir("config_toml_test");
  FormationConfig f;
  f.name = "quoted";
  f.title = "a \"quoted\" title with a \\ and a\ttab";
  const fs::path file = dir.write("quoted.toml", formation_config_toml(f));
  EXPECT_EQ(load_formation_config(file).title, f.title);

  // A relative calibration is taken beside the session file and written absolute, so the
  // written file works from a run directory.
  const fs::path sub = dir / "lab";
  fs::create_directories(sub);
  const fs::path session = dir.write("lab/safe_lab.toml",
                                     "[session]\nkind = \"safe\"\n[camera]\n"
                                     "calibration = \"table.toml\"\n");
  const SafeConfig loaded = load_safe_config(session);
  EXPECT_EQ(loaded.calibration, sub / "table.toml");
  const std::string text = safe_config_toml(loaded);
  EXPECT_THAT(text, HasSubstr("calibration = \"" + fs::absolute(sub / "table.toml").string()));
  EXPECT_EQ(load_safe_config(dir.write("elsewhere.toml", text)).calibration,
            fs::absolute(sub / "table.toml"));
}

TEST(ConfigToml, SessionNameNamesTheRunAndMustBeAFileName) {
  const test::ScratchDir dir("config_toml_test");
  EXPECT_EQ(load_rwa_config(dir.write("stem.toml", "")).name, "stem");
  EXPECT_EQ(load_rwa_config(dir.write("other.toml", "[session]\nname = \"lab_run\"\n")).name,
            "lab_run");
  try {
    (void)load_rwa_config(dir.write("slash.toml", "[session]\nname = \"a/b\"\n"));
    FAIL() << "a name with a '/' was accepted";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("slash.toml:2: session.name = \"a/b\" must be a non-empty"));
  }
}

}  // namespace
}  // namespace hilstation::daemon
