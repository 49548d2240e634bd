#pragma once
// The recorder (logger) thread of a session (design.md §3): drains the control thread's
// telemetry records from a preallocated SPSC queue into DIR/telemetry.csv, keeps them in memory
// for the summary and the plots, and turns changes of the fault and status flags into
// DIR/events.log lines.
//
// Control thread side (hot path): try_push() and post_event() only. Both are lock-free, never
// block, never allocate; when a queue is full the item is dropped and counted (the control loop
// must not wait for the disk). Exactly one thread may call them (the SPSC producer).
//
// Recorder thread: wakes every poll_interval (a timed wait on a condition variable that stop()
// signals; it never spins and the producer never signals it), drains both queues, formats CSV rows,
// fwrite()s them, fflush()es to the OS at least every flush_interval and fsync()s every
// fsync_interval. A kill -9 of the daemon therefore loses at most poll_interval + flush_interval
// (default 20 + 100 ms) of telemetry plus what sits in the queue; the OS page cache survives the
// process. fsync bounds the loss on a power cut.
//
// Synchronous (RecorderOptions::synchronous, for `simulate`): no thread; the producer's calls
// handle each item at once, the CSV is written in 64 KiB blocks and flushed at stop().
//
// Memory: every record is kept (RWA: 288 bytes each, ~1 MB/s at 1 kHz) up to max_kept_records; past
// that the kept set is thinned to every 2nd, 4th, ... record (kept_stride() says which), the CSV
// still has every record, and the last record is always kept.
//
// The record type comes with a Layout, which lives with its session (RwaTelemetryLayout in
// daemon/session/rwa/rwa_telemetry.hpp, SafeTelemetryLayout in daemon/session/safe/): Layout::Record
// is a trivially copyable aggregate with t_s, fault_flags and status_flags; Layout says the CSV
// header and row for up to kMaxChannels channels, names the status bits, and says which of them
// toggle so often that they are summarised as episodes. The member definitions are in
// telemetry_recorder_impl.hpp, instantiated once per Layout by its session.
#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <limits>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "daemon/core/spsc_queue.hpp"
#include "daemon/telemetry/events_log.hpp"
#include "daemon/telemetry/telemetry_csv.hpp"

namespace hilstation::daemon {

// An event the control thread wants in events.log, without formatting on the hot path.
struct RecorderEvent {
  double t_s = 0.0;
  EventLevel level = EventLevel::Info;
  const char* text = "";  // must have static storage duration (a string literal)
  double value = std::numeric_limits<double>::quiet_NaN();  // appended as " (value)" if finite
};

struct RecorderOptions {
  // DIR/telemetry.csv (created or truncated); empty: no CSV, the records are still kept and
  // their flags still logged ([output] telemetry = false).
  std::filesystem::path csv_path;
  // Channels whose columns the Layout repeats in the CSV (RWA: wheels), 1 .. Layout::kMaxChannels.
  int channel_count = 1;
  std::size_t queue_capacity = 8192;  // records (~2.4 MB); > 8 s at 1 kHz of disk stall
  std::size_t event_queue_capacity = 256;
  std::chrono::milliseconds poll_interval{20};
  std::chrono::milliseconds flush_interval{100};  // fflush at least this often (<= 500 ms)
  std::chrono::milliseconds fsync_interval{1000};
  bool keep_records = true;
  std::size_t max_kept_records = 1'000'000;  // ~288 MB
  // Records the session will push, reserved up front (0: unknown, grown as they come).
  std::size_t expected_records = 0;
  // No thread: every record and event is handled inside try_push / post_event. For a session on
  // a manual clock (`simulate`): it pushes far faster than the thread polls (500 000 rows/s fill
  // the 8192-row queue within one 20 ms poll), and no row may be dropped; nothing there waits on
  // the wall clock, so handling them in line costs the loop no deadline.
  bool synchronous = false;
  // Names of the fault_flags bits (the --fault specs, in order), for events.log.
  std::vector<std::string> fault_labels;
  EventsLog* events = nullptr;  // optional; must outlive the recorder
};

struct RecorderStats {
  std::uint64_t pushed = 0;   // records accepted by try_push
  std::uint64_t dropped = 0;  // records refused because the queue was full
  std::uint64_t written = 0;  // CSV rows handed to the OS
  std::uint64_t kept = 0;     // records held in memory
  std::uint64_t kept_stride = 1;
  std::uint64_t events_dropped = 0;
  std::uint64_t flushes = 0;
  std::uint64_t fsyncs = 0;
  std::uint64_t write_errors = 0;

  friend bool operator==(const RecorderStats&, const RecorderStats&) = default;
};

template <class Layout>
class TelemetryRecorder {
 public:
  using Record = typename Layout::Record;

