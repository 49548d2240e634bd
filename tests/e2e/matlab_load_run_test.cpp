// End to end: matlab/load_run.m and plot_run.m under Debian's GNU Octave (octave-cli, headless) on
// run directories the real binary made, checked against what the C++ side reads from the same
// files (tests/matlab/load_run_test.m holds the checks; any failed one exits octave non-zero).

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "support/scratch_dir.hpp"
#include "support/shell_command.hpp"
#include "support/simulated_run.hpp"

namespace {

namespace fs = std::filesystem;
using hilstation::test::run_shell;
using hilstation::test::ScratchDir;

std::size_t csv_columns(const fs::path& dir) {
  std::ifstream in(dir / "telemetry.csv");
  std::string header;
  std::getline(in, header);
  return static_cast<std::size_t>(std::count(header.begin(), header.end(), ',')) + 1;
}

// Runs load_run_test.m on the run and returns octave's output; the test fails on a non-zero exit.
void check_in_octave(const ScratchDir& dir, const fs::path& run, const std::string& kind,
                     const std::string& figure_key, const std::string& figures) {
  std::ifstream in(run / "summary.json");
  const nlohmann::json summary = nlohmann::json::parse(in);
  std::string pointer = "/" + figure_key;  // "attitude.settling_time_s" as a JSON pointer
  std::replace(pointer.begin(), pointer.end(), '.', '/');
  const double expected = summary[nlohmann::json::json_pointer(pointer)].get<double>();
  char value[32];
  std::snprintf(value, sizeof value, "%.17g", expected);
  const std::string source = HILSTATION_SOURCE_DIR;
  const std::string eval = "addpath('" + source + "/matlab', '" + source + "/tests/matlab'); " +
                           "load_run_test('" + run.string() + "', '" + kind + "', '" + figure_key +
                           "', " + value + ", " + std::to_string(csv_columns(run)) + ", '" +
                           (dir / "figures").string() + "', " + figures + ")";
  int code = -1;
  const std::string out =
      run_shell("octave-cli --no-gui --no-history --eval \"" + eval + "\" 2>&1", &code);
  EXPECT_EQ(code, 0) << "octave-cli (scripts/install-deps.sh installs it): " << out;
  EXPECT_NE(out.find("load_run_test: " + run.filename().string() + " (" + kind + ") ok"),
            std::string::npos)
      << out;
}

TEST(MatlabLoadRun, LoadsAnRwaRunAndWritesItsFiguresUnderOctave) {
  ScratchDir dir("hilstation-e2e-matlab");
  const fs::path run = hilstation::test::simulate_run(dir, "rwa_orthogonal3.toml", "rwa");
  check_in_octave(dir, run, "rwa", "attitude.settling_time_s", "{'attitude', 'wheels'}");
  for (const char* figure : {"rwa_attitude.png", "rwa_wheels.png"}) {
    EXPECT_GT(fs::file_size(dir / "figures" / figure), 1000u) << figure;
  }
}

TEST(MatlabLoadRun, LoadsASafeRunAndWritesItsFiguresUnderOctave) {
  ScratchDir dir("hilstation-e2e-matlab");
  const fs::path run =
      hilstation::test::simulate_run(dir, "safe_full.toml", "safe", "--duration 8");
  check_in_octave(dir, run, "safe", "position.max_error_m_tail", "{'position', 'path'}");
  for (const char* figure : {"safe_position.png", "safe_path.png"}) {
    EXPECT_GT(fs::file_size(dir / "figures" / figure), 1000u) << figure;
  }
}

}  // namespace
