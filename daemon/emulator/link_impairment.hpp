#pragma once
// One direction of the emulated serial radio (design.md §6-7): bytes in, the same bytes out
// later, paced at the baud rate, delayed by the radio latency (plus jitter), with frame loss,
// byte corruption and outages. A time-ordered queue of bytes; no I/O, no clock of its own (every
// call takes `now`), randomness from an injected, seeded engine. Used by `hilstation emulate`
// for each direction of each board link.
//
// Model, per byte pushed at time `now`:
//   * pacing: the byte is transmitted when the line is free, taking bits_per_byte / baud_rate s
//     (8N1: 10 bits); bytes pushed faster than the line queue up behind each other;
//   * frames: the stream is cut at the 0x00 delimiters of the framing (docs/protocol.md): a frame
//     is a run of non-zero bytes plus the 0x00 that ends it. Loss and jitter are drawn once per
//     frame, when its first byte goes on the line; a lost frame still occupies the line;
//   * delivery time = end of the byte's transmission + latency + the frame's jitter (uniform in
//     [0, jitter]); delivery is never earlier than the byte before it (a radio keeps order);
//   * corruption: each byte independently gets one random bit flipped with the corrupt
//     probability;
//   * outage (link:drop): bytes whose transmission starts inside the window are lost;
//   * link faults (link:loss / corrupt / latency / drop) act during their window, counted from
//     the fault origin (set_fault_origin; none before it is set): loss and corruption combine
//     with the base values as independent events, latencies add;
//   * a bounded queue: bytes beyond capacity_bytes are dropped and counted (radio buffer full).

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <random>
#include <span>
#include <vector>

#include "daemon/core/fault_spec.hpp"
#include "daemon/emulator/radio_options.hpp"
#include "timing/clock.hpp"

namespace hilstation::daemon {

struct LinkImpairmentConfig {
  double baud_rate_Bd = 57600.0;  // 0: no pacing
  double bits_per_byte = 10.0;    // 8N1
  std::chrono::nanoseconds latency = std::chrono::milliseconds(5);
  std::chrono::nanoseconds jitter{0};  // uniform extra latency in [0, jitter], per frame
  double loss_probability = 0.0;       // per frame
  double corrupt_probability = 0.0;    // per byte: one bit flipped
  std::vector<FaultSpec> faults;       // link faults are used, the others ignored
  std::size_t capacity_bytes = 65536;
};

// One direction of an emulated board's radio: its latency, jitter, loss and corruption, the baud
// rate it paces at, and the link faults of the board-side fault list.
[[nodiscard]] LinkImpairmentConfig radio_link_config(const RadioOptions& radio, double baud_Bd,
                                                     std::vector<FaultSpec> faults);

// No corruption and no link fault (the faults of other targets are ignored here).
[[nodiscard]] bool keeps_frames_whole(const LinkImpairmentConfig& config) noexcept;

struct LinkImpairmentStats {
  std::uint64_t bytes_in = 0;
  std::uint64_t bytes_out = 0;
  std::uint64_t frames_in = 0;    // frames started (first non-zero byte after a 0x00)
  std::uint64_t frames_lost = 0;  // frames lost by link loss
  std::uint64_t bytes_lost = 0;   // bytes of lost frames
  std::uint64_t bytes_corrupted = 0;
  std::uint64_t bytes_outage = 0;    // bytes lost in an outage window
  std::uint64_t bytes_overflow = 0;  // bytes dropped because the queue was full
  bool operator==(const LinkImpairmentStats&) const = default;
};

struct TimedByte {
  timing::TimePoint at;  // delivery time
  std::byte value{};
  bool operator==(const TimedByte&) const = default;
};

class LinkImpairment {
 public:
  // `rng` must outlive the link; give each direction its own engine for reproducible runs.
  LinkImpairment(LinkImpairmentConfig config, std::mt19937_64& rng);

  // Time zero for the link faults' windows (nullopt: no link fault is active).
  void set_fault_origin(std::optional<timing::TimePoint> origin) noexcept { fault_origin_ = origin; }

  // Bytes handed to the radio at `now`.
  void push(std::span<const std::byte> bytes, timing::TimePoint now);

  // Delivery time of the next queued byte, if any.
  [[nodiscard]] std::optional<timing::TimePoint> next_delivery() const noexcept;

  // Moves every byte due at or before `now` to `out` (appended, in order); returns how many.
  std::size_t pop_due(timing::TimePoint now, std::vector<TimedByte>& out);

  // Drops everything queued and frees the line (the peer went away).
  void clear() noexcept;

  // Whether this link (see keeps_frames_whole(config) below) leaves every byte of a frame as it was and treats all frames alike (no
  // corruption, no link fault): then what it does to a frame depends on the frame's length only,
  // and an in-process radio may carry frames whole (BoardRadio::exchange_whole).
  [[nodiscard]] bool keeps_frames_whole() const noexcept { return daemon::keeps_frames_whole(config_); }
  // One encoded frame of `wire_bytes` (its leading and trailing delimiters included, as
  // protocol::encode writes it) pushed at `now` on a link that keeps_frames_whole(), exactly as
  // push() times, draws for and counts its bytes, without keeping them: returns the arrival of
  // its trailing delimiter, or nullopt when the frame is lost. The caller keeps the frame and
  // calls delivered_whole() when it hands it on. A frame the queue cannot hold whole is dropped
  // whole (push() would deliver its head, which the next frame then makes a bad frame).
  [[nodiscard]] std::optional<timing::TimePoint> push_whole(std::size_t wire_bytes, timing::TimePoint now);
  // A frame that push_whole() timed has arrived: its bytes leave the queue.
  void delivered_whole(std::size_t wire_bytes) noexcept;

  [[nodiscard]] std::chrono::nanoseconds byte_time() const noexcept { return byte_time_; }
  [[nodiscard]] std::size_t queued_bytes() const noexcept {
    return queue_.size() - head_ + whole_bytes_queued_;
  }
  [[nodiscard]] const LinkImpairmentStats& stats() const noexcept { return stats_; }

 private:
  struct Effective {
    double loss = 0.0;
    double corrupt = 0.0;
    std::chrono::nanoseconds latency{0};
    bool outage = false;
  };
  [[nodiscard]] Effective effective_at(timing::TimePoint t) const noexcept;
  [[nodiscard]] bool draw(double probability);
  // A frame's extra latency, uniform in [0, jitter]; push() and push_whole() draw it alike.
  [[nodiscard]] std::chrono::nanoseconds draw_jitter();
  // `at`, or the last delivery when that is later (a radio keeps order); becomes the last.
  [[nodiscard]] timing::TimePoint in_order(timing::TimePoint at) noexcept;

  LinkImpairmentConfig config_;
  std::mt19937_64& rng_;
  std::chrono::nanoseconds byte_time_;
  std::optional<timing::TimePoint> fault_origin_;
  std::optional<timing::TimePoint> line_free_;  // when the transmitter finishes its last byte
  std::optional<timing::TimePoint> last_delivery_;
  bool in_frame_ = false;
  bool frame_lost_ = false;
  std::chrono::nanoseconds frame_delay_{0};  // latency + jitter of the current frame
  // Bytes in flight from queue_[head_] on: a vector that keeps its storage as bytes come and go
  // (a deque allocates a block every 32 bytes), emptied or compacted as pop_due() drains it.
  std::vector<TimedByte> queue_;
  std::size_t head_ = 0;
  std::size_t whole_bytes_queued_ = 0;  // bytes of the frames push_whole() timed, not yet delivered
  LinkImpairmentStats stats_;
};

}  // namespace hilstation::daemon
