#pragma once
// Link statistics (PX4 style LinkStats, returned by value): frames and bytes each way, what the
// decoder threw away, sequence gaps (lost frames) and the command round-trip time (the project's
// one duration histogram, timing/duration_histogram.hpp).
//
// Who calls what: LinkStatsRecorder is filled by one link's owner (FramedLink or a board
// client). record_tx_* may be called from any thread; record_rx_*, record_decoder and
// record_rtt from the I/O thread only (the per-board sequence trackers have a single writer).
// snapshot() may be called from any thread at any time. Everything is allocation-free and
// lock-free (relaxed atomics): a snapshot is not one instant across counters, but every
// counter in it is a value that counter really had.

#include <array>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>

#include "protocol/frame_decoder.hpp"
#include "timing/duration_histogram.hpp"

namespace hilstation::drivers {

// What one received sequence number says about the frames before it.
struct SequenceObservation {
  std::uint32_t lost = 0;  // frames skipped between the previous one and this one
  bool duplicate = false;  // same number as the previous frame
  bool reset = false;      // went backwards (board restart): tracking restarts here
  bool operator==(const SequenceObservation&) const = default;
};

// Sequence gap counting for one sender's u16 counter, wraparound aware: 65535 -> 0 is in order.
// A forward step of d (1..32768, modulo 2^16) loses d - 1 frames. A backward step (a board that
// restarted) is a reset, never a loss of ~65000 frames.
class SequenceTracker {
 public:
  SequenceObservation observe(std::uint16_t seq) noexcept;

 private:
  bool seen_ = false;
  std::uint16_t last_ = 0;
};

struct LinkStats {
  std::uint64_t frames_tx = 0;  // frames the transport accepted
  std::uint64_t frames_rx = 0;  // valid frames decoded
  std::uint64_t bytes_tx = 0;
  std::uint64_t bytes_rx = 0;    // every byte read, valid or not
  std::uint64_t tx_refused = 0;  // frames send() did not take (Retry or Error): never sent
  // From the decoder:
  std::uint64_t crc_errors = 0;
  std::uint64_t framing_errors = 0;
  std::uint64_t oversize_frames = 0;
  std::uint64_t non_finite = 0;
  std::uint64_t version_mismatches = 0;
  std::uint64_t bytes_discarded = 0;
  // From sequence numbers of valid received frames (per board id):
  std::uint64_t lost_frames = 0;
  std::uint64_t duplicate_frames = 0;
  std::uint64_t sequence_resets = 0;
  timing::TimingSummary rtt;  // command round trip (timing/duration_histogram.hpp)
  bool operator==(const LinkStats&) const = default;
};

class LinkStatsRecorder {
 public:
  // Any thread.
  void record_tx_frame(std::size_t wire_bytes) noexcept;
  void record_tx_refused() noexcept;
  // I/O thread.
  void record_rx_bytes(std::size_t bytes) noexcept;
  SequenceObservation record_rx_frame(std::uint8_t board_id, std::uint16_t seq) noexcept;
  void record_decoder(const protocol::DecoderStats& decoder) noexcept;  // cumulative counters
  // I/O thread (the board client, when a report acknowledges a command sequence number).
  void record_rtt(std::chrono::nanoseconds rtt) noexcept { rtt_.record(rtt); }

  [[nodiscard]] LinkStats snapshot() const noexcept;

 private:
  using Counter = std::atomic<std::uint64_t>;
  Counter frames_tx_{0}, frames_rx_{0}, bytes_tx_{0}, bytes_rx_{0}, tx_refused_{0};
  Counter crc_errors_{0}, framing_errors_{0}, oversize_frames_{0}, non_finite_{0},
      version_mismatches_{0}, bytes_discarded_{0};
  Counter lost_frames_{0}, duplicate_frames_{0}, sequence_resets_{0};
  std::array<SequenceTracker, 256> sequences_{};  // by board id; I/O thread only
  timing::DurationHistogram rtt_;  // written by the I/O thread only
};

}  // namespace hilstation::drivers
