#pragma once
// What a running RWA or SAFE session offers its console (daemon/console/, docs/console.md): its
// telemetry points, their history and live samples, its status, and runtime commands. The session
// implements LiveSession (BoardSession); the console implements LiveSink.
//
// Threads: LiveSession's calls come from the console's I/O thread and never wait on the control
// thread. Live samples leave on the recorder thread (the row the control thread queued for
// telemetry.csv), events on whichever thread wrote them to events.log. A command is checked on the
// console's thread and reaches the control thread through a preallocated queue; it takes effect
// at the next cycle boundary.

#include <array>
#include <cstddef>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "daemon/core/fault_spec.hpp"

namespace hilstation::daemon {

// One telemetry point of the dictionary.
struct LivePoint {
  std::string key;     // "attitude.euler_x_deg"
  std::string name;    // "Euler angle x (3-2-1)"
  std::string unit;    // "deg"; empty for a pure number
  std::string format;  // "float", "integer" (bit masks, counters) or "string" (events)
};

// A point and how to read it from a session's telemetry record.
template <class Record>
struct LiveChannel {
  LivePoint point;
  std::function<double(const Record&)> value;
};

// The console's end. on_sample: recorder thread, one call per telemetry row, `values` in the
// dictionary's order. on_event: any thread (under the events log's lock: return quickly).
class LiveSink {
 public:
  virtual ~LiveSink() = default;
  virtual void on_sample(double t_s, std::span<const double> values) = 0;
  virtual void on_event(double t_s, std::string_view line) = 0;
};

enum class CommandKind { Fault, Clear, Target, Mark, Stop };
enum class TargetForm { EulerDeg, Quaternion, PositionM };

// A runtime command, parsed (daemon/console/command_parser.hpp) but not yet checked against the
// session. Moved into the control thread's queue: its strings move, nothing allocates there.
struct SessionCommand {
  CommandKind kind = CommandKind::Mark;
  std::string text;  // as received, for events.log and summary.json
  // Fault: the spec; starts_now when it had no @START (the session stamps the next cycle's time).
  FaultSpec fault;
  bool starts_now = false;
  // Clear: every active fault on this target and channel, or all of them.
  bool clear_all = false;
  FaultTarget clear_target = FaultTarget::Wheel;
  int clear_channel = 0;
  // Target: Euler angles [deg] (3-2-1 about x, y, z), a quaternion (scalar last) or a table
  // position [m]; `target_size` values of `target` are used.
  TargetForm target_form = TargetForm::EulerDeg;
  std::array<double, 4> target{};
  int target_size = 0;
  std::string note;  // Mark
};

struct CommandReply {
  bool ok = false;
  std::string error;  // when !ok: what is wrong, the command changed nothing
  double t_s = 0.0;   // when ok: the session time it takes effect
};

// The console's camera view: a JPEG, or why there is none.
struct CameraImage {
  std::string jpeg;
  unsigned status = 200;  // 404: the session has no camera; 503: no frame yet
  std::string error;
};

// A history query's answer: per requested point, [t, value] pairs.
using PointHistory = std::vector<std::array<double, 2>>;

class LiveSession {
 public:
  virtual ~LiveSession() = default;
  [[nodiscard]] virtual const std::vector<LivePoint>& points() const = 0;
  // Every telemetry row with start <= t <= end, evenly thinned to at most max_samples, of the
  // points at `indices` (into points()).
  [[nodiscard]] virtual std::vector<PointHistory> history(std::span<const std::size_t> indices,
                                                          double start_s, double end_s,
                                                          std::size_t max_samples) const = 0;
  // The events.log lines so far (level, category, message) with their session times.
  [[nodiscard]] virtual std::vector<std::pair<double, std::string>> event_lines() const = 0;
  [[nodiscard]] virtual nlohmann::ordered_json status() const = 0;
  // Checks a command against the session and queues it for the control thread, or says why not.
  [[nodiscard]] virtual CommandReply submit(SessionCommand command, std::string_view source) = 0;
  // The newest camera frame with what the tracker found drawn on it (SAFE).
  [[nodiscard]] virtual CameraImage camera_image() const {
    return {{}, 404, "this session has no camera"};
  }
  // Samples and events go to `sink` too, until detach(sink). Any thread.
  virtual void attach(LiveSink& sink) = 0;
  virtual void detach(LiveSink& sink) = 0;
};

// A sink attached to a session for the attachment's lifetime: declare it after the sink, so that
// the session stops calling the sink before the sink goes.
class LiveAttachment {
 public:
  LiveAttachment(LiveSession& session, LiveSink& sink) : session_(session), sink_(sink) {
    session_.attach(sink_);
  }
  ~LiveAttachment() { session_.detach(sink_); }
  LiveAttachment(const LiveAttachment&) = delete;
  LiveAttachment& operator=(const LiveAttachment&) = delete;

 private:
  LiveSession& session_;
  LiveSink& sink_;
};

}  // namespace hilstation::daemon
