#include "daemon/session/rwa/rwa_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <nlohmann/json.hpp>

#include "daemon/results/signal_filters.hpp"

namespace hilstation::daemon {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool within_band(const RwaTelemetry& r, double band_deg) {
  // Written so that NaN counts as outside the band.
  return std::all_of(r.euler321_deg.begin(), r.euler321_deg.end(),
                     [band_deg](double a) { return std::abs(a) <= band_deg; });
}

int wheels_of(const RwaTelemetry& r) { return std::clamp(r.wheel_count, 0, kMaxTelemetryWheels); }

template <class Field>
double max_abs_over_wheels(std::span<const RwaTelemetry> records, Field field) {
  double m = 0.0;
  for (const auto& r : records) {
    const auto& values = field(r);
    for (int i = 0; i < wheels_of(r); ++i) {
      m = std::max(m, std::abs(values[static_cast<std::size_t>(i)]));
    }
  }
  return m;
}

// Duration each record stands for: the time to the next record; the last one repeats the step
// before it (0 for a single record).
double record_dt_s(std::span<const RwaTelemetry> records, std::size_t i) {
  if (i + 1 < records.size()) {
    return records[i + 1].t_s - records[i].t_s;
  }
  if (i >= 1) {
    return records[i].t_s - records[i - 1].t_s;
  }
  return 0.0;
}

template <class Pred>
double time_where(std::span<const RwaTelemetry> records, Pred pred) {
  double total = 0.0;
  for (std::size_t i = 0; i < records.size(); ++i) {
    if (pred(records[i])) {
      total += record_dt_s(records, i);
    }
  }
  return total;
}

template <class Pred>
std::optional<double> first_time_where(std::span<const RwaTelemetry> records, Pred pred) {
  for (const auto& r : records) {
    if (pred(r)) {
      return r.t_s;
    }
  }
  return std::nullopt;
}

nlohmann::json number_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}
nlohmann::json number_or_null(const std::optional<double>& v) {
  return v ? number_or_null(*v) : nlohmann::json(nullptr);
}
template <std::size_t N>
nlohmann::json numbers_or_null(const std::array<double, N>& values, std::size_t count = N) {
  nlohmann::json a = nlohmann::json::array();
  for (std::size_t i = 0; i < std::min(count, N); ++i) {
    a.push_back(number_or_null(values[i]));
  }
  return a;
}

}  // namespace

std::optional<double> attitude_settling_time_s(std::span<const RwaTelemetry> records,
                                               double band_deg) {
  return settling_time_s(records, [band_deg](const RwaTelemetry& r) { return within_band(r, band_deg); });
}

double max_abs_euler_deg_tail(std::span<const RwaTelemetry> records, double tail_s) {
  const auto window = tail_window(records, tail_s);
  if (window.empty()) {
    return kNaN;
  }
  double m = 0.0;
  for (const auto& r : window) {
    for (const double a : r.euler321_deg) {
      if (std::isnan(a)) {
        return kNaN;  // an unknown attitude is not an accuracy
      }
      m = std::max(m, std::abs(a));
    }
  }
  return m;
}

std::array<double, 3> rms_euler_deg_tail_per_axis(std::span<const RwaTelemetry> records,
                                                  double tail_s) {
  const auto window = tail_window(records, tail_s);
  if (window.empty()) {
    return {kNaN, kNaN, kNaN};
  }
  std::array<double, 3> sum_sq{};
  for (const auto& r : window) {
    for (std::size_t k = 0; k < 3; ++k) {
      sum_sq[k] += r.euler321_deg[k] * r.euler321_deg[k];
    }
  }
  std::array<double, 3> rms{};
  for (std::size_t k = 0; k < 3; ++k) {
    rms[k] = std::sqrt(sum_sq[k] / static_cast<double>(window.size()));
  }
  return rms;
}

double rms_euler_deg_tail(std::span<const RwaTelemetry> records, double tail_s) {
  const auto per_axis = rms_euler_deg_tail_per_axis(records, tail_s);
  return std::sqrt(
      (per_axis[0] * per_axis[0] + per_axis[1] * per_axis[1] + per_axis[2] * per_axis[2]) / 3.0);
}

double max_abs_wheel_speed_rad_s(std::span<const RwaTelemetry> records) {
  return max_abs_over_wheels(
      records, [](const RwaTelemetry& r) -> const auto& { return r.wheel_speed_rad_s; });
}

std::array<double, kMaxTelemetryWheels> max_abs_wheel_speed_per_wheel_rad_s(
    std::span<const RwaTelemetry> records) {
  std::array<double, kMaxTelemetryWheels> m{};
  for (const auto& r : records) {
    for (int i = 0; i < wheels_of(r); ++i) {
      const auto k = static_cast<std::size_t>(i);
      m[k] = std::max(m[k], std::abs(r.wheel_speed_rad_s[k]));
    }
  }
  return m;
}

