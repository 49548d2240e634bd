#include "daemon/results/run_summary.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

#include "support/scratch_dir.hpp"

namespace hilstation::daemon {
namespace {

using nlohmann::ordered_json;

// The blocks of an RWA session's summary.json that judge it (rwa_session.cpp).
ordered_json rwa_summary(ordered_json settling_time_s, const char* stop_reason = "completed") {
  return {{"kind", "rwa"},
          {"config", "rwa_orthogonal3"},
          {"attitude",
           {{"band_deg", 0.5},
            {"settling_time_s", settling_time_s},
            {"max_abs_euler_deg_tail", 0.018},
            {"chatter_index", 0.02}}},
          {"safe_stop", {{"reason", stop_reason}, {"acknowledged", true}}}};
}

TEST(RunSummary, AnRwaRunThatSettledAndCompletedPassesWithItsKeyFigures) {
  const RunSummary run = interpret_summary(rwa_summary(11.62));
  EXPECT_EQ(run.kind, "rwa");
  EXPECT_EQ(run.config, "rwa_orthogonal3");
  EXPECT_EQ(verdict_text(run), "pass");
  ASSERT_EQ(run.figures.size(), 3u);
  EXPECT_EQ(run.figures[0], (KeyFigure{"settling_s", "settling", "s", 11.62}));
  EXPECT_EQ(run.figures[1], (KeyFigure{"tail_deg", "tail", "deg", 0.018}));
  EXPECT_EQ(run.figures[2], (KeyFigure{"chatter", "chatter", "", 0.02}));
}

TEST(RunSummary, ARunThatNeverSettledFailsAndNamesTheBand) {
  const RunSummary run = interpret_summary(rwa_summary(nullptr));
  EXPECT_EQ(verdict_text(run), "fail: never within ±0.5 deg");
  EXPECT_EQ(run.figures[0].value, std::nullopt);
}

TEST(RunSummary, TheSafeStopReasonDecidesFirst) {
  EXPECT_EQ(verdict_text(interpret_summary(rwa_summary(nullptr, "signal"))), "stopped: signal");
  EXPECT_EQ(verdict_text(interpret_summary(rwa_summary(11.6, "link_lost"))), "fail: link_lost");
  ordered_json unacknowledged = rwa_summary(11.6);
  unacknowledged["safe_stop"]["acknowledged"] = false;
  EXPECT_EQ(verdict_text(interpret_summary(unacknowledged)),
            "fail: safe stop not acknowledged by the board");
}

TEST(RunSummary, SafeFiguresAreInMillimetresAndTheBandToo) {
  const ordered_json summary{
      {"kind", "safe"},
      {"config", "safe_full"},
      {"position", {{"band_m", 0.02}, {"settling_time_s", nullptr}, {"max_error_m_tail", 0.00175}}},
      {"valves", {{"open_time_total_s", 24.2}}},
      {"safe_stop", {{"reason", "completed"}, {"acknowledged", true}}}};
  const RunSummary run = interpret_summary(summary);
  EXPECT_EQ(verdict_text(run), "fail: never within ±20 mm");
  ASSERT_EQ(run.figures.size(), 3u);
  EXPECT_EQ(run.figures[1].name, "tail_mm");
  EXPECT_DOUBLE_EQ(*run.figures[1].value, 1.75);
}

TEST(RunSummary, StudiesFailWhenTheyDivergeAndNameTheirConfigByName) {
  const RunSummary formation =
      interpret_summary({{"kind", "formation"}, {"name", "formation_nominal"}, {"finite", false}});
  EXPECT_EQ(formation.config, "formation_nominal");
  EXPECT_EQ(verdict_text(formation), "fail: diverged (state not finite)");
  const RunSummary numerical = interpret_summary(
      {{"kind", "rwa"}, {"plant", "numerical"}, {"config", "case1"}, {"diverged_at_s", 12.5}});
  EXPECT_EQ(numerical.kind, "rwa numerical");
  EXPECT_EQ(verdict_text(numerical), "fail: diverged at 12.5 s");
}

TEST(RunSummary, AnUnknownKindPassesWithoutFiguresAndJsonWithoutAKindIsRefused) {
  const RunSummary other = interpret_summary({{"kind", "campaign"}});
  EXPECT_EQ(verdict_text(other), "pass");
  EXPECT_TRUE(other.figures.empty());
  EXPECT_THROW((void)interpret_summary(ordered_json::array()), std::runtime_error);
  EXPECT_THROW((void)interpret_summary({{"kind", 3}}), std::runtime_error);
}

TEST(RunSummary, ReadingAMissingOrBrokenFileNamesIt) {
  test::ScratchDir dir("hilstation-run-summary");
  try {
    (void)read_summary_file(dir.path());
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find((dir / "summary.json").string()), std::string::npos);
  }
  dir.write("summary.json", "{\"kind\": ");
  EXPECT_THROW((void)read_summary_file(dir.path()), std::runtime_error);
  dir.write("summary.json", R"({"kind": "rwa", "b": 1, "a": 2})");
  EXPECT_EQ(read_summary_file(dir.path()).begin().key(), "kind");  // file order kept
}

}  // namespace
}  // namespace hilstation::daemon
