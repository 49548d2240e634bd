#include "daemon/results/summary_json.hpp"

#include <chrono>
#include <cmath>

namespace hilstation::daemon {

using nlohmann::ordered_json;

ordered_json timing_json(const timing::TimingSummary& s) {
  return {{"p50", s.p50_us}, {"p99", s.p99_us}, {"max", s.max_us}};
}

ordered_json optional_json(const std::optional<double>& v) {
  return v ? ordered_json(*v) : ordered_json(nullptr);
}

ordered_json finite_json(double v) {
  return std::isfinite(v) ? ordered_json(v) : ordered_json(nullptr);
}

ordered_json phases_json(const TimingSnapshot& loop) {
  return {{"read", timing_json(loop.read)},
          {"update", timing_json(loop.update)},
          {"write", timing_json(loop.write)}};
}

ordered_json loop_summary_json(const TimingSnapshot& loop, double rate_Hz, OverrunPolicy policy,
                               const RealtimeSetup& rt, bool manual_clock,
                               std::uint64_t stale_report_cycles) {
  return {
      {"rate_hz", rate_Hz},
      {"cycles", loop.cycles},
      {"overruns", loop.overruns},
      {"slips", loop.slips},
      {"overrun_policy", to_string(policy)},
      {"spin_margin_us",
       std::chrono::duration_cast<std::chrono::microseconds>(loop.spin_margin).count()},
      {"wake_latency_us", timing_json(loop.wake_latency)},
      {"execution_us", timing_json(loop.execution)},
      {"phases_us", phases_json(loop)},
      {"drift_ms", loop.drift_ms},
      {"sched_fifo", rt.sched_fifo},
      {"memory_locked", rt.memory_locked},
      {"realtime", manual_clock ? "manual clock" : rt.summary()},
      {"stale_report_cycles", stale_report_cycles},
  };
}

ordered_json study_loop_json(const TimingSnapshot& loop, double rate_Hz) {
  return {
      {"rate_hz", rate_Hz},
      {"cycles", loop.cycles},
      {"realtime", "manual clock"},
      {"execution_us", timing_json(loop.execution)},
      {"phases_us", phases_json(loop)},
  };
}

ordered_json link_summary_json(const drivers::LinkStats& link, const std::string& device) {
  return {
      {"device", device},
      {"tx_frames", link.frames_tx},
      {"rx_frames", link.frames_rx},
      {"crc_errors", link.crc_errors},
      {"framing_errors", link.framing_errors},
      {"lost_frames", link.lost_frames},
      {"bytes_discarded", link.bytes_discarded},
      {"rtt_ms",
       {{"p50", link.rtt.p50_us / 1e3}, {"p99", link.rtt.p99_us / 1e3}, {"max", link.rtt.max_us / 1e3}}},
  };
}

ordered_json faults_json(const std::vector<FaultSpec>& host, const std::vector<std::string>& board) {
  ordered_json faults = ordered_json::array();
  for (const auto& f : host) faults.push_back({{"spec", f.text}, {"side", "host"}});
  for (const auto& f : board) faults.push_back({{"spec", f}, {"side", "board"}});
  return faults;
}

}  // namespace hilstation::daemon