double max_abs_voltage_V(std::span<const RwaTelemetry> records) {
  return max_abs_over_wheels(
      records, [](const RwaTelemetry& r) -> const auto& { return r.voltage_cmd_V; });
}

double max_abs_reaction_torque_Nm(std::span<const RwaTelemetry> records) {
  return max_abs_over_wheels(
      records, [](const RwaTelemetry& r) -> const auto& { return r.reaction_torque_Nm; });
}

double max_abs_body_torque_Nm(std::span<const RwaTelemetry> records) {
  double m = 0.0;
  for (const auto& r : records) {
    for (const double v : r.torque_B_Nm) {
      m = std::max(m, std::abs(v));
    }
  }
  return m;
}

double time_with_status_s(std::span<const RwaTelemetry> records, std::uint32_t status_mask) {
  return time_where(records, [status_mask](const RwaTelemetry& r) {
    return (r.status_flags & status_mask) == status_mask;
  });
}

double time_at_voltage_limit_s(std::span<const RwaTelemetry> records) {
  return time_with_status_s(records, rwa_status::kVoltageLimited);
}

double time_at_voltage_limit_s(std::span<const RwaTelemetry> records, double limit_V) {
  return time_where(records, [limit_V](const RwaTelemetry& r) {
    for (int i = 0; i < wheels_of(r); ++i) {
      if (std::abs(r.voltage_cmd_V[static_cast<std::size_t>(i)]) >= limit_V) {
        return true;
      }
    }
    return false;
  });
}

std::optional<double> fault_onset_s(std::span<const RwaTelemetry> records, int fault_index) {
  if (fault_index < 0 || fault_index >= 32) {
    return std::nullopt;
  }
  const std::uint32_t bit = 1u << static_cast<unsigned>(fault_index);
  return first_time_where(records,
                          [bit](const RwaTelemetry& r) { return (r.fault_flags & bit) != 0; });
}

SlewChatter slew_chatter(std::span<const RwaTelemetry> records,
                         std::optional<double> settling_time_s) {
  constexpr SlewChatter kUnknown{.torque_rms_Nm = kNaN, .index = kNaN};
  if (records.size() < 3) return kUnknown;
  const double rate_Hz = static_cast<double>(records.size() - 1) /
                         (records.back().t_s - records.front().t_s);
  const double to_s = settling_time_s.value_or(records.back().t_s);
  std::vector<double> high_sq(records.size(), 0.0);  // |torque above the cutoff|^2
  for (std::size_t axis = 0; axis < 3; ++axis) {
    std::vector<double> torque;
    torque.reserve(records.size());
    for (const auto& r : records) torque.push_back(r.torque_B_Nm[axis]);
    const std::vector<double> high = above_cutoff(torque, rate_Hz, kChatterCutoff_Hz);
    if (high.empty()) return kUnknown;
    for (std::size_t i = 0; i < high.size(); ++i) high_sq[i] += high[i] * high[i];
  }
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < records.size(); ++i) {
    if (records[i].t_s < kChatterFrom_s || records[i].t_s > to_s) continue;
    sum += high_sq[i];
    ++n;
  }
  const double peak_Nm = max_abs_body_torque_Nm(records);
  if (n == 0 || !(peak_Nm > 0.0)) return kUnknown;
  const double rms_Nm = std::sqrt(sum / static_cast<double>(3 * n));
  return {.torque_rms_Nm = rms_Nm, .index = rms_Nm / peak_Nm};
}

