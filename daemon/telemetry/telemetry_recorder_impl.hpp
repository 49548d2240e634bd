#pragma once
// The member definitions of TelemetryRecorder (daemon/telemetry/telemetry_recorder.hpp). The
// recorder knows no row layout: each session's telemetry .cpp includes this file and instantiates
// the recorder for its own Layout once (`template class TelemetryRecorder<RwaTelemetryLayout>;`),
// and its header declares that instantiation extern.

#include "daemon/telemetry/telemetry_recorder.hpp"

#include <unistd.h>

#include <algorithm>
#include <cassert>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include <pthread.h>

namespace hilstation::daemon {
namespace recorder_detail {

// Flush and fsync pacing is wall time on purpose: it bounds what a crash loses, whatever clock
// the session runs on.
using SteadyTime = std::chrono::steady_clock;

template <class Layout>
inline const StatusName* status_name(std::uint32_t bit) {
  for (const auto& s : Layout::status_names()) {
    if (s.bit == bit) {
      return &s;
    }
  }
  return nullptr;
}

inline std::string fmt_s(double t_s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f s", t_s);
  return buf;
}

}  // namespace recorder_detail

template <class Layout>
TelemetryRecorder<Layout>::TelemetryRecorder(RecorderOptions options)
    : options_(std::move(options)),
      channel_count_(std::clamp(options_.channel_count, 1, Layout::kMaxChannels)),
      // Synchronous: an item never waits in a queue, one slot is all it passes through.
      queue_(options_.synchronous ? 1 : std::max<std::size_t>(options_.queue_capacity, 1)),
      events_queue_(options_.synchronous ? 1
                                         : std::max<std::size_t>(options_.event_queue_capacity, 1)) {
  assert(options_.channel_count >= 1 && options_.channel_count <= Layout::kMaxChannels);
  fault_labels_ = options_.fault_labels;
  if (options_.keep_records && options_.expected_records > 0) {
    kept_.reserve(std::min(options_.expected_records, std::max<std::size_t>(options_.max_kept_records, 2)));
  }
  if (options_.csv_path.empty()) {
    return;
  }
  file_ = std::fopen(options_.csv_path.c_str(), "w");
  if (file_ == nullptr) {
    throw std::runtime_error("cannot open telemetry file '" + options_.csv_path.string() +
                             "': " + std::strerror(errno));
  }
  buffer_ = Layout::csv_header(channel_count_);
  buffer_.reserve(1 << 16);
  write_buffer();
  flush(true);
}

template <class Layout>
TelemetryRecorder<Layout>::~TelemetryRecorder() { stop(); }

template <class Layout>
void TelemetryRecorder<Layout>::start() {
  assert(!thread_.joinable() && !stopped_);
  if (options_.synchronous) {
    return;
  }
  thread_ = std::thread([this] { run(); });
  pthread_setname_np(thread_.native_handle(), "hil-recorder");
}

template <class Layout>
void TelemetryRecorder<Layout>::stop() {
  if (stopped_) {
    return;
  }
  stopped_ = true;
  {
    const std::lock_guard lock(wake_mutex_);
    stop_requested_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) {
    thread_.join();
  } else {
    drain(true);  // never started: still record what was pushed
  }
  if (have_last_ && !last_kept_ && options_.keep_records) {
    kept_.push_back(last_record_);
    kept_count_.store(kept_.size(), std::memory_order_relaxed);
  }
  write_stop_summary();
  write_buffer();
  flush(true);
  if (file_ != nullptr) {
    std::fclose(file_);
    file_ = nullptr;
  }
}

template <class Layout>
void TelemetryRecorder<Layout>::run() {
  last_flush_ = last_fsync_ = recorder_detail::SteadyTime::now();
  std::unique_lock lock(wake_mutex_);
  while (!stop_requested_) {
    lock.unlock();
    drain(false);
    lock.lock();
    wake_.wait_for(lock, options_.poll_interval, [this] { return stop_requested_; });
  }
  lock.unlock();
  drain(true);  // everything pushed before stop()
}

template <class Layout>
void TelemetryRecorder<Layout>::drain(bool final_pass) {
  // Events first: most were posted before the records that follow them in the queue.
  RecorderEvent event;
  while (events_queue_.try_pop(event)) {
    log_event(event);
  }
  Record record;
  while (queue_.try_pop(record)) {
    handle_record(record);
    if (buffer_.size() >= (1u << 16)) {
      write_buffer();
    }
  }
  write_buffer();

  if (options_.events != nullptr) {
    const auto now = recorder_detail::SteadyTime::now();
    const std::uint64_t drops = queue_.dropped();
    if (drops > logged_drops_ && (now - last_drop_log_ >= std::chrono::seconds{1} || final_pass)) {
      options_.events->write_at(have_last_ ? last_record_.t_s : 0.0, EventLevel::Warn, "recorder",
                                "telemetry queue full: " + std::to_string(drops - logged_drops_) +
                                    " records dropped (" + std::to_string(drops) + " in total)");
      logged_drops_ = drops;
      last_drop_log_ = now;
    }
    const std::uint64_t event_drops = events_queue_.dropped();
    if (event_drops > logged_event_drops_) {
      options_.events->write_at(
          have_last_ ? last_record_.t_s : 0.0, EventLevel::Warn, "recorder",
          "event queue full: " + std::to_string(event_drops - logged_event_drops_) +
              " events dropped");
      logged_event_drops_ = event_drops;
    }
  }

  const auto now = recorder_detail::SteadyTime::now();
  if (now - last_flush_ >= options_.flush_interval) {
    flush(now - last_fsync_ >= options_.fsync_interval);
  }
}

template <class Layout>
void TelemetryRecorder<Layout>::handle_queued_record() noexcept {
  Record record;
  if (!queue_.try_pop(record)) {
    return;
  }
  handle_record(record);
  if (buffer_.size() >= (1u << 16)) {
    write_buffer();
  }
}

template <class Layout>
void TelemetryRecorder<Layout>::handle_queued_event() noexcept {
  RecorderEvent event;
  if (events_queue_.try_pop(event)) {
    log_event(event);
  }
}

template <class Layout>
void TelemetryRecorder<Layout>::handle_record(const Record& record) {
  if (file_ != nullptr) {
    Layout::append_csv_row(buffer_, record, channel_count_);
    ++pending_rows_;
  }
  log_flag_changes(record);
  keep(record);
  if (observer_) observer_(record);
  last_record_ = record;
  have_last_ = true;
  ++seen_;
}

template <class Layout>
void TelemetryRecorder<Layout>::keep(const Record& record) {
  if (!options_.keep_records) {
    return;
  }
  const std::uint64_t stride = kept_stride_.load(std::memory_order_relaxed);
  last_kept_ = seen_ % stride == 0;
  if (!last_kept_) {
    return;
  }
  std::lock_guard lock(kept_mutex_);
  if (kept_.size() >= std::max<std::size_t>(options_.max_kept_records, 2)) {
    // Thin to every other kept record: kept_[j] is record j * stride, keep even j.
    std::size_t w = 0;
    for (std::size_t j = 0; j < kept_.size(); j += 2) {
      kept_[w++] = kept_[j];
    }
    kept_.resize(w);
    kept_stride_.store(stride * 2, std::memory_order_relaxed);
    last_kept_ = seen_ % (stride * 2) == 0;
    if (!last_kept_) {
      kept_count_.store(kept_.size(), std::memory_order_relaxed);
      return;
    }
  }
  kept_.push_back(record);
  kept_count_.store(kept_.size(), std::memory_order_relaxed);
}

template <class Layout>
void TelemetryRecorder<Layout>::log_flag_changes(const Record& record) {
  const std::uint32_t fault_changed = record.fault_flags ^ prev_fault_flags_;
  const std::uint32_t status_changed = record.status_flags ^ prev_status_flags_;
  prev_fault_flags_ = record.fault_flags;
  prev_status_flags_ = record.status_flags;
  if ((fault_changed | status_changed) == 0) {
    return;
  }
  EventsLog* const log = options_.events;
  for (unsigned i = 0; i < 32; ++i) {
    const std::uint32_t bit = 1u << i;
    if ((fault_changed & bit) != 0 && log != nullptr) {
      std::string label = "fault " + std::to_string(i);
      {
        std::lock_guard lock(labels_mutex_);
        if (i < fault_labels_.size() && !fault_labels_[i].empty()) {
          label += " (" + fault_labels_[i] + ")";
        }
      }
      const bool on = (record.fault_flags & bit) != 0;
      log->write_at(record.t_s, on ? EventLevel::Warn : EventLevel::Info, "fault",
                    label + (on ? " activated" : " cleared"));
    }
    if ((status_changed & bit) == 0) {
      continue;
    }
    const bool on = (record.status_flags & bit) != 0;
    if ((Layout::kEpisodicStatus & bit) != 0) {
      Episodes& e = episodes_[i];
      if (on) {
        if (e.count == 0) {
          e.first_s = record.t_s;
          if (log != nullptr) {
            const StatusName* name = recorder_detail::status_name<Layout>(bit);
            log->write_at(record.t_s, name->level, "status",
                          std::string(name->name) +
                              ": first occurrence (episodes are summarised at the end)");
          }
        }
        ++e.count;
        e.started_s = record.t_s;
      } else {
        e.total_s += record.t_s - e.started_s;
      }
      continue;
    }
    if (log != nullptr) {
      const StatusName* name = recorder_detail::status_name<Layout>(bit);
      const std::string what = name != nullptr ? name->name : "status bit " + std::to_string(i);
      log->write_at(record.t_s, on && name != nullptr ? name->level : EventLevel::Info, "status",
                    what + (on ? " began" : " ended"));
    }
  }
}

template <class Layout>
void TelemetryRecorder<Layout>::write_stop_summary() {
  EventsLog* const log = options_.events;
  if (log == nullptr) {
    return;
  }
  const double t_end = have_last_ ? last_record_.t_s : 0.0;
  for (unsigned i = 0; i < 32; ++i) {
    Episodes e = episodes_[i];
    if (e.count == 0) {
      continue;
    }
    if ((prev_status_flags_ & (1u << i)) != 0) {
      e.total_s += t_end - e.started_s;  // still on at the end
    }
    const StatusName* name = recorder_detail::status_name<Layout>(1u << i);
    log->write_at(t_end, EventLevel::Info, "status",
                  std::string(name != nullptr ? name->name : "status bit") + ": " +
                      std::to_string(e.count) + " episodes, first at " + recorder_detail::fmt_s(e.first_s) + ", " +
                      recorder_detail::fmt_s(e.total_s) + " in total");
  }
  const RecorderStats s = stats();
  const std::string written =
      options_.csv_path.empty()
          ? std::to_string(s.pushed) + " records kept, no telemetry.csv (output.telemetry = false)"
          : std::to_string(s.written) + " records written to " + options_.csv_path.filename().string();
  log->write_at(t_end, s.dropped > 0 ? EventLevel::Warn : EventLevel::Info, "recorder",
                written + ", " + std::to_string(s.dropped) + " dropped, " +
                    std::to_string(s.write_errors) + " write errors");
}

template <class Layout>
void TelemetryRecorder<Layout>::log_event(const RecorderEvent& event) {
  if (options_.events == nullptr) {
    return;
  }
  std::string message = event.text != nullptr ? event.text : "";
  if (std::isfinite(event.value)) {
    char buf[40];
    std::snprintf(buf, sizeof buf, " (%.9g)", event.value);
    message += buf;
  }
  options_.events->write_at(event.t_s, event.level, "session", message);
}

template <class Layout>
void TelemetryRecorder<Layout>::write_buffer() {
  if (buffer_.empty() || file_ == nullptr) {
    return;
  }
  const std::uint64_t rows = pending_rows_;
  pending_rows_ = 0;
  const std::size_t n = std::fwrite(buffer_.data(), 1, buffer_.size(), file_);
  if (n != buffer_.size()) {
    write_errors_.fetch_add(1, std::memory_order_relaxed);
    if (!logged_write_error_ && options_.events != nullptr) {
      logged_write_error_ = true;
      options_.events->write_at(
          have_last_ ? last_record_.t_s : 0.0, EventLevel::Error, "recorder",
          "write to " + options_.csv_path.string() + " failed: " + std::strerror(errno));
    }
  } else {
    written_.fetch_add(rows, std::memory_order_relaxed);
  }
  buffer_.clear();
}

template <class Layout>
void TelemetryRecorder<Layout>::flush(bool force_fsync) {
  if (file_ == nullptr) {
    return;
  }
  std::fflush(file_);
  flushes_.fetch_add(1, std::memory_order_relaxed);
  const auto now = recorder_detail::SteadyTime::now();
  last_flush_ = now;
  if (force_fsync) {
    ::fsync(::fileno(file_));
    fsyncs_.fetch_add(1, std::memory_order_relaxed);
    last_fsync_ = now;
  }
}

template <class Layout>
RecorderStats TelemetryRecorder<Layout>::stats() const {
  return RecorderStats{
      .pushed = queue_.pushed(),
      .dropped = queue_.dropped(),
      .written = written_.load(std::memory_order_relaxed),
      .kept = kept_count_.load(std::memory_order_relaxed),
      .kept_stride = kept_stride_.load(std::memory_order_relaxed),
      .events_dropped = events_queue_.dropped(),
      .flushes = flushes_.load(std::memory_order_relaxed),
      .fsyncs = fsyncs_.load(std::memory_order_relaxed),
      .write_errors = write_errors_.load(std::memory_order_relaxed),
  };
}

template <class Layout>
auto TelemetryRecorder<Layout>::records() const -> const std::vector<Record>& {
  assert(stopped_);
  return kept_;
}

template <class Layout>
void TelemetryRecorder<Layout>::set_fault_label(std::size_t index, std::string label) {
  std::lock_guard lock(labels_mutex_);
  if (fault_labels_.size() <= index) fault_labels_.resize(index + 1);
  fault_labels_[index] = std::move(label);
}

template <class Layout>
auto TelemetryRecorder<Layout>::take_records() -> std::vector<Record> {
  assert(stopped_);
  std::lock_guard lock(kept_mutex_);
  kept_count_.store(0, std::memory_order_relaxed);
  return std::move(kept_);
}

}  // namespace hilstation::daemon
