#include "daemon/results/summary_comparison.hpp"

#include <gtest/gtest.h>

namespace hilstation::daemon {
namespace {

using nlohmann::ordered_json;

TEST(SummaryComparison, KeepsTheNumbersBothHaveAndTheOtherValuesThatDifferInTheOrderOfA) {
  const ordered_json a = ordered_json::parse(
      R"({"kind": "rwa", "attitude": {"settling_time_s": 11.6, "band_deg": 0.5},
          "wheels": [1.0, 2.0], "only_a": 1})");
  const ordered_json b = ordered_json::parse(
      R"({"attitude": {"band_deg": 0.5, "settling_time_s": null}, "kind": "rwa",
          "wheels": [1.5], "only_b": 2})");
  const std::vector<SharedLeaf> leaves = shared_leaves(a, b);
  ASSERT_EQ(leaves.size(), 3u);  // "kind" is the same text in both
  EXPECT_EQ(leaves[0], (SharedLeaf{"attitude.settling_time_s", 11.6, nullptr}));
  EXPECT_EQ(leaves[1], (SharedLeaf{"attitude.band_deg", 0.5, 0.5}));
  EXPECT_EQ(leaves[2], (SharedLeaf{"wheels.0", 1.0, 1.5}));
}

TEST(SummaryComparison, TheTableGivesBMinusAForNumbersAndSaysWhenOtherValuesDiffer) {
  const std::vector<SharedLeaf> leaves{{"attitude.settling_time_s", 11.62, 12.0},
                                       {"mode", "simulate", "hil"},
                                       {"loop.sched_fifo", true, false},
                                       {"attitude.chatter_index", 0.02, nullptr}};
  EXPECT_EQ(comparison_table(leaves, "run-a", "run-b"),
            "A: run-a\n"
            "B: run-b\n"
            "summary key               A         B      B-A\n"
            "attitude.settling_time_s  11.62     12     +0.38\n"
            "mode                      simulate  hil    differs\n"
            "loop.sched_fifo           true      false  differs\n"
            "attitude.chatter_index    0.02      null   differs\n");
}

}  // namespace
}  // namespace hilstation::daemon
