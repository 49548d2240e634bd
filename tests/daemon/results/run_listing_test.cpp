#include "daemon/results/run_listing.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>

#include "support/scratch_dir.hpp"

namespace hilstation::daemon {
namespace {

namespace fs = std::filesystem;

// A run directory as a session leaves it, reduced to what the listing reads.
void make_run(const test::ScratchDir& root, const std::string& name, const std::string& started,
              const std::string& summary) {
  fs::create_directory(root / name);
  root.write(name + "/summary.json", summary);
  root.write(name + "/events.log", started + "Z t=0.000000 INFO session: RWA session\n");
}

const char* kPassingRwa = R"({"kind": "rwa", "config": "rwa_orthogonal3",
  "attitude": {"band_deg": 0.5, "settling_time_s": 11.62, "max_abs_euler_deg_tail": 0.018,
               "chatter_index": 0.02},
  "safe_stop": {"reason": "completed", "acknowledged": true}})";

TEST(RunListing, ListsNewestFirstAndKeepsWhatIsNotARunAsSuch) {
  test::ScratchDir root("hilstation-run-listing");
  make_run(root, "older", "2026-12-10T10:00:00.000", kPassingRwa);
  make_run(root, "newer", "2026-12-11T09:30:05.123", kPassingRwa);
  make_run(root, "broken", "2026-12-09T00:00:00.000", "{\"kind\": ");
  fs::create_directory(root / "notes");
  root.write("stray.txt", "a file, not a directory: not listed");

  const std::vector<RunListing> runs = list_runs(root.path());
  ASSERT_EQ(runs.size(), 4u);
  EXPECT_EQ(runs[0].dir.filename(), "notes");  // made just now: newest
  EXPECT_EQ(runs[0].problem, "not a run");
  EXPECT_EQ(runs[1].dir.filename(), "newer");
  EXPECT_EQ(runs[1].time_utc, "2026-12-11T09:30:05.123Z");
  ASSERT_TRUE(runs[1].summary.has_value());
  EXPECT_EQ(runs[2].dir.filename(), "older");
  EXPECT_EQ(runs[3].dir.filename(), "broken");
  EXPECT_EQ(runs[3].problem, "broken summary.json");
  EXPECT_NE(runs[3].detail.find("not JSON"), std::string::npos);
}

TEST(RunListing, TheTableHasOneAlignedLinePerRunWithVerdictAndFigures) {
  test::ScratchDir root("hilstation-run-listing");
  make_run(root, "rwa-a", "2026-12-12T09:30:05.123", kPassingRwa);
  make_run(root, "b", "2026-12-11T09:30:05.123", R"({"kind": "rwa", "config": "x",
      "attitude": {"band_deg": 0.5, "settling_time_s": null},
      "safe_stop": {"reason": "completed", "acknowledged": true}})");
  const std::string table = runs_table(list_runs(root.path()));
  EXPECT_EQ(table,
            "name   config           kind  date (UTC)           verdict                      key "
            "figures\n"
            "rwa-a  rwa_orthogonal3  rwa   2026-12-12 09:30:05  pass                         "
            "settling 11.62 s, tail 0.018 deg, chatter 0.02\n"
            "b      x                rwa   2026-12-11 09:30:05  fail: never within ±0.5 deg  "
            "settling -, tail -, chatter -\n");
}

TEST(RunListing, JsonCarriesTheFiguresByNameWithNullForMissing) {
  test::ScratchDir root("hilstation-run-listing");
  make_run(root, "rwa-a", "2026-12-12T09:30:05.123", kPassingRwa);
  fs::create_directory(root / "empty");
  const nlohmann::ordered_json j = runs_json(list_runs(root.path()));
  ASSERT_EQ(j.size(), 2u);
  EXPECT_EQ(j[0]["problem"], "not a run");
  EXPECT_EQ(j[1]["verdict"], "pass");
  EXPECT_EQ(j[1]["figures"]["settling_s"], 11.62);
  EXPECT_EQ(j[1]["figures"]["tail_deg"], 0.018);
}

TEST(RunListing, AMissingRunsFolderIsAnError) {
  EXPECT_THROW((void)list_runs("/nonexistent/runs"), std::runtime_error);
}

}  // namespace
}  // namespace hilstation::daemon
