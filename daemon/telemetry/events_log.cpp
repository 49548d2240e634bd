#include "daemon/telemetry/events_log.hpp"

#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <stdexcept>
#include <string>
#include <utility>

namespace hilstation::daemon {
namespace {

// "2025-05-01T12:34:56.789Z" for the current wall-clock time (UTC).
std::string wall_clock_iso8601() {
  const auto now = std::chrono::system_clock::now();
  const auto ms =
      std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count();
  const std::time_t secs = static_cast<std::time_t>(ms / 1000);
  std::tm utc{};
  gmtime_r(&secs, &utc);
  char buf[40];
  const std::size_t n = std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &utc);
  std::snprintf(buf + n, sizeof buf - n, ".%03dZ", static_cast<int>(ms % 1000));
  return buf;
}

void append_one_line(std::string& out, std::string_view text) {
  for (const char c : text) {
    out.push_back(c == '\n' || c == '\r' ? ' ' : c);
  }
}

}  // namespace

std::string_view to_string(EventLevel level) noexcept {
  switch (level) {
    case EventLevel::Info:
      return "INFO";
    case EventLevel::Warn:
      return "WARN";
    case EventLevel::Error:
      return "ERROR";
  }
  return "?";
}

EventsLog::EventsLog(const std::filesystem::path& file, const timing::Clock& session_clock)
    : path_(file),
      clock_(session_clock),
      start_ns_(session_clock.now().time_since_epoch().count()) {
  file_ = std::fopen(file.c_str(), "w");
  if (file_ == nullptr) {
    throw std::runtime_error("cannot open events log '" + file.string() +
                             "': " + std::strerror(errno));
  }
}

EventsLog::~EventsLog() {
  if (file_ != nullptr) {
    std::fclose(file_);
  }
}

void EventsLog::set_session_start(timing::TimePoint start) noexcept {
  start_ns_.store(start.time_since_epoch().count(), std::memory_order_relaxed);
}

void EventsLog::write(EventLevel level, std::string_view category, std::string_view message) {
  const auto elapsed_ns =
      clock_.now().time_since_epoch().count() - start_ns_.load(std::memory_order_relaxed);
  write_at(static_cast<double>(elapsed_ns) * 1e-9, level, category, message);
}

void EventsLog::write_at(double session_time_s, EventLevel level, std::string_view category,
                         std::string_view message) {
  std::string line = wall_clock_iso8601();
  char t_buf[48];
  std::snprintf(t_buf, sizeof t_buf, " t=%.6f ", session_time_s);
  line += t_buf;
  const std::size_t from_level = line.size();
  line += to_string(level);
  line += ' ';
  append_one_line(line, category);
  line += ": ";
  append_one_line(line, message);
  line += '\n';

  const std::lock_guard lock(mutex_);
  std::fwrite(line.data(), 1, line.size(), file_);
  std::fflush(file_);
  ++lines_;
  if (listener_) {
    listener_(session_time_s, std::string_view(line).substr(from_level, line.size() - from_level - 1));
  }
}

void EventsLog::set_listener(std::function<void(double, std::string_view)> listener) {
  const std::lock_guard lock(mutex_);
  listener_ = std::move(listener);
}

std::uint64_t EventsLog::lines_written() const {
  const std::lock_guard lock(mutex_);
  return lines_;
}

}  // namespace hilstation::daemon
