#pragma once
// Checks on the blocks every summary.json shares (daemon/results/summary_json.hpp).

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

namespace hilstation::test {

// loop.phases_us: read, update and write, each with p50 <= p99 <= max, finite and >= 0 (the
// session skeleton times every phase of every cycle; daemon/session/session_runner.hpp).
inline void expect_phase_timing(const nlohmann::json& loop) {
  ASSERT_TRUE(loop.contains("phases_us")) << loop.dump();
  for (const char* phase : {"read", "update", "write"}) {
    const auto& p = loop["phases_us"][phase];
    ASSERT_TRUE(p.is_object()) << phase;
    const double p50 = p["p50"].get<double>(), p99 = p["p99"].get<double>(),
                 max = p["max"].get<double>();
    EXPECT_TRUE(std::isfinite(max)) << phase;
    EXPECT_GE(p50, 0.0) << phase;
    EXPECT_LE(p50, p99) << phase;
    EXPECT_LE(p99, max) << phase;
  }
}

}  // namespace hilstation::test
