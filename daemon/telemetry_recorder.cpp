#include "daemon/telemetry_recorder.hpp"

#include <unistd.h>

#include <algorithm>
#include <cassert>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string_view>

#include <pthread.h>

namespace hilstation::daemon {
namespace {

using SteadyTime = std::chrono::steady_clock;

void append_double(std::string& out, double v) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  if (ec == std::errc{}) {
    out.append(buf, end);
  } else {
    out += "nan";
  }
}

template <class Int>
void append_int(std::string& out, Int v) {
  char buf[24];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, ec == std::errc{} ? end : buf);
}

template <std::size_t N>
void append_doubles(std::string& out, const std::array<double, N>& values, std::size_t count) {
  for (std::size_t i = 0; i < count; ++i) {
    out += ',';
    append_double(out, values[i]);
  }
}

// Status bits that may toggle every cycle: summarised as episodes instead of one line per change.
constexpr std::uint32_t kEpisodicStatus =
    rwa_status::kReportStale | rwa_status::kVoltageLimited | rwa_status::kSpeedLimited;

struct StatusName {
  std::uint32_t bit;
  const char* name;
  EventLevel level;
};
constexpr std::array<StatusName, 6> kStatusNames{{
    {rwa_status::kReportStale, "stale wheel report", EventLevel::Warn},
    {rwa_status::kWatchdogActive, "board watchdog zeroed the wheels", EventLevel::Warn},
    {rwa_status::kVoltageLimited, "voltage limit", EventLevel::Info},
    {rwa_status::kSpeedLimited, "wheel speed limit", EventLevel::Warn},
    {rwa_status::kUncontrollable, "healthy wheels span fewer than 3 axes", EventLevel::Error},
    {rwa_status::kSafeStop, "safe stop", EventLevel::Warn},
}};

const StatusName* status_name(std::uint32_t bit) {
  for (const auto& s : kStatusNames) {
    if (s.bit == bit) {
      return &s;
    }
  }
  return nullptr;
}

std::string fmt_s(double t_s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f s", t_s);
  return buf;
}

}  // namespace

std::string RwaTelemetryRecorder::csv_header(int wheel_count) {
  std::string h = "t_s,q1,q2,q3,q4,euler_x_deg,euler_y_deg,euler_z_deg";
  for (const char* axis : {"x", "y", "z"}) {
    h += std::string(",omega_e_") + axis + "_rad_s";
  }
  for (const char* axis : {"x", "y", "z"}) {
    h += std::string(",sigma_") + axis + "_rad_s";
  }
  h += ",rho";
  for (const char* axis : {"x", "y", "z"}) {
    h += std::string(",torque_B_") + axis + "_Nm";
  }
  const auto per_wheel = [&](const char* prefix, const char* unit) {
    for (int i = 1; i <= wheel_count; ++i) {
      h += std::string(",") + prefix + "_" + std::to_string(i) + "_" + unit;
    }
  };
  per_wheel("voltage_cmd", "V");
  per_wheel("wheel_speed", "rad_s");
  per_wheel("reaction_torque", "Nm");
  h += ",fault_flags,status_flags,wake_latency_us,exec_time_us,overruns,link_rx_frames\n";
  return h;
}

void RwaTelemetryRecorder::append_csv_row(std::string& out, const RwaTelemetry& r,
                                          int wheel_count) {
  const auto wheels = static_cast<std::size_t>(wheel_count);
  append_double(out, r.t_s);
  append_doubles(out, r.q_BL, 4);
  append_doubles(out, r.euler321_deg, 3);
  append_doubles(out, r.omega_e_B_rad_s, 3);
  append_doubles(out, r.sigma_B_rad_s, 3);
  out += ',';
  append_double(out, r.rho);
  append_doubles(out, r.torque_B_Nm, 3);
  append_doubles(out, r.voltage_cmd_V, wheels);
  append_doubles(out, r.wheel_speed_rad_s, wheels);
  append_doubles(out, r.reaction_torque_Nm, wheels);
  out += ',';
  append_int(out, r.fault_flags);
  out += ',';
  append_int(out, r.status_flags);
  out += ',';
  append_double(out, r.wake_latency_us);
  out += ',';
  append_double(out, r.exec_time_us);
  out += ',';
  append_int(out, r.overruns);
  out += ',';
  append_int(out, r.link_rx_frames);
  out += '\n';
}

RwaTelemetryRecorder::RwaTelemetryRecorder(RecorderOptions options)
    : options_(std::move(options)),
      wheel_count_(std::clamp(options_.wheel_count, 1, kMaxTelemetryWheels)),
      queue_(std::max<std::size_t>(options_.queue_capacity, 1)),
      events_queue_(std::max<std::size_t>(options_.event_queue_capacity, 1)) {
  assert(options_.wheel_count >= 1 && options_.wheel_count <= kMaxTelemetryWheels);
  file_ = std::fopen(options_.csv_path.c_str(), "w");
  if (file_ == nullptr) {
    throw std::runtime_error("cannot open telemetry file '" + options_.csv_path.string() +
                             "': " + std::strerror(errno));
  }
  buffer_ = csv_header(wheel_count_);
  buffer_.reserve(1 << 16);
  write_buffer();
  flush(true);
}

