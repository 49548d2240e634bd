#include "daemon/session/safe/safe_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "daemon/results/run_metrics.hpp"

namespace hilstation::daemon {
namespace {

double error_m(const SafeTelemetry& r) noexcept { return std::hypot(r.error_I_m[0], r.error_I_m[1]); }

// Nearest-rank percentile of an unsorted copy; 0 for none.
double percentile(std::vector<double> values, double p) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const auto rank = static_cast<std::size_t>(std::ceil(p / 100.0 * static_cast<double>(values.size())));
  return values[std::clamp<std::size_t>(rank, 1, values.size()) - 1];
}

}  // namespace

SafeRunMetrics compute_safe_metrics(std::span<const SafeTelemetry> records, double band_m,
                                    double tail_s) {
  SafeRunMetrics m;
  if (records.empty()) return m;
  m.settling_time_s = settling_time_s(records, [band_m](const SafeTelemetry& r) {
    return error_m(r) <= band_m;  // NaN (no pose yet) is outside the band
  });
  const auto tail = tail_window(records, tail_s);
  double sum_sq = 0.0;
  std::size_t with_pose = 0;
  for (const SafeTelemetry& r : tail) {
    const double e = error_m(r);
    if (!std::isfinite(e)) continue;  // no pose yet: counted nowhere, as in the band test
    m.max_error_m_tail = std::max(m.max_error_m_tail, e);
    sum_sq += e * e;
    ++with_pose;
    for (std::size_t k = 0; k < 2; ++k) {
      m.max_abs_error_m_tail[k] = std::max(m.max_abs_error_m_tail[k], std::abs(r.error_I_m[k]));
    }
  }
  m.rms_error_m_tail = with_pose > 0 ? std::sqrt(sum_sq / static_cast<double>(with_pose)) : NAN;
  m.final_error_m = error_m(records.back());
  std::vector<double> ages;
  ages.reserve(records.size());
  for (std::size_t i = 0; i < records.size(); ++i) {
    const SafeTelemetry& r = records[i];
    const double dt = i + 1 < records.size() ? records[i + 1].t_s - r.t_s
                      : i > 0                ? r.t_s - records[i - 1].t_s
                                             : 0.0;
    for (std::size_t v = 0; v < kSafeValves; ++v) {
      if ((r.valves_applied >> v) & 1u) m.valve_open_time_s[v] += dt;
    }
    if (r.status_flags & safe_status::kSafetyHold) m.time_safety_hold_s += dt;
    // The age of the poses the law used: cycles held on a stale pose do not count.
    if (std::isfinite(r.pose_age_ms) && !(r.status_flags & safe_status::kPoseStale)) {
      ages.push_back(r.pose_age_ms);
    }
  }
  for (const double t : m.valve_open_time_s) m.valve_open_time_total_s += t;
  const double run_s = records.back().t_s - records.front().t_s;
  for (std::size_t i = 1; i < records.size() && run_s > 0.0; ++i) {
    const std::uint32_t opened = records[i].valves_applied & ~records[i - 1].valves_applied;
    for (std::size_t v = 0; v < kSafeValves; ++v) {
      if ((opened >> v) & 1u) m.valve_openings_per_s[v] += 1.0 / run_s;
    }
  }
  for (const double f : m.valve_openings_per_s) m.valve_openings_per_s_total += f;
  m.pose_age_ms_p50 = percentile(ages, 50.0);
  m.pose_age_ms_p99 = percentile(ages, 99.0);
  m.pose_age_ms_max = ages.empty() ? 0.0 : *std::max_element(ages.begin(), ages.end());
  return m;
}

}  // namespace hilstation::daemon
