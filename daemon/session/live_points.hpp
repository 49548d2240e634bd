#pragma once
// The console points every board session has (docs/console.md "Points"): the link's counters and
// round trip, the loop's timing and the fault bits, read from the fields that RwaTelemetry and
// SafeTelemetry share.

#include <string>
#include <vector>

#include "daemon/session/live_session.hpp"

namespace hilstation::daemon {

template <class Record, class Fn>
LiveChannel<Record> live_channel(std::string key, std::string name, std::string unit, Fn&& value,
                                 std::string format = "float") {
  return {{std::move(key), std::move(name), std::move(unit), std::move(format)},
          std::forward<Fn>(value)};
}

template <class Record>
void append_link_and_loop_channels(std::vector<LiveChannel<Record>>& c) {
  using R = const Record&;
  c.push_back(live_channel<Record>("link.rtt_ms", "Command round trip (p50 so far)", "ms",
                                   [](R r) { return r.link_rtt_ms; }));
  c.push_back(live_channel<Record>("link.rx_frames", "Frames received", "",
                                   [](R r) { return static_cast<double>(r.link_rx_frames); },
                                   "integer"));
  c.push_back(live_channel<Record>("link.lost_frames", "Frames lost", "",
                                   [](R r) { return static_cast<double>(r.link_lost_frames); },
                                   "integer"));
  c.push_back(live_channel<Record>("link.crc_errors", "CRC errors", "",
                                   [](R r) { return static_cast<double>(r.link_crc_errors); },
                                   "integer"));
  c.push_back(live_channel<Record>("loop.wake_latency_us", "Wake latency", "us",
                                   [](R r) { return r.wake_latency_us; }));
  c.push_back(live_channel<Record>("loop.exec_time_us", "Cycle execution (max so far)", "us",
                                   [](R r) { return r.exec_time_us; }));
  c.push_back(live_channel<Record>("loop.overruns", "Overruns", "",
                                   [](R r) { return static_cast<double>(r.overruns); }, "integer"));
  c.push_back(live_channel<Record>("faults.flags", "Faults active (bit k: fault k)", "",
                                   [](R r) { return static_cast<double>(r.fault_flags); },
                                   "integer"));
}

}  // namespace hilstation::daemon
