#pragma once
// What the RWA and SAFE sessions share around their cycles: a board behind a port
// (daemon/session/board_port.hpp), a run directory with its logs, the clock of the mode (steady
// for HIL, manual for simulate), the telemetry recorder of the session's own row layout, the
// newest row for the progress line, the loop's numbers in every row, the safe stop and the run
// through the skeleton (daemon/session/session_runner.hpp) up to the summary.
//
// A session derives from BoardSession<Layout, Port>, supplies its phases, open() and the hooks
// below, and calls publish() at the end of each cycle's write phase.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <spdlog/logger.h>

#include "daemon/config/output_options.hpp"
#include "daemon/core/fault_spec.hpp"
#include "daemon/session/emulator_process.hpp"
#include "daemon/session/session_runner.hpp"
#include "daemon/session/session_support.hpp"
#include "daemon/telemetry/events_log.hpp"
#include "daemon/telemetry/telemetry_recorder.hpp"
#include "drivers/latest_value.hpp"
#include "drivers/link_config.hpp"
#include "drivers/link_stats.hpp"
#include "timing/clock.hpp"

namespace hilstation::daemon {

// The files and the mode a board session starts from.
struct BoardSessionSetup {
  std::string name;                  // the session file's stem
  std::filesystem::path out_dir;     // empty: runs/<name>-<UTC time>
  std::filesystem::path source;      // the session file, copied into the run directory
  std::string effective_config;      // TOML of the configuration as it runs (prepare_run_directory)
  SessionMode mode = SessionMode::Hil;
  std::chrono::nanoseconds period{0};  // the control period
  int channel_count = 1;               // the recorder's (RWA: wheels)
  std::uint64_t seed = 1;              // host faults' random draws (link:loss)
  OutputOptions output;                // telemetry.csv and the figures, or not
  double duration_s = 0.0;             // the session's length (simulate: the rows to reserve)
  // The events.log words of the safe stop, e.g. ", 0 V acknowledged by the board".
  const char* acknowledged = "";
  const char* not_acknowledged = "";
};

template <class Layout, class Port>
class BoardSession : public SessionBody {
 public:
  using Record = typename Layout::Record;

  // The skeleton with this session's timing, then the summary and the plots; the exit code.
  int execute(const LoopTiming& timing, int realtime_priority, bool show_progress) {
    recorder_.start();
    const SessionOutcome outcome =
        run_session(*this, {.clock = clock_,
                            .timing = timing,
                            .realtime_priority = simulate() ? 0 : realtime_priority,
                            .progress = show_progress,
                            .events = &events_,
                            .logger = logger_.get()});
    close();
    const drivers::LinkStats link = port_->link_stats();
    port_.reset();
    recorder_.stop();
    write_summary(outcome, link);
    emulator_.reset();
    return session_exit_code(outcome.stop_reason, outcome.signal);
  }

  void on_start(timing::TimePoint start,
                const drivers::LatestValue<TimingSnapshot>& loop) override {
    start_ = start;
    events_.set_session_start(start);
    loop_live_ = &loop;
  }
  [[nodiscard]] std::string stop_reason() const override { return stop_reason_; }

  // Every output safe, acknowledged by the board (or its watchdog takes over).
  bool safe_stop(const std::string& reason) override {
    const bool acknowledged = port_->safe_stop().acknowledged;
    events_.write(reason == "completed" ? EventLevel::Info : EventLevel::Error, "safe_stop",
                  "reason " + reason + (acknowledged ? words_.acknowledged : words_.not_acknowledged));
    if (port_->failed()) events_.write(EventLevel::Error, "link", port_->failure());
    return acknowledged;
  }

  bool progress(std::string& text, double& t_s) override {
    const auto rec = live_.try_get();
    if (!rec) return false;
    t_s = rec->value.t_s;
    text = progress_text(rec->value);
    return true;
  }

 protected:
  BoardSession(const BoardSessionSetup& s, const std::vector<FaultSpec>& host_faults)
      : mode_(s.mode),
        period_(s.period),
        dir_(prepare_run_directory(s.out_dir, s.name, s.source, s.effective_config)),
        logger_(make_session_logger(dir_)),
        clock_(simulate() ? static_cast<timing::Clock&>(manual_clock_)
                          : static_cast<timing::Clock&>(steady_clock_)),
        events_(dir_ / "events.log", clock_),
        output_(s.output),
        recorder_(recorder_options(s, dir_, events_, host_faults)),
        host_rng_(s.seed ^ 0x9E3779B97F4A7C15ULL),
        words_{s.acknowledged, s.not_acknowledged} {}

