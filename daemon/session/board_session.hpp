#pragma once
// What the RWA and SAFE sessions share around their cycles: a board behind a port
// (daemon/session/board_port.hpp), a run directory with its logs, the clock of the mode (steady
// for HIL, manual for simulate), the telemetry recorder of the session's own row layout, the
// newest row for the progress line, the loop's numbers in every row, the safe stop and the run
// through the skeleton (daemon/session/session_runner.hpp) up to the summary.
//
// A session derives from BoardSession<Layout, Port>, supplies its phases, open() and the hooks
// below, and calls publish() at the end of each cycle's write phase.
//
// It is also the session's LiveSession (daemon/session/live_session.hpp): the console reads the
// points of Layout::live_channels(), their history from the recorder's kept rows, the status, and
// submits commands. The session applies them at the start of its read phase (take_commands) and
// its host faults are live_.faults(), which `fault` and `clear` change.

#include <algorithm>
#include <atomic>
#include <cmath>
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
#include "daemon/session/live_control.hpp"
#include "daemon/session/live_session.hpp"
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
  std::string kind;                  // "rwa" or "safe"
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
class BoardSession : public SessionBody, public LiveSession {
 public:
  using Record = typename Layout::Record;

  enum class State { Starting, Running, Stopping, Done };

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
    state_ = State::Done;
    return session_exit_code(outcome.stop_reason, outcome.signal);
  }

  // The recorder and the events log hand rows and lines to live_, which goes before they do:
  // they stop handing them first (the recorder is joined on every path, also after a throw).
  ~BoardSession() override {
    recorder_.stop();
    recorder_.set_observer(nullptr);
    events_.set_listener(nullptr);
  }

  void on_start(timing::TimePoint start,
                const drivers::LatestValue<TimingSnapshot>& loop) override {
    start_ = start;
    events_.set_session_start(start);
    loop_live_ = &loop;
    state_ = State::Running;
  }
  [[nodiscard]] std::string stop_reason() const override { return stop_reason_; }

  // Every output safe, acknowledged by the board (or its watchdog takes over).
  bool safe_stop(const std::string& reason) override {
    state_ = State::Stopping;
    const bool acknowledged = port_->safe_stop().acknowledged;
    events_.write(reason == "completed" ? EventLevel::Info : EventLevel::Error, "safe_stop",
                  "reason " + reason + (acknowledged ? words_.acknowledged : words_.not_acknowledged));
    if (port_->failed()) events_.write(EventLevel::Error, "link", port_->failure());
    return acknowledged;
  }

  bool progress(std::string& text, double& t_s) override {
    const auto rec = live_row_.try_get();
    if (!rec) return false;
    t_s = rec->value.t_s;
    text = progress_text(rec->value);
    return true;
  }

  // LiveSession (console thread).
  const std::vector<LivePoint>& points() const override { return points_; }

  std::vector<PointHistory> history(std::span<const std::size_t> indices, double start_s,
                                    double end_s, std::size_t max_samples) const override {
    std::vector<PointHistory> out(indices.size());
    recorder_.visit_kept([&](const std::vector<Record>& rows) {
      const auto by_time = [](const Record& r, double t) { return r.t_s < t; };
      const auto first = std::lower_bound(rows.begin(), rows.end(), start_s, by_time);
      const auto last = std::upper_bound(rows.begin(), rows.end(), end_s,
                                         [](double t, const Record& r) { return t < r.t_s; });
      const auto count = static_cast<std::size_t>(std::max<std::ptrdiff_t>(last - first, 0));
      const std::size_t stride = max_samples == 0 ? count + 1 : (count + max_samples - 1) / max_samples;
      for (std::size_t j = 0; j < count; j += std::max<std::size_t>(stride, 1)) {
        const Record& r = first[static_cast<std::ptrdiff_t>(j)];
        for (std::size_t k = 0; k < indices.size(); ++k) {
          out[k].push_back({r.t_s, channels_[indices[k]].value(r)});
        }
      }
    });
    return out;
  }

  std::vector<std::pair<double, std::string>> event_lines() const override {
    return live_.event_lines();
  }

  nlohmann::ordered_json status() const override {
    static constexpr const char* kStates[] = {"starting", "running", "stopping", "done"};
    const auto rec = live_row_.try_get();
    const double t_s = rec ? rec->value.t_s : 0.0;
    nlohmann::ordered_json s;
    s["kind"] = kind_;
    s["config"] = name_;
    status_identity(s);
    s["state"] = kStates[static_cast<int>(state_.load())];
    s["t_s"] = t_s;
    s["duration_s"] = duration_s_;
    s["faults_active"] = live_.active_faults(t_s);
    nlohmann::ordered_json loop = {{"rate_hz", 1.0 / timing::to_s(period_)}};
    if (const auto snap = loop_live_ ? loop_live_->try_get() : std::nullopt) {
      loop["cycles"] = snap->value.cycles;
      loop["overruns"] = snap->value.overruns;
      loop["wake_latency_us_p99"] = snap->value.wake_latency.p99_us;
      loop["execution_us_p99"] = snap->value.execution.p99_us;
    }
    s["loop"] = loop;
    const bool opened = state_.load() != State::Starting;  // link_name_ is set by open() before
    s["link"] = {{"name", opened ? link_name_ : ""},
                 {"rx_frames", rec ? rec->value.link_rx_frames : 0},
                 {"lost_frames", rec ? rec->value.link_lost_frames : 0},
                 {"crc_errors", rec ? rec->value.link_crc_errors : 0},
                 {"rtt_ms_p50", rec ? rec->value.link_rtt_ms : 0.0}};
    status_extra(s, opened);
    s["commands"] = live_.commands_json();
    return s;
  }

  CommandReply submit(SessionCommand command, std::string_view source) override {
    if (state_.load() == State::Stopping || state_.load() == State::Done) {
      return {.ok = false, .error = "the session is stopping: it takes no more commands"};
    }
    const auto rec = live_row_.try_get();
    // Whole microseconds: the time goes into fault texts and the logs.
    const double next_cycle_s =
        std::round(1e6 * ((rec ? rec->value.t_s : 0.0) + timing::to_s(period_))) / 1e6;
    return live_.submit(std::move(command), source, next_cycle_s,
                        [this](double t_s, const std::string& message) {
                          events_.write_at(t_s, EventLevel::Info, "command", message);
                        });
  }

  void attach(LiveSink& sink) override { live_.attach(sink); }
  void detach(LiveSink& sink) override { live_.detach(sink); }

 protected:
  BoardSession(const BoardSessionSetup& s, const std::vector<FaultSpec>& host_faults)
      : kind_(s.kind),
        name_(s.name),
        duration_s_(s.duration_s),
        mode_(s.mode),
        period_(s.period),
        dir_(prepare_run_directory(s.out_dir, s.name, s.source, s.effective_config)),
        logger_(make_session_logger(dir_)),
        clock_(simulate() ? static_cast<timing::Clock&>(manual_clock_)
                          : static_cast<timing::Clock&>(steady_clock_)),
        events_(dir_ / "events.log", clock_),
        output_(s.output),
        recorder_(recorder_options(s, dir_, events_, host_faults)),
        host_rng_(s.seed ^ 0x9E3779B97F4A7C15ULL),
        channels_(Layout::live_channels(s.channel_count)),
        live_(host_faults,
              {.faults = [this](std::span<const FaultSpec> f) { check_host_faults_of(f); },
               .target = [this](const SessionCommand& c) { return check_target(c); },
               .fault_added = [this](std::size_t index, const std::string& text) {
                 recorder_.set_fault_label(index, text);
               }}),
        words_{s.acknowledged, s.not_acknowledged} {
    for (const auto& c : channels_) points_.push_back(c.point);
    recorder_.set_observer([this](const Record& r) {
      if (!live_.has_sinks()) return;
      sample_values_.resize(channels_.size());
      for (std::size_t k = 0; k < channels_.size(); ++k) sample_values_[k] = channels_[k].value(r);
      live_.publish_sample(r.t_s, sample_values_);
    });
    events_.set_listener([this](double t_s, std::string_view line) {
      live_.publish_event(t_s, std::string(line));
    });
  }

  // The console's view of the session, beyond the common fields: profile, law, ...; and after
  // them (`opened`: what open() set is readable, the loop has started).
  virtual void status_identity(nlohmann::ordered_json& status) const = 0;
  virtual void status_extra(nlohmann::ordered_json& /*status*/, bool /*opened*/) const {}
  // Throws std::invalid_argument naming the first fault of `faults` the session cannot apply.
  virtual void check_host_faults_of(std::span<const FaultSpec> faults) const = 0;
  // Why a `target` command cannot be taken (nothing: it can).
  [[nodiscard]] virtual std::optional<std::string> check_target(const SessionCommand& command) const = 0;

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
    if (tick.index % link_every == 0) {
      const drivers::LinkStats stats = port_->link_stats();
      link_.rx_frames = stats.frames_rx;
      link_.lost_frames = stats.lost_frames;
      link_.crc_errors = stats.crc_errors;
      link_.rtt_ms = 1e-3 * stats.rtt.p50_us;
    }
    rec.link_rx_frames = link_.rx_frames;
    rec.link_lost_frames = link_.lost_frames;
    rec.link_crc_errors = link_.crc_errors;
    rec.link_rtt_ms = link_.rtt_ms;
    (void)recorder_.try_push(rec);
    live_row_.set(rec);
  }

  // The progress line of one row.
  [[nodiscard]] virtual std::string progress_text(const Record& rec) const = 0;
  // After the safe stop, before the port closes (e.g. the camera's statistics).
  virtual void close() {}
  // summary.json and the plots, from the recorder's rows (stopped).
  virtual void write_summary(const SessionOutcome& outcome, const drivers::LinkStats& link) = 0;

  const std::string kind_;
  const std::string name_;
  const double duration_s_;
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
  const std::vector<LiveChannel<Record>> channels_;
  LiveControl live_;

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
  drivers::LatestValue<Record> live_row_;
  std::vector<LivePoint> points_;
  std::vector<double> sample_values_;  // recorder thread
  std::atomic<State> state_{State::Starting};
  std::uint64_t loop_generation_ = 0;  // of the newest loop snapshot read
  std::uint64_t overruns_seen_ = 0;
  double exec_time_seen_us_ = 0.0;
  struct LinkCounters {
    std::uint64_t rx_frames = 0, lost_frames = 0, crc_errors = 0;
    double rtt_ms = 0.0;
  } link_;
};

}  // namespace hilstation::daemon
