#pragma once
// The session side of the console's commands and streams that every board session shares
// (daemon/session/live_session.hpp): the host faults the control thread applies, grown at run time
// by `fault` and shortened by `clear`; the queue that carries checked commands to the control
// thread; the record of accepted commands for events.log and summary.json; the events stream;
// and the sinks the samples go to.
//
// The console's thread checks a command against a mirror of the fault list (the same decisions
// the control thread makes later, from the same stamped time), so a refused command changes
// nothing and status() never reads the control thread's state.

#include <atomic>
#include <cstddef>
#include <deque>
#include <functional>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "daemon/core/fault_spec.hpp"
#include "daemon/core/spsc_queue.hpp"
#include "daemon/session/live_session.hpp"

namespace hilstation::daemon {

// A checked command on its way to the control thread, with the session time it was stamped for.
struct QueuedCommand {
  SessionCommand command;
  double at_s = 0.0;
};

class LiveControl {
 public:
  struct Checks {
    // Throws std::invalid_argument when the session cannot apply one of the faults.
    std::function<void(std::span<const FaultSpec>)> faults;
    // Why a target cannot be taken, or nothing.
    std::function<std::optional<std::string>(const SessionCommand&)> target;
    // A fault was added as bit `index` of fault_flags (the recorder names it in events.log).
    std::function<void(std::size_t index, const std::string& text)> fault_added;
  };

  LiveControl(std::vector<FaultSpec> initial_faults, Checks checks);

  // Console thread. `next_cycle_s`: the session time of the next cycle, when the command acts.
  // An accepted command is logged by `log(category, message)` at that time.
  [[nodiscard]] CommandReply submit(SessionCommand command, std::string_view source,
                                    double next_cycle_s,
                                    const std::function<void(double, const std::string&)>& log);
  // The texts of the faults active at t_s.
  [[nodiscard]] std::vector<std::string> active_faults(double t_s) const;
  // Any thread: {"t_s", "source", "command"} of each accepted command.
  [[nodiscard]] nlohmann::ordered_json commands_json() const;

  // Streams: samples come from the recorder thread, events from any thread (kept, the newest
  // kEventLines, for a page opened late); sinks come and go from any thread.
  void attach(LiveSink& sink);
  void detach(LiveSink& sink);
  [[nodiscard]] bool has_sinks() const noexcept { return sink_count_.load() > 0; }
  void publish_sample(double t_s, std::span<const double> values) const;
  void publish_event(double t_s, std::string line);
  [[nodiscard]] std::vector<std::pair<double, std::string>> event_lines() const;
  static constexpr std::size_t kEventLines = 10'000;

  // Control thread. The faults to apply; take_commands() applies the queued fault and clear
  // commands to them and hands every other command to `other(command)`.
  [[nodiscard]] std::span<const FaultSpec> faults() const noexcept { return faults_; }
  template <class Other>
  void take_commands(Other&& other) noexcept {
    QueuedCommand q;
    while (queue_.try_pop(q)) {
      if (q.command.kind == CommandKind::Fault) {
        faults_.push_back(std::move(q.command.fault));  // capacity reserved: no allocation
      } else if (q.command.kind == CommandKind::Clear) {
        clear(faults_, q.command, q.at_s);
      } else {
        other(q.command);
      }
    }
  }

 private:
  static void clear(std::vector<FaultSpec>& faults, const SessionCommand& command, double at_s) noexcept;
  [[nodiscard]] std::optional<std::string> check(SessionCommand& command, double at_s);

  const Checks checks_;
  std::vector<FaultSpec> faults_;  // control thread
  SpscQueue<QueuedCommand> queue_{64};    // console thread -> control thread

  mutable std::mutex mutex_;        // guards what follows
  std::vector<FaultSpec> mirror_;   // console thread's copy of faults_ as it will be
  nlohmann::ordered_json commands_ = nlohmann::ordered_json::array();
  std::deque<std::pair<double, std::string>> events_;

  mutable std::mutex sinks_mutex_;  // a leaf: taken under the events log's lock
  std::vector<LiveSink*> sinks_;
  std::atomic<std::size_t> sink_count_{0};
};

}  // namespace hilstation::daemon
