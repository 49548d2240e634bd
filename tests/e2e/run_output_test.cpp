// End to end: [output] telemetry = false, figures = false (what a campaign case runs with) leaves
// telemetry.csv and the PNGs out of the run directory and changes no number of summary.json.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "support/scratch_dir.hpp"
#include "support/shell_command.hpp"

namespace {

namespace fs = std::filesystem;

fs::path simulate(const fs::path& config, const fs::path& out, const std::string& extra) {
  int code = -1;
  const std::string output =
      hilstation::test::run_shell(std::string(HILSTATION_BINARY) + " simulate '" + config.string() +
                                      "' --quiet --out '" + out.string() + "' " + extra + " 2>&1",
                                  &code);
  EXPECT_EQ(code, 0) << output;
  return out;
}

// The summary without the loop's wall-clock timings (they differ between any two runs).
nlohmann::json numbers_of(const fs::path& run) {
  nlohmann::json summary = nlohmann::json::parse(std::ifstream(run / "summary.json"));
  summary.erase("loop");
  summary["metrics"].erase("max_exec_time_us");
  return summary;
}

bool has_png(const fs::path& dir) {
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() == ".png") return true;
  }
  return false;
}

TEST(RunOutput, WithoutTelemetryAndFiguresTheRunHasNoCsvNoPngAndTheSameSummary) {
  const hilstation::test::ScratchDir dir("run_output_test");
  const fs::path source = fs::path(HILSTATION_SOURCE_DIR) / "config" / "rwa_orthogonal3.toml";
  std::ifstream in(source);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const fs::path bare = dir.write("rwa_orthogonal3.toml",
                                  text + "\n[output]\ntelemetry = false\nfigures = false\n");
  // Faults at 10 s: the events and the fault-dependent metrics are compared too.
  const std::string args = "--scenario 4.68 --duration 14";
  const fs::path full = simulate(source, dir / "full", args);
  const fs::path lean = simulate(bare, dir / "lean", args);

  EXPECT_TRUE(fs::exists(full / "telemetry.csv"));
  EXPECT_TRUE(has_png(full));
  EXPECT_FALSE(fs::exists(lean / "telemetry.csv"));
  EXPECT_FALSE(has_png(lean));
  for (const char* always : {"summary.json", "events.log", "effective-config.toml"}) {
    EXPECT_TRUE(fs::exists(lean / always)) << always;
  }
  EXPECT_EQ(numbers_of(lean), numbers_of(full));
  EXPECT_NE(hilstation::test::read_text(lean / "effective-config.toml").find("telemetry = false"),
            std::string::npos);
}

}  // namespace
