#pragma once
// Time-series metrics every session's summary uses the same way, over records with a t_s field
// in time order (RwaTelemetry, SafeTelemetry).

#include <algorithm>
#include <optional>
#include <span>
#include <vector>

namespace hilstation::daemon {

// Earliest time after which in_band(record) holds until the end of the run: the time of the
// first record after the last one outside the band, or the first record's time if none is.
// nullopt for no records or if the last record is outside the band (the run never settled).
template <class Record, class InBand>
[[nodiscard]] std::optional<double> settling_time_s(std::span<const Record> records, InBand in_band) {
  if (records.empty() || !in_band(records.back())) return std::nullopt;
  std::size_t first_settled = records.size() - 1;
  while (first_settled > 0 && in_band(records[first_settled - 1])) --first_settled;
  return records[first_settled].t_s;
}

// Records whose time is within the last tail_s seconds of the run: t_s >= t_last - tail_s.
template <class Record>
[[nodiscard]] std::span<const Record> tail_window(std::span<const Record> records, double tail_s) {
  if (records.empty()) return records;
  const double t_from = records.back().t_s - tail_s;
  const auto it = std::partition_point(records.begin(), records.end(),
                                       [t_from](const Record& r) { return r.t_s < t_from; });
  return records.subspan(static_cast<std::size_t>(it - records.begin()));
}
template <class Record>
[[nodiscard]] std::span<const Record> tail_window(const std::vector<Record>& records, double tail_s) {
  return tail_window(std::span<const Record>(records), tail_s);
}

}  // namespace hilstation::daemon
