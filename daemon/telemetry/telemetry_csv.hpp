#pragma once
// What a telemetry record type tells TelemetryRecorder (daemon/telemetry/telemetry_recorder.hpp) about
// itself, and the number formatting every telemetry.csv shares: doubles in the shortest form
// that reads back to the same value.

#include <array>
#include <charconv>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <string>

#include "daemon/telemetry/events_log.hpp"

namespace hilstation::daemon {

// A status_flags bit as events.log names it.
struct StatusName {
  std::uint32_t bit;
  const char* name;
  EventLevel level;
};

inline void append_csv_double(std::string& out, double v) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  if (ec == std::errc{}) {
    out.append(buf, end);
  } else {
    out += "nan";
  }
}

template <class Int>
void append_csv_int(std::string& out, Int v) {
  char buf[24];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, ec == std::errc{} ? end : buf);
}

// ",v0,v1,..." for the first `count` values.
template <std::size_t N>
void append_csv_doubles(std::string& out, const std::array<double, N>& values, std::size_t count = N) {
  for (std::size_t i = 0; i < count; ++i) {
    out += ',';
    append_csv_double(out, values[i]);
  }
}

inline void append_csv_doubles(std::string& out, std::initializer_list<double> values) {
  for (const double v : values) {
    out += ',';
    append_csv_double(out, v);
  }
}

// ",n0,n1,..." for counters and flag words.
inline void append_csv_ints(std::string& out, std::initializer_list<std::uint64_t> values) {
  for (const std::uint64_t v : values) {
    out += ',';
    append_csv_int(out, v);
  }
}

}  // namespace hilstation::daemon
