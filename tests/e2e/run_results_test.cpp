// End to end: `hilstation runs` and `hilstation compare` on run directories the real binary
// made with `simulate`, beside a directory that is not a run and one with a broken summary.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "support/scratch_dir.hpp"
#include "support/shell_command.hpp"
#include "support/simulated_run.hpp"

namespace {

namespace fs = std::filesystem;
using hilstation::test::run_shell;
using hilstation::test::ScratchDir;
using hilstation::test::simulate_run;

nlohmann::json summary_of(const fs::path& dir) {
  std::ifstream in(dir / "summary.json");
  return nlohmann::json::parse(in);
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::string hilstation(const std::string& args, int* code) {
  return run_shell(std::string(HILSTATION_BINARY) + " " + args + " 2>&1", code);
}

TEST(RunsCommand, ListsEveryDirectoryNewestFirstWithVerdictAndKeyFigures) {
  ScratchDir dir("hilstation-e2e-runs");
  const fs::path settled = simulate_run(dir, "rwa_orthogonal3.toml", "settled");
  const fs::path cut = simulate_run(dir, "rwa_orthogonal3.toml", "cut", "--duration 5");
  fs::create_directory(dir / "broken");
  dir.write("broken/summary.json", "{\"kind\": \"rwa\", ");
  fs::create_directory(dir / "notes");

  int code = -1;
  const std::string table = hilstation("runs '" + dir.path().string() + "'", &code);
  ASSERT_EQ(code, 0) << table;
  const std::vector<std::string> lines = lines_of(table);
  ASSERT_EQ(lines.size(), 5u) << table;
  EXPECT_EQ(lines[0].rfind("name", 0), 0u) << table;
  // The broken and the empty directories were made last; "cut" was simulated after "settled".
  std::vector<std::string> order;
  for (std::size_t i = 1; i < lines.size(); ++i)
    order.push_back(lines[i].substr(0, lines[i].find(' ')));
  EXPECT_LT(std::find(order.begin(), order.end(), "cut") - order.begin(),
            std::find(order.begin(), order.end(), "settled") - order.begin())
      << table;
  const auto line_of = [&](const std::string& name) {
    for (const auto& l : lines) {
      if (l.rfind(name + " ", 0) == 0) return l;
    }
    return std::string();
  };
  EXPECT_NE(line_of("settled").find("rwa_orthogonal3  rwa"), std::string::npos) << table;
  EXPECT_NE(line_of("settled").find("pass"), std::string::npos) << table;
  EXPECT_NE(line_of("settled").find("settling 11."), std::string::npos) << table;
  EXPECT_NE(line_of("cut").find("fail: never within ±0.5 deg"), std::string::npos) << table;
  EXPECT_NE(line_of("broken").find("broken summary.json"), std::string::npos) << table;
  EXPECT_NE(line_of("notes").find("not a run"), std::string::npos) << table;

  const nlohmann::json listed =
      nlohmann::json::parse(hilstation("runs --json '" + dir.path().string() + "'", &code));
  EXPECT_EQ(code, 0);
  bool found = false;
  for (const auto& run : listed) {
    if (run["name"] != "settled") continue;
    found = true;
    EXPECT_EQ(run["figures"]["settling_s"], summary_of(settled)["attitude"]["settling_time_s"]);
    EXPECT_EQ(run["figures"]["chatter"], summary_of(settled)["attitude"]["chatter_index"]);
  }
  EXPECT_TRUE(found) << listed.dump(2);

  EXPECT_NE(hilstation("runs '" + (dir / "none").string() + "'", &code).find("no runs directory"),
            std::string::npos);
  EXPECT_NE(code, 0);
}

TEST(CompareCommand, PrintsTheSummariesSideBySideAndDrawsBothRunsOnOneFigure) {
  ScratchDir dir("hilstation-e2e-compare");
  const fs::path a = simulate_run(dir, "rwa_orthogonal3.toml", "a");
  const fs::path b = simulate_run(dir, "rwa_pyramid4.toml", "b");
  const fs::path png = dir / "a-vs-b.png";
  int code = -1;
  const std::string out = hilstation(
      "compare '" + a.string() + "' '" + b.string() + "' --out '" + png.string() + "'", &code);
  ASSERT_EQ(code, 0) << out;
  const double settling_a = summary_of(a)["attitude"]["settling_time_s"].get<double>();
  std::string row;
  for (const auto& line : lines_of(out)) {
    if (line.rfind("attitude.settling_time_s ", 0) == 0) row = line;
  }
  ASSERT_FALSE(row.empty()) << out;
  std::istringstream fields(row.substr(row.find(' ')));
  double shown_a = 0.0;
  fields >> shown_a;
  EXPECT_NEAR(shown_a, settling_a, 1e-4 * settling_a) << row;
  for (const auto& line : lines_of(out)) {
    if (line.rfind("config ", 0) == 0) row = line;
  }
  EXPECT_NE(row.find("rwa_orthogonal3"), std::string::npos) << out;
  EXPECT_NE(row.find("rwa_pyramid4"), std::string::npos) << out;
  EXPECT_NE(row.find("differs"), std::string::npos) << out;
  EXPECT_NE(out.find("figure: " + png.string()), std::string::npos) << out;
  ASSERT_TRUE(fs::exists(png));
  EXPECT_GT(fs::file_size(png), 10000u);
}

TEST(CompareCommand, RefusesRunsOfDifferentKindsAndNamesBoth) {
  ScratchDir dir("hilstation-e2e-compare");
  const fs::path rwa = simulate_run(dir, "rwa_orthogonal3.toml", "rwa", "--duration 2");
  const fs::path safe = simulate_run(dir, "safe_full.toml", "safe", "--duration 2");
  int code = -1;
  const std::string out =
      hilstation("compare '" + rwa.string() + "' '" + safe.string() + "'", &code);
  EXPECT_NE(code, 0);
  EXPECT_NE(out.find("A (" + rwa.string() + ") is a rwa run and B (" + safe.string() +
                     ") a safe run; only runs of one kind compare"),
            std::string::npos)
      << out;
}

}  // namespace
