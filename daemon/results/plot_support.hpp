#pragma once
// What every session's figure set does the same way on top of daemon/results/plot.hpp: columns of a
// record span as series, fault onsets and points as markers, and one result for all the files
// written.

#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "daemon/results/plot.hpp"

namespace hilstation::daemon {

struct PlotsResult {
  std::vector<std::filesystem::path> written;
  std::vector<std::string> errors;  // one per figure that could not be written
  [[nodiscard]] bool ok() const noexcept { return errors.empty(); }
};

template <class Record, class Get>
std::vector<double> column(std::span<const Record> records, Get get) {
  std::vector<double> v;
  v.reserve(records.size());
  for (const auto& r : records) v.push_back(get(r));
  return v;
}

template <class Record>
std::vector<double> times(std::span<const Record> records) {
  return column(records, [](const Record& r) { return r.t_s; });
}

// Rising edges of any fault bit (Record::fault_flags).
template <class Record>
std::vector<double> fault_onsets(std::span<const Record> records) {
  std::vector<double> onsets;
  std::uint32_t prev = 0;
  for (const auto& r : records) {
    if ((r.fault_flags & ~prev) != 0) onsets.push_back(r.t_s);
    prev = r.fault_flags;
  }
  return onsets;
}

inline Series make_series(std::string label, const std::vector<double>& x, std::vector<double> y) {
  Series s;
  s.label = std::move(label);
  s.x = x;
  s.y = std::move(y);
  return s;
}

// A time-series subplot; vlines are fault onsets.
inline Subplot make_subplot(std::string title, std::string y_label, std::vector<Series> series,
                     std::vector<double> vlines, std::vector<double> hlines = {}) {
  Subplot sp;
  sp.vlines_label = "fault onset";
  sp.title = std::move(title);
  sp.y_label = std::move(y_label);
  sp.series = std::move(series);
  sp.vlines = std::move(vlines);
  sp.hlines = std::move(hlines);
  return sp;
}

// A short cross at a point (start, target on an x-y plot), as a series of its own.
inline Series cross_marker(std::string label, const std::array<double, 2>& at, double size) {
  Series s;
  s.label = std::move(label);
  s.x = {at[0] - size, at[0] + size, NAN, at[0], at[0]};
  s.y = {at[1], at[1], NAN, at[1] - size, at[1] + size};
  return s;
}

inline void write_one(PlotsResult& result, const std::filesystem::path& file, const Figure& figure) {
  std::string error;
  if (write_figure_png(file, figure, &error)) {
    result.written.push_back(file);
  } else {
    result.errors.push_back(error);
  }
}

}  // namespace hilstation::daemon