  [[nodiscard]] bool simulate() const noexcept { return mode_ == SessionMode::Simulate; }

  // Where the board is: the emulator's pty when `use_emulator`, else the link spec of
  // link.device (std::runtime_error naming it when it does not parse). Sets link_name_.
  drivers::LinkConfig link_config(const std::string& spec, bool use_emulator) {
    if (use_emulator && emulator_) {
      link_name_ = "pty:" + emulator_->pty_path();
      return drivers::PtyLink{.path = emulator_->pty_path(), .baud_rate_Bd = std::nullopt};
    }
    auto parsed = drivers::parse_link_spec(spec);
    if (!parsed) throw std::runtime_error("link.device: " + parsed.error());
    link_name_ = spec;
    return parsed.value();
  }

  // The end of every cycle's write phase: the loop's numbers in the row (the link's received
  // frames every `link_every` cycles: a histogram pass), the row to the recorder and to the
  // progress line.
  void publish(Record& rec, const CycleTick& tick, std::uint64_t link_every) noexcept {
    // The scheduler publishes its statistics every publish_every_cycles: read when they change.
    if (const auto snap = loop_live_ ? loop_live_->try_get_newer(loop_generation_) : std::nullopt) {
      loop_generation_ = snap->generation;
      overruns_seen_ = snap->value.overruns;
      exec_time_seen_us_ = snap->value.execution.max_us;
    }
    rec.exec_time_us = exec_time_seen_us_;
    rec.wake_latency_us =
        timing::to_us(tick.now - (start_ + static_cast<std::int64_t>(tick.index) * period_));
    rec.overruns = overruns_seen_;
    if (tick.index % link_every == 0) link_rx_frames_ = port_->link_stats().frames_rx;
    rec.link_rx_frames = link_rx_frames_;
    (void)recorder_.try_push(rec);
    live_.set(rec);
  }

  // The progress line of one row.
  [[nodiscard]] virtual std::string progress_text(const Record& rec) const = 0;
  // After the safe stop, before the port closes (e.g. the camera's statistics).
  virtual void close() {}
  // summary.json and the plots, from the recorder's rows (stopped).
  virtual void write_summary(const SessionOutcome& outcome, const drivers::LinkStats& link) = 0;

  const SessionMode mode_;
  const std::chrono::nanoseconds period_;
  const std::filesystem::path dir_;
  std::shared_ptr<spdlog::logger> logger_;
  timing::SteadyClock steady_clock_;
  timing::ManualClock manual_clock_;
  timing::Clock& clock_;
  EventsLog events_;
  const OutputOptions output_;
  TelemetryRecorder<Layout> recorder_;
  std::mt19937_64 host_rng_;
  std::unique_ptr<EmulatorProcess> emulator_;
  std::unique_ptr<Port> port_;
  std::string link_name_;
  timing::TimePoint start_{};
  std::uint64_t stale_cycles_ = 0;
  std::string stop_reason_ = "completed";

 private:
  static RecorderOptions recorder_options(const BoardSessionSetup& s, const std::filesystem::path& dir,
                                          EventsLog& events, const std::vector<FaultSpec>& faults) {
    RecorderOptions o;
    if (s.output.telemetry) o.csv_path = dir / "telemetry.csv";
    o.channel_count = s.channel_count;
    o.events = &events;
    o.fault_labels = fault_texts(faults);
    if (s.mode == SessionMode::Simulate) {
      o.synchronous = true;
      o.expected_records = static_cast<std::size_t>(
          s.duration_s / std::chrono::duration<double>(s.period).count() + 2.0);
    }
    return o;
  }

  struct Words {
    const char* acknowledged;
    const char* not_acknowledged;
  } words_;
  const drivers::LatestValue<TimingSnapshot>* loop_live_ = nullptr;
  drivers::LatestValue<Record> live_;
  std::uint64_t loop_generation_ = 0;  // of the newest loop snapshot read
  std::uint64_t overruns_seen_ = 0;
  double exec_time_seen_us_ = 0.0;
  std::uint64_t link_rx_frames_ = 0;
};

}  // namespace hilstation::daemon
