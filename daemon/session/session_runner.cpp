#include "daemon/session/session_runner.hpp"

#include <memory>

#include "daemon/core/service_notify.hpp"
#include "daemon/session/session_support.hpp"

namespace hilstation::daemon {
namespace {

// Hands the body its time origin at the first cycle, then forwards the phases.
class StartingPhases final : public CyclePhases {
 public:
  StartingPhases(SessionBody& body, const drivers::LatestValue<TimingSnapshot>& live,
                 std::chrono::nanoseconds period)
      : body_(body), live_(live), period_(period) {}

  CycleResult read(const CycleTick& tick) noexcept override {
    if (!started_) {
      started_ = true;
      body_.on_start(tick.now - static_cast<std::int64_t>(tick.index) * period_, live_);
    }
    return body_.read(tick);
  }
  CycleResult update(const CycleTick& tick) noexcept override { return body_.update(tick); }
  CycleResult write(const CycleTick& tick) noexcept override { return body_.write(tick); }

 private:
  SessionBody& body_;
  const drivers::LatestValue<TimingSnapshot>& live_;
  std::chrono::nanoseconds period_;
  bool started_ = false;
};

}  // namespace

SessionOutcome run_session(SessionBody& body, const SessionSetup& setup) {
  SessionOutcome outcome;
  std::optional<StopSignals> signals;
  if (setup.stop_on_signals) signals.emplace();
  body.open();
  if (setup.realtime_priority > 0) {
    outcome.realtime = try_realtime(setup.realtime_priority);
    const bool ok = outcome.realtime.fully_realtime();
    if (!ok && setup.logger) setup.logger->warn("real-time setup incomplete: {}", outcome.realtime.summary());
    if (setup.events) {
      setup.events->write(ok ? EventLevel::Info : EventLevel::Warn, "realtime",
                          outcome.realtime.summary());
    }
  }

  // On a manual clock the phases take no time; the stopwatch says what they cost the CPU, timing
  // one cycle in kStopwatchEvery. The statistics are then published after as many timed cycles
  // as a wall-clock run publishes after (five histogram summaries each time: 1.5 k of the 20 k
  // instructions of a simulated cycle when they went every second).
  constexpr std::uint64_t kStopwatchEvery = 16;
  timing::SteadyClock stopwatch;
  LoopTiming timing = setup.timing;
  if (!setup.clock.is_wall_clock()) {
    timing.stopwatch_every_cycles = kStopwatchEvery;
    timing.publish_every_cycles *= kStopwatchEvery;
  }
  Scheduler scheduler(setup.clock, timing, signals ? &StopSignals::flag() : nullptr,
                      setup.clock.is_wall_clock() ? nullptr : &stopwatch);
  std::optional<ProgressLine> progress;
  if (setup.progress) {
    progress.emplace([&body](std::string& text, double& t_s) { return body.progress(text, t_s); });
  }
  const bool prepared = body.prepare();
  if (prepared) {
    notify_service_manager("READY=1\nSTATUS=running");
    StartingPhases phases(body, scheduler.live(), setup.timing.period);
    outcome.loop = scheduler.run(phases);
  }
  outcome.signal = signals ? StopSignals::signal_number() : 0;
  outcome.stop_reason = body.stop_reason();
  if (!prepared && outcome.signal == 0) {
    outcome.stop_reason = body.prepare_failure();
  } else if ((outcome.loop.stop_reason == StopReason::StopRequested || outcome.signal != 0) &&
             outcome.stop_reason == "completed") {
    outcome.stop_reason = "signal";
  }
  // The handlers stay until the outputs are safe: a second Ctrl-C does not cut the safe stop short.
  notify_service_manager("STOPPING=1\nSTATUS=safe stop: " + outcome.stop_reason);
  outcome.acknowledged = body.safe_stop(outcome.stop_reason);
  return outcome;
}

int session_exit_code(const std::string& stop_reason, int signal_number) noexcept {
  if (stop_reason == "completed" || stop_reason == "operator") return 0;
  if (stop_reason == "signal") return 128 + signal_number;
  return 2;
}

}  // namespace hilstation::daemon
