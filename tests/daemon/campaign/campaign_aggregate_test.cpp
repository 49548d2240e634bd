// The aggregate reads the case directories only: verdicts by the pass criteria, strata counted
// per dimension, Wilson intervals and nearest-rank percentiles against known values.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "daemon/campaign/campaign_aggregate.hpp"
#include "daemon/campaign/case_runner.hpp"
#include "support/scratch_dir.hpp"

namespace hilstation::daemon {
namespace {

TEST(WilsonInterval, MatchesTheClosedFormAtKnownPoints) {
  const PassRate none = wilson_interval(0, 10);
  EXPECT_DOUBLE_EQ(none.lo, 0.0);
  EXPECT_NEAR(none.hi, 0.27753, 1e-5);  // z^2 / (n + z^2)
  const PassRate half = wilson_interval(5, 10);
  EXPECT_NEAR(half.lo, 0.23659, 1e-5);
  EXPECT_NEAR(half.hi, 0.76341, 1e-5);
  const PassRate all = wilson_interval(20, 20);
  EXPECT_NEAR(all.lo, 0.83887, 1e-5);
  EXPECT_DOUBLE_EQ(all.hi, 1.0);
  const PassRate big = wilson_interval(81, 263);  // Newcombe (1998), example of method 3
  EXPECT_NEAR(big.lo, 0.2553, 1e-4);
  EXPECT_NEAR(big.hi, 0.3662, 1e-4);
  EXPECT_EQ(wilson_interval(0, 0).cases, 0);
}

TEST(Percentile, IsNearestRankAndAlwaysOneOfTheValues) {
  const std::vector<double> v{15, 20, 35, 40, 50};
  EXPECT_EQ(percentile(v, 5), 15);
  EXPECT_EQ(percentile(v, 30), 20);
  EXPECT_EQ(percentile(v, 40), 20);
  EXPECT_EQ(percentile(v, 50), 35);
  EXPECT_EQ(percentile(v, 100), 50);
  EXPECT_TRUE(std::isnan(percentile({}, 50)));
}

class CampaignAggregate : public ::testing::Test {
 protected:
  void SetUp() override {
    campaign_ = load_campaign_config(dir_.write(
        "c.toml", "[campaign]\nsessions = [\"" HILSTATION_SOURCE_DIR
                  "/config/rwa_orthogonal3.toml\"]\ncases = 6\nduration_s = 60\n[pass]\n"
                  "band_deg = 0.5\nsettling_limit_s = 20\ntail_limit_deg = 0.3\n"));
  }
  // A case that ran, as the case runner leaves it.
  void ran(int index, const std::string& status, const std::string& summary = "") {
    const auto dir = case_directory(dir_.path(), index);
    std::filesystem::create_directories(dir);
    std::ofstream(dir / "outcome.json")
        << "{\"case\": " << index << ", \"status\": \"" << status << "\", \"wall_s\": 0.5}";
    if (!summary.empty()) std::ofstream(dir / "summary.json") << summary;
  }
  static std::string summary(const std::string& stop, const std::string& settling, double tail) {
    return "{\"attitude\": {\"settling_time_s\": " + settling + ", \"max_abs_euler_deg_tail\": " +
           std::to_string(tail) + "}, \"safe_stop\": {\"reason\": \"" + stop + "\"}}";
  }
  test::ScratchDir dir_{"campaign_aggregate_test"};
  CampaignConfig campaign_;
};

TEST_F(CampaignAggregate, JudgesEachCaseByThePassCriteriaAndCountsTheStrata) {
  ran(0, "ok", summary("completed", "11.6", 0.02));   // pass
  ran(1, "ok", summary("completed", "25.0", 0.02));   // settled late
  ran(2, "ok", summary("completed", "null", 12.0));   // never settled
  ran(3, "ok", summary("overspeed", "11.6", 0.02));   // safe stop
  ran(4, "crashed");
  // case 5 never ran
  const CampaignResult r = aggregate_campaign(campaign_, dir_.path());
  ASSERT_EQ(r.cases.size(), 6u);
  EXPECT_EQ(r.cases[0].verdict, "pass");
  EXPECT_EQ(r.cases[1].verdict, "settled late");
  EXPECT_EQ(r.cases[2].verdict, "never settled");
  EXPECT_EQ(r.cases[3].verdict, "safe stop (overspeed)");
  EXPECT_EQ(r.cases[4].verdict, "crashed");
  EXPECT_EQ(r.cases[5].status, "missing");
  EXPECT_EQ(r.overall.cases, 5);
  EXPECT_EQ(r.overall.passes, 1);
  EXPECT_EQ(r.statuses.at("ok"), 4);
  EXPECT_EQ(r.statuses.at("crashed"), 1);
  EXPECT_EQ(r.statuses.at("missing"), 1);
  // Cases 0, 2, 4 run SMC, 1, 3, 5 PD (one session, two laws).
  EXPECT_EQ(r.strata.at("law").at("smc").cases, 3);
  EXPECT_EQ(r.strata.at("law").at("smc").passes, 1);
  EXPECT_EQ(r.strata.at("law").at("pd").cases, 2);
  int by_kind = 0;
  for (const auto& [kind, rate] : r.strata.at("fault_kind")) by_kind += rate.cases;
  EXPECT_EQ(by_kind, 5);
  const auto j = campaign_json(campaign_, r);
  EXPECT_EQ(j["outcomes"]["missing"], 1);
  EXPECT_EQ(j["not_ok"].size(), 1u);
  EXPECT_EQ(j["not_ok"][0]["outcome"], "cases/00004/outcome.json");
  EXPECT_EQ(j["settling_time_s"]["smc"]["count"], 1);
  EXPECT_TRUE(j.contains("timing"));
}

TEST_F(CampaignAggregate, ATornOutcomeIsACaseStillToRun) {
  const auto dir = case_directory(dir_.path(), 0);
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "outcome.json") << "{\"case\": 0, \"sta";
  EXPECT_FALSE(read_case_outcome(dir).has_value());
  EXPECT_EQ(aggregate_campaign(campaign_, dir_.path()).cases[0].status, "missing");
}

}  // namespace
}  // namespace hilstation::daemon
