#pragma once
// The blocks of summary.json that every session and study writes the same way: the loop (rate,
// cycles, overruns, wake latency, execution and the read / update / write phases), the link, the
// faults and the recorder. Each session adds its own blocks around them.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "daemon/core/fault_spec.hpp"
#include "daemon/core/realtime.hpp"
#include "daemon/core/scheduler.hpp"
#include "drivers/link_stats.hpp"

namespace hilstation::daemon {

// {"p50", "p99", "max"} in microseconds.
[[nodiscard]] nlohmann::ordered_json timing_json(const timing::TimingSummary& s);
[[nodiscard]] nlohmann::ordered_json optional_json(const std::optional<double>& v);
// The value, or null for NaN and infinities (which JSON cannot hold).
[[nodiscard]] nlohmann::ordered_json finite_json(double v);

// "phases_us": {"read", "update", "write"}, each timing_json (design.md §4).
[[nodiscard]] nlohmann::ordered_json phases_json(const TimingSnapshot& loop);

// summary.json "loop" of a session: rate, cycles, overruns, slips, the spin margin, wake latency,
// execution, the phases, drift, real time.
[[nodiscard]] nlohmann::ordered_json loop_summary_json(const TimingSnapshot& loop, double rate_Hz,
                                                       OverrunPolicy policy,
                                                       const RealtimeSetup& rt, bool manual_clock,
                                                       std::uint64_t stale_report_cycles);
// summary.json "loop" of an offline study (manual clock, one cycle per step): rate, cycles,
// execution and the phases.
[[nodiscard]] nlohmann::ordered_json study_loop_json(const TimingSnapshot& loop, double rate_Hz);

// summary.json "link": device, frames, errors, RTT.
[[nodiscard]] nlohmann::ordered_json link_summary_json(const drivers::LinkStats& link,
                                                       const std::string& device);

// summary.json "faults": [{"spec", "side": "host"}, ..., {"spec", "side": "board"}, ...].
[[nodiscard]] nlohmann::ordered_json faults_json(const std::vector<FaultSpec>& host,
                                                 const std::vector<std::string>& board);

}  // namespace hilstation::daemon