RwaTelemetryRecorder::~RwaTelemetryRecorder() { stop(); }

void RwaTelemetryRecorder::start() {
  assert(!thread_.joinable() && !stopped_);
  thread_ = std::thread([this] { run(); });
  pthread_setname_np(thread_.native_handle(), "hil-recorder");
}

void RwaTelemetryRecorder::stop() {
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
  std::fclose(file_);
  file_ = nullptr;
}

void RwaTelemetryRecorder::run() {
  last_flush_ = last_fsync_ = SteadyTime::now();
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

void RwaTelemetryRecorder::drain(bool final_pass) {
  // Events first: most were posted before the records that follow them in the queue.
  RecorderEvent event;
  while (events_queue_.try_pop(event)) {
    log_event(event);
  }
  RwaTelemetry record;
  while (queue_.try_pop(record)) {
    handle_record(record);
    if (buffer_.size() >= (1u << 16)) {
      write_buffer();
    }
  }
  write_buffer();

  if (options_.events != nullptr) {
    const auto now = SteadyTime::now();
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

  const auto now = SteadyTime::now();
  if (now - last_flush_ >= options_.flush_interval) {
    flush(now - last_fsync_ >= options_.fsync_interval);
  }
}

void RwaTelemetryRecorder::handle_record(const RwaTelemetry& record) {
  append_csv_row(buffer_, record, wheel_count_);
  ++pending_rows_;
  log_flag_changes(record);
  keep(record);
  last_record_ = record;
  have_last_ = true;
  ++seen_;
}

void RwaTelemetryRecorder::keep(const RwaTelemetry& record) {
  if (!options_.keep_records) {
    return;
  }
  const std::uint64_t stride = kept_stride_.load(std::memory_order_relaxed);
  last_kept_ = seen_ % stride == 0;
  if (!last_kept_) {
    return;
  }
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

void RwaTelemetryRecorder::log_flag_changes(const RwaTelemetry& record) {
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
      if (i < options_.fault_labels.size()) {
        label += " (" + options_.fault_labels[i] + ")";
      }
      const bool on = (record.fault_flags & bit) != 0;
      log->write_at(record.t_s, on ? EventLevel::Warn : EventLevel::Info, "fault",
                    label + (on ? " activated" : " cleared"));
    }
    if ((status_changed & bit) == 0) {
      continue;
    }
    const bool on = (record.status_flags & bit) != 0;
    if ((kEpisodicStatus & bit) != 0) {
      Episodes& e = episodes_[i];
      if (on) {
        if (e.count == 0) {
          e.first_s = record.t_s;
          if (log != nullptr) {
            const StatusName* name = status_name(bit);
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
      const StatusName* name = status_name(bit);
      const std::string what = name != nullptr ? name->name : "status bit " + std::to_string(i);
      log->write_at(record.t_s, on && name != nullptr ? name->level : EventLevel::Info, "status",
                    what + (on ? " began" : " ended"));
    }
  }
}

void RwaTelemetryRecorder::write_stop_summary() {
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
    const StatusName* name = status_name(1u << i);
    log->write_at(t_end, EventLevel::Info, "status",
                  std::string(name != nullptr ? name->name : "status bit") + ": " +
                      std::to_string(e.count) + " episodes, first at " + fmt_s(e.first_s) + ", " +
                      fmt_s(e.total_s) + " in total");
  }
  const RecorderStats s = stats();
  log->write_at(t_end, s.dropped > 0 ? EventLevel::Warn : EventLevel::Info, "recorder",
                std::to_string(s.written) + " records written to " +
                    options_.csv_path.filename().string() + ", " + std::to_string(s.dropped) +
                    " dropped, " + std::to_string(s.write_errors) + " write errors");
}

void RwaTelemetryRecorder::log_event(const RecorderEvent& event) {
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

void RwaTelemetryRecorder::write_buffer() {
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

void RwaTelemetryRecorder::flush(bool force_fsync) {
  if (file_ == nullptr) {
    return;
  }
  std::fflush(file_);
  flushes_.fetch_add(1, std::memory_order_relaxed);
  const auto now = SteadyTime::now();
  last_flush_ = now;
  if (force_fsync) {
    ::fsync(::fileno(file_));
    fsyncs_.fetch_add(1, std::memory_order_relaxed);
    last_fsync_ = now;
  }
}

RecorderStats RwaTelemetryRecorder::stats() const {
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

const std::vector<RwaTelemetry>& RwaTelemetryRecorder::records() const {
  assert(stopped_);
  return kept_;
}

std::vector<RwaTelemetry> RwaTelemetryRecorder::take_records() {
  assert(stopped_);
  kept_count_.store(0, std::memory_order_relaxed);
  return std::move(kept_);
}

}  // namespace hilstation::daemon
