#pragma once
// A run directory made by the real binary (`hilstation simulate`, HILSTATION_BINARY), for the e2e
// tests of what reads run directories: `runs`, `compare`, matlab/load_run.m.

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "support/scratch_dir.hpp"
#include "support/shell_command.hpp"

namespace hilstation::test {

// Simulates config/<config> into dir/<name> with the extra arguments; the run's summary, CSV and
// figures are there when it returns (the test fails otherwise, with the binary's output).
inline std::filesystem::path simulate_run(const ScratchDir& dir, const std::string& config,
                                          const std::string& name, const std::string& extra = "") {
  const std::filesystem::path out = dir / name;
  int code = -1;
  const std::string output = run_shell(
      std::string(HILSTATION_BINARY) + " simulate '" + HILSTATION_SOURCE_DIR + "/config/" + config +
          "' --quiet --out '" + out.string() + "' " + extra + " 2>&1",
      &code);
  EXPECT_EQ(code, 0) << output;
  EXPECT_TRUE(std::filesystem::exists(out / "summary.json")) << output;
  return out;
}

}  // namespace hilstation::test
