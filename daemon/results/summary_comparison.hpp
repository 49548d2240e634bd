#pragma once
// `hilstation compare`: the values of two summary.json side by side, A, B and B - A, for the
// leaves both have (attitude.settling_time_s, loop.wake_latency_us.p99,
// wheels.offset_estimate_V_final.2).

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace hilstation::daemon {

struct SharedLeaf {
  std::string key;  // the JSON pointer with dots: "attitude.settling_time_s"
  nlohmann::ordered_json a, b;
  friend bool operator==(const SharedLeaf&, const SharedLeaf&) = default;
};

// The leaves present in both (array elements by index), in A's order: every number, and the other
// values (strings, booleans, nulls, a number against null) only where they differ, so that the
// constant texts of a summary do not crowd the figures.
[[nodiscard]] std::vector<SharedLeaf> shared_leaves(const nlohmann::ordered_json& a,
                                                    const nlohmann::ordered_json& b);

// "key  A  B  B-A" under a header naming the runs: B - A for two numbers, else "differs".
[[nodiscard]] std::string comparison_table(const std::vector<SharedLeaf>& leaves,
                                           const std::string& name_a, const std::string& name_b);

}  // namespace hilstation::daemon
