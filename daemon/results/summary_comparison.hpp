#pragma once
// `hilstation compare`: the values of two summary.json side by side, A, B and B - A, for every
// leaf both have (attitude.settling_time_s, loop.wake_latency_us.p99,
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

// The leaves (numbers, strings, booleans, nulls; array elements by index) present in both, in
// A's order.
[[nodiscard]] std::vector<SharedLeaf> shared_leaves(const nlohmann::ordered_json& a,
                                                    const nlohmann::ordered_json& b);

// "key  A  B  B-A" under a header naming the runs. B - A for two numbers; "differs" for other
// values that are not equal; "" when equal.
[[nodiscard]] std::string comparison_table(const std::vector<SharedLeaf>& leaves,
                                           const std::string& name_a, const std::string& name_b);

}  // namespace hilstation::daemon
