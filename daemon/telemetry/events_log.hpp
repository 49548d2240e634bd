#pragma once
// DIR/events.log: one timestamped line per session event (faults activating and clearing, safe
// stop, link state changes, realtime setup warnings, recorder drops).
//
// Line format (one event per line, fields separated by single spaces, message last):
//   2025-05-01T12:34:56.789Z t=12.345678 WARN realtime: SCHED_FIFO refused (EPERM), running anyway
// i.e. wall clock (UTC, ISO 8601, milliseconds), session time in seconds, level, category, message.
// Newlines inside a message are replaced by spaces so that every event stays one line.
//
// Thread-safe: every write takes a mutex, formats, writes and fflush()es the line, so a kill -9
// loses no event that write() returned from. That makes it unsuitable for the control thread's hot
// path (it formats, allocates and may block on the disk). The control thread never calls it:
//   * fault activation/clearing and status changes (safe stop, watchdog, stale reports, limits)
//     are derived by the RwaTelemetryRecorder thread from the fault_flags / status_flags of
//     consecutive telemetry records, stamped with the record's session time;
//   * anything else the control thread wants said goes through RwaTelemetryRecorder::post_event()
//     (a preallocated SPSC queue of RecorderEvent with a static-storage text; no formatting).
// The I/O thread (link state changes) and the main thread (realtime setup, startup, shutdown)
// call write() / write_at() directly.

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <mutex>
#include <string_view>

#include "timing/clock.hpp"

namespace hilstation::daemon {

enum class EventLevel { Info, Warn, Error };

[[nodiscard]] std::string_view to_string(EventLevel level) noexcept;  // "INFO", "WARN", "ERROR"

class EventsLog {
 public:
  // Creates (truncates) `file`. Session time is measured on `session_clock` from its now() at
  // construction until set_session_start() moves the origin (e.g. to the scheduler's start).
  // `session_clock` must outlive the log. Throws std::runtime_error naming the file and the OS
  // error if it cannot be opened (startup: an edge, exceptions are fine).
  EventsLog(const std::filesystem::path& file, const timing::Clock& session_clock);
  EventsLog(const EventsLog&) = delete;
  EventsLog& operator=(const EventsLog&) = delete;
  ~EventsLog();

  void set_session_start(timing::TimePoint start) noexcept;

  // Stamps the line with the session clock's now().
  void write(EventLevel level, std::string_view category, std::string_view message);
  // Stamps the line with a given session time (events derived from telemetry records).
  void write_at(double session_time_s, EventLevel level, std::string_view category,
                std::string_view message);

  // Every line also goes to `listener` (session time, the line from the level on, without the
  // wall clock), called under the log's lock in the writing thread. Set it before any other
  // thread writes.
  void set_listener(std::function<void(double session_time_s, std::string_view line)> listener);

  [[nodiscard]] std::uint64_t lines_written() const;
  [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }

 private:
  const std::filesystem::path path_;
  const timing::Clock& clock_;
  std::atomic<timing::Clock::rep> start_ns_;
  mutable std::mutex mutex_;
  std::FILE* file_ = nullptr;  // guarded by mutex_
  std::uint64_t lines_ = 0;    // guarded by mutex_
  std::function<void(double, std::string_view)> listener_;
};

}  // namespace hilstation::daemon