  // Opens the CSV and writes its header (flushed at once). Throws std::runtime_error naming the
  // file if it cannot be opened. Allocates both queues now. Call start() to run the thread.
  explicit TelemetryRecorder(RecorderOptions options);
  TelemetryRecorder(const TelemetryRecorder&) = delete;
  TelemetryRecorder& operator=(const TelemetryRecorder&) = delete;
  ~TelemetryRecorder();  // stop()s if still running

  void start();
  // Drains everything pushed so far, flushes, fsyncs, closes the file and joins. Idempotent.
  // Call it after the producer has stopped pushing.
  void stop();

  // Producer (control thread). Never blocks; false when the queue is full (counted as a drop).
  // Synchronous: the item goes through the queue (its counters stay the statistics) and is
  // handled at once.
  bool try_push(const Record& record) noexcept {
    if (!queue_.try_push(record)) return false;
    if (options_.synchronous) handle_queued_record();
    return true;
  }
  bool post_event(const RecorderEvent& event) noexcept {
    if (!events_queue_.try_push(event)) return false;
    if (options_.synchronous) handle_queued_event();
    return true;
  }

  // Any thread. Exact after stop().
  [[nodiscard]] RecorderStats stats() const;

  // Before start(): `observer` sees every record after it is kept (recorder thread; synchronous:
  // the producer's). The console's live samples come from here.
  void set_observer(std::function<void(const Record&)> observer) { observer_ = std::move(observer); }
  // Any thread, while the recorder runs: fn(kept records so far, in time order) under the lock
  // that keeping takes (fn must be quick: the recorder thread waits for it).
  template <class Fn>
  void visit_kept(Fn&& fn) const {
    std::lock_guard lock(kept_mutex_);
    fn(static_cast<const std::vector<Record>&>(kept_));
  }
  // Any thread: the name of fault_flags bit `index` in events.log (a fault added at run time).
  void set_fault_label(std::size_t index, std::string label);

  // After stop(): the kept records, in time order.
  [[nodiscard]] const std::vector<Record>& records() const;
  [[nodiscard]] std::vector<Record> take_records();

  [[nodiscard]] const RecorderOptions& options() const noexcept { return options_; }

  // The CSV layout, for tests and tools.
  [[nodiscard]] static std::string csv_header(int wheel_count) {
    return Layout::csv_header(wheel_count);
  }
  static void append_csv_row(std::string& out, const Record& record, int wheel_count) {
    Layout::append_csv_row(out, record, wheel_count);
  }

 private:
  void run();
  void drain(bool final_pass);
  void handle_queued_record() noexcept;
  void handle_queued_event() noexcept;
  void handle_record(const Record& record);
  void log_flag_changes(const Record& record);
  void log_event(const RecorderEvent& event);
  void write_buffer();
  void flush(bool force_fsync);
  void keep(const Record& record);
  void write_stop_summary();

  const RecorderOptions options_;
  const int channel_count_;
  SpscQueue<Record> queue_;
  SpscQueue<RecorderEvent> events_queue_;

  std::thread thread_;
  std::mutex wake_mutex_;
  std::condition_variable wake_;
  bool stop_requested_ = false;  // guarded by wake_mutex_
  bool stopped_ = false;         // set by stop() (caller thread)

  // Recorder thread state (also touched by the constructor and after join by stop()).
  std::FILE* file_ = nullptr;
  std::string buffer_;
  std::vector<Record> kept_;  // guarded by kept_mutex_ where another thread may read it
  mutable std::mutex kept_mutex_;
  std::function<void(const Record&)> observer_;
  std::vector<std::string> fault_labels_;  // guarded by labels_mutex_
  std::mutex labels_mutex_;
  Record last_record_{};
  bool have_last_ = false;
  bool last_kept_ = false;
  std::uint32_t prev_fault_flags_ = 0;
  std::uint32_t prev_status_flags_ = 0;
  std::uint64_t seen_ = 0;          // records taken from the queue
  std::uint64_t pending_rows_ = 0;  // rows in buffer_
  std::uint64_t logged_drops_ = 0;
  std::uint64_t logged_event_drops_ = 0;
  bool logged_write_error_ = false;
  std::chrono::steady_clock::time_point last_flush_{};
  std::chrono::steady_clock::time_point last_fsync_{};
  std::chrono::steady_clock::time_point last_drop_log_{};
  // Episodes of the frequently toggling status bits (stale, voltage / speed limited).
  struct Episodes {
    std::uint64_t count = 0;
    double total_s = 0.0;
    double first_s = 0.0;
    double started_s = 0.0;
  };
  std::array<Episodes, 32> episodes_{};

  std::atomic<std::uint64_t> written_{0};
  std::atomic<std::uint64_t> kept_count_{0};
  std::atomic<std::uint64_t> kept_stride_{1};
  std::atomic<std::uint64_t> flushes_{0};
  std::atomic<std::uint64_t> fsyncs_{0};
  std::atomic<std::uint64_t> write_errors_{0};
};

}  // namespace hilstation::daemon