RwaRunMetrics compute_rwa_metrics(std::span<const RwaTelemetry> records, double band_deg,
                                  double tail_s) {
  RwaRunMetrics m;
  m.band_deg = band_deg;
  m.tail_s = tail_s;
  m.records = records.size();
  if (records.empty()) {
    m.max_abs_euler_tail_deg = kNaN;
    m.rms_euler_tail_deg = kNaN;
    m.rms_euler_tail_per_axis_deg = {kNaN, kNaN, kNaN};
    m.final_euler_deg = {kNaN, kNaN, kNaN};
    m.final_rho = kNaN;
    m.max_rho = kNaN;
    return m;
  }
  const RwaTelemetry& last = records.back();
  m.t_first_s = records.front().t_s;
  m.t_last_s = last.t_s;
  m.settling_time_s = attitude_settling_time_s(records, band_deg);
  m.max_abs_euler_tail_deg = max_abs_euler_deg_tail(records, tail_s);
  m.rms_euler_tail_deg = rms_euler_deg_tail(records, tail_s);
  m.rms_euler_tail_per_axis_deg = rms_euler_deg_tail_per_axis(records, tail_s);
  m.final_euler_deg = last.euler321_deg;
  m.final_rho = last.rho;
  m.max_rho = -std::numeric_limits<double>::infinity();
  std::uint32_t faults_seen = 0;
  for (const auto& r : records) {
    m.max_rho = std::max(m.max_rho, r.rho);
    m.max_wake_latency_us = std::max(m.max_wake_latency_us, r.wake_latency_us);
    m.max_exec_time_us = std::max(m.max_exec_time_us, r.exec_time_us);
    m.wheel_count = std::max(m.wheel_count, wheels_of(r));
    faults_seen |= r.fault_flags;
  }
  m.max_abs_wheel_speed_rad_s = max_abs_wheel_speed_rad_s(records);
  m.max_abs_wheel_speed_per_wheel_rad_s = max_abs_wheel_speed_per_wheel_rad_s(records);
  m.max_abs_voltage_V = max_abs_voltage_V(records);
  m.max_abs_reaction_torque_Nm = max_abs_reaction_torque_Nm(records);
  m.max_abs_body_torque_Nm = max_abs_body_torque_Nm(records);
  m.chatter = slew_chatter(records, m.settling_time_s);
  m.time_at_voltage_limit_s = time_at_voltage_limit_s(records);
  m.time_at_speed_limit_s = time_with_status_s(records, rwa_status::kSpeedLimited);
  m.time_report_stale_s = time_with_status_s(records, rwa_status::kReportStale);
  m.time_uncontrollable_s = time_with_status_s(records, rwa_status::kUncontrollable);
  m.safe_stop_at_s = first_time_where(
      records, [](const RwaTelemetry& r) { return (r.status_flags & rwa_status::kSafeStop) != 0; });
  for (int i = 0; i < 32 && (faults_seen >> static_cast<unsigned>(i)) != 0; ++i) {
    m.fault_onsets_s.push_back(fault_onset_s(records, i));
  }
  m.overruns = last.overruns;
  m.link_rx_frames = last.link_rx_frames;
  return m;
}

void to_json(nlohmann::json& j, const RwaRunMetrics& m) {
  nlohmann::json onsets = nlohmann::json::array();
  for (const auto& onset : m.fault_onsets_s) {
    onsets.push_back(number_or_null(onset));
  }
  const auto wheels = static_cast<std::size_t>(std::clamp(m.wheel_count, 0, kMaxTelemetryWheels));
  j = nlohmann::json{
      {"records", m.records},
      {"t_first_s", m.t_first_s},
      {"t_last_s", m.t_last_s},
      {"band_deg", m.band_deg},
      {"tail_s", m.tail_s},
      {"settling_time_s", number_or_null(m.settling_time_s)},
      {"max_abs_euler_tail_deg", number_or_null(m.max_abs_euler_tail_deg)},
      {"rms_euler_tail_deg", number_or_null(m.rms_euler_tail_deg)},
      {"rms_euler_tail_per_axis_deg", numbers_or_null(m.rms_euler_tail_per_axis_deg)},
      {"final_euler_deg", numbers_or_null(m.final_euler_deg)},
      {"final_rho", number_or_null(m.final_rho)},
      {"max_rho", number_or_null(m.max_rho)},
      {"max_abs_wheel_speed_rad_s", m.max_abs_wheel_speed_rad_s},
      {"max_abs_wheel_speed_per_wheel_rad_s",
       numbers_or_null(m.max_abs_wheel_speed_per_wheel_rad_s, wheels)},
      {"max_abs_voltage_V", m.max_abs_voltage_V},
      {"max_abs_reaction_torque_Nm", m.max_abs_reaction_torque_Nm},
      {"max_abs_body_torque_Nm", m.max_abs_body_torque_Nm},
      {"chatter_index", number_or_null(m.chatter.index)},
      {"chatter_torque_rms_Nm", number_or_null(m.chatter.torque_rms_Nm)},
      {"time_at_voltage_limit_s", m.time_at_voltage_limit_s},
      {"time_at_speed_limit_s", m.time_at_speed_limit_s},
      {"time_report_stale_s", m.time_report_stale_s},
      {"time_uncontrollable_s", m.time_uncontrollable_s},
      {"safe_stop_at_s", number_or_null(m.safe_stop_at_s)},
      {"fault_onsets_s", onsets},
      {"max_wake_latency_us", m.max_wake_latency_us},
      {"max_exec_time_us", m.max_exec_time_us},
      {"overruns", m.overruns},
      {"link_rx_frames", m.link_rx_frames},
      {"wheel_count", m.wheel_count},
  };
}

}  // namespace hilstation::daemon
