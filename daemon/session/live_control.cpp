#include "daemon/session/live_control.hpp"

#include <cstdio>
#include <stdexcept>

#include "daemon/session/host_faults.hpp"

namespace hilstation::daemon {

namespace {

// Session times in logs and fault texts: milliseconds, as the --fault grammar reads them back.
std::string time_text(double t_s) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3f", t_s);
  return text;
}

bool on_target(const FaultSpec& f, const SessionCommand& c) {
  return c.clear_all || (f.target == c.clear_target && f.channel == c.clear_channel);
}

}  // namespace

LiveControl::LiveControl(std::vector<FaultSpec> initial_faults, Checks checks)
    : checks_(std::move(checks)), faults_(std::move(initial_faults)), mirror_(faults_) {
  faults_.reserve(kMaxHostFaults);
}

void LiveControl::clear(std::vector<FaultSpec>& faults, const SessionCommand& command,
                        double at_s) noexcept {
  for (FaultSpec& f : faults) {
    if (on_target(f, command) && f.active_at(at_s)) f.end_s = at_s;
  }
}

std::optional<std::string> LiveControl::check(SessionCommand& c, double at_s) {
  switch (c.kind) {
    case CommandKind::Fault: {
      if (c.starts_now) {
        c.fault.start_s = at_s;
        c.fault.text += "@" + time_text(at_s);
      } else if (c.fault.end_s && *c.fault.end_s <= at_s) {
        return "fault \"" + c.fault.text + "\" ends at " + time_text(*c.fault.end_s) +
               " s, before the next cycle (" + time_text(at_s) + " s)";
      }
      std::vector<FaultSpec> grown = mirror_;
      grown.push_back(c.fault);
      try {
        checks_.faults(grown);
      } catch (const std::invalid_argument& e) {
        return e.what();
      }
      return std::nullopt;
    }
    case CommandKind::Clear:
      for (const FaultSpec& f : mirror_) {
        if (on_target(f, c) && f.active_at(at_s)) return std::nullopt;
      }
      return "no fault is active on " + c.text.substr(c.text.find(' ') + 1) + " at " +
             time_text(at_s) + " s";
    case CommandKind::Target:
      return checks_.target(c);
    case CommandKind::Mark:
    case CommandKind::Stop:
      return std::nullopt;
  }
  return "unknown command";
}

CommandReply LiveControl::submit(SessionCommand command, std::string_view source,
                                 double next_cycle_s,
                                 const std::function<void(double, const std::string&)>& log) {
  std::string logged;
  {
    std::lock_guard lock(mutex_);
    if (const auto problem = check(command, next_cycle_s)) return {.ok = false, .error = *problem};
    const bool fault = command.kind == CommandKind::Fault;
    logged = fault ? "fault " + command.fault.text : command.text;
    FaultSpec added = fault ? command.fault : FaultSpec{};
    const std::optional<SessionCommand> clearing =
        command.kind == CommandKind::Clear ? std::optional(command) : std::nullopt;
    // A mark acts on nothing in the loop: its line in events.log is the whole of it.
    if (command.kind != CommandKind::Mark &&
        !queue_.try_push(QueuedCommand{.command = std::move(command), .at_s = next_cycle_s})) {
      return {.ok = false, .error = "the session has 64 commands waiting; try again"};
    }
    if (fault) {
      mirror_.push_back(std::move(added));
      checks_.fault_added(mirror_.size() - 1, mirror_.back().text);
    } else if (clearing) {
      clear(mirror_, *clearing, next_cycle_s);
    }
    commands_.push_back({{"t_s", next_cycle_s}, {"source", source}, {"command", logged}});
  }
  // Outside the lock: the events log hands the line back to publish_event().
  log(next_cycle_s, std::string(source) + ": " + logged);
  return {.ok = true, .error = {}, .t_s = next_cycle_s};
}

std::vector<std::string> LiveControl::active_faults(double t_s) const {
  std::lock_guard lock(mutex_);
  std::vector<std::string> active;
  for (const FaultSpec& f : mirror_) {
    if (f.active_at(t_s)) active.push_back(f.text);
  }
  return active;
}

nlohmann::ordered_json LiveControl::commands_json() const {
  std::lock_guard lock(mutex_);
  return commands_;
}

void LiveControl::attach(LiveSink& sink) {
  std::lock_guard lock(sinks_mutex_);
  sinks_.push_back(&sink);
  sink_count_.store(sinks_.size());
}

void LiveControl::detach(LiveSink& sink) {
  std::lock_guard lock(sinks_mutex_);
  std::erase(sinks_, &sink);
  sink_count_.store(sinks_.size());
}

void LiveControl::publish_sample(double t_s, std::span<const double> values) const {
  std::lock_guard lock(sinks_mutex_);
  for (LiveSink* sink : sinks_) sink->on_sample(t_s, values);
}

void LiveControl::publish_event(double t_s, std::string line) {
  {
    std::lock_guard lock(sinks_mutex_);
    for (LiveSink* sink : sinks_) sink->on_event(t_s, line);
  }
  std::lock_guard lock(mutex_);
  if (events_.size() == kEventLines) events_.pop_front();
  events_.emplace_back(t_s, std::move(line));
}

std::vector<std::pair<double, std::string>> LiveControl::event_lines() const {
  std::lock_guard lock(mutex_);
  return {events_.begin(), events_.end()};
}

}  // namespace hilstation::daemon
