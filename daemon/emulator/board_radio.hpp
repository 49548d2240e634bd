#pragma once
// The radio between the host and an emulated board, and the exchange every emulated board runs on
// it, in the `hilstation emulate` process (BoardProcessLoop) and in process for `simulate`
// (daemon/session/in_process_board.hpp) alike: the bytes due on the board's side delivered at
// their arrival times (its answers go on the radio at those times), the board caught up to
// `now`, then the bytes due on the host's side handed back. Each direction is a LinkImpairment
// with its own stream of the seed (streams 2 and 3).
//
// Board: anything with receive(bytes, at, out), tick(now, out) and fault_origin(); for
// exchange_whole() also receive_whole(frame, at, out).
//
// On a link that keeps frames whole (keeps_frames_whole(config): no corruption, no link fault)
// an in-process radio can skip the bytes (Carriage::Frames): from_host_whole() and exchange_whole() carry
// each frame as it was sent, arriving when its trailing delimiter would, with the same draws of
// the seed, so a session runs the same as over the bytes (tests/daemon/emulator/
// board_radio_test.cpp) without encoding every frame into a byte queue and decoding it back.

#include <cassert>
#include <cstdint>
#include <optional>
#include <random>
#include <span>
#include <vector>

#include "daemon/emulator/link_impairment.hpp"
#include "protocol/frame_decoder.hpp"
#include "protocol/frame_encoder.hpp"
#include "protocol/messages.hpp"
#include "timing/clock.hpp"

namespace hilstation::daemon {

// One engine per consumer (board, each radio direction), each its own stream of the seed, so
// that a run is reproducible from the seed whatever the interleaving of events.
[[nodiscard]] std::mt19937_64 emulator_engine(std::uint64_t seed, std::uint64_t stream);

// A frame and when it arrives.
struct TimedFrame {
  timing::TimePoint at;
  protocol::Frame frame;
};

class BoardRadio {
 public:
  // What goes on the radio: the bytes of the frames, or (keeps_frames_whole(config) only) the
  // frames whole.
  enum class Carriage : std::uint8_t { Bytes, Frames };

  BoardRadio(const LinkImpairmentConfig& config, std::uint64_t seed,
             Carriage carriage = Carriage::Bytes)
      : h2b_rng_(emulator_engine(seed, 2)),
        b2h_rng_(emulator_engine(seed, 3)),
        h2b_(config, h2b_rng_),
        b2h_(config, b2h_rng_),
        whole_(carriage == Carriage::Frames) {
    assert(!whole_ || keeps_frames_whole(config));
    out_.reserve(16);
    run_.reserve(protocol::kMaxWireBytes);
    h2b_frames_.reserve(16);
    b2h_frames_.reserve(16);
    due_frames_.reserve(16);
  }
  // The directions hold references to their engines.
  BoardRadio(const BoardRadio&) = delete;
  BoardRadio& operator=(const BoardRadio&) = delete;

  // Bytes the host sent at `at`, onto the host -> board direction.
  void from_host(std::span<const std::byte> bytes, timing::TimePoint at) { h2b_.push(bytes, at); }

  // The exchange up to `now` (see the header comment); returns the bytes that reached the host,
  // valid until the next call.
  template <class Board>
  const std::vector<TimedByte>& exchange(Board& board, timing::TimePoint now) {
    const auto origin = board.fault_origin();
    h2b_.set_fault_origin(origin);
    b2h_.set_fault_origin(origin);
    due_.clear();
    h2b_.pop_due(now, due_);
    // Handed over in runs that end at a frame delimiter (or at the last byte due), each at the
    // arrival of its last byte: a board acts on a frame when its delimiter arrives, so this is
    // what byte-by-byte delivery does, in a call per frame.
    std::size_t begin = 0;
    for (std::size_t k = 0; k < due_.size(); ++k) {
      if (due_[k].value != std::byte{0} && k + 1 < due_.size()) continue;
      run_.clear();
      for (std::size_t j = begin; j <= k; ++j) run_.push_back(due_[j].value);
      board.receive(std::span<const std::byte>(run_), due_[k].at, out_);
      transmit(due_[k].at);
      begin = k + 1;
    }
    board.tick(now, out_);
    transmit(now);
    due_.clear();
    b2h_.pop_due(now, due_);
    return due_;
  }

  [[nodiscard]] Carriage carriage() const noexcept { return whole_ ? Carriage::Frames : Carriage::Bytes; }

  // A frame the host sent at `now`, whole, onto the host -> board direction (Carriage::Frames
  // only); false when the protocol refuses to encode it, as from_host() then gets no bytes.
  bool from_host_whole(const protocol::Frame& frame, timing::TimePoint now) {
    return push_whole(h2b_, h2b_frames_, frame, now);
  }

  // exchange() on whole frames: the frames due on the board's side handed to it at their
  // arrival, the board caught up to `now`, then the frames due on the host's side.
  template <class Board>
  const std::vector<TimedFrame>& exchange_whole(Board& board, timing::TimePoint now) {
    due_frames_.clear();
    pop_whole(h2b_, h2b_frames_, now, due_frames_);
    for (const TimedFrame& f : due_frames_) {
      board.receive_whole(f.frame, f.at, out_);
      transmit(f.at);
    }
    board.tick(now, out_);
    transmit(now);
    due_frames_.clear();
    pop_whole(b2h_, b2h_frames_, now, due_frames_);
    return due_frames_;
  }

  // The earliest byte due in either direction.
  [[nodiscard]] std::optional<timing::TimePoint> next_delivery() const noexcept {
    const auto a = h2b_.next_delivery();
    const auto b = b2h_.next_delivery();
    if (!a || !b) return a ? a : b;
    return std::min(*a, *b);
  }
  void clear() noexcept {
    h2b_.clear();
    b2h_.clear();
  }
  [[nodiscard]] const LinkImpairmentStats& host_to_board() const noexcept { return h2b_.stats(); }
  [[nodiscard]] const LinkImpairmentStats& board_to_host() const noexcept { return b2h_.stats(); }

 private:
  // The board's frames onto the board -> host direction at `at`: encoded, or whole.
  void transmit(timing::TimePoint at) {
    for (const protocol::Frame& frame : out_) {
      if (whole_) {
        (void)push_whole(b2h_, b2h_frames_, frame, at);
      } else if (const auto encoded = protocol::encode(frame)) {
        b2h_.push(encoded->view(), at);
      }
    }
    out_.clear();
  }

  struct WholeFrame {
    TimedFrame timed;
    std::size_t wire_bytes = 0;
  };

  bool push_whole(LinkImpairment& link, std::vector<WholeFrame>& queue, const protocol::Frame& frame,
                  timing::TimePoint now) {
    const auto wire_bytes = protocol::encoded_size(frame);  // and the encoder's refusals
    if (!wire_bytes) return false;
    // The frame as the far end's decoder would rebuild it from its bytes (checked where asserts
    // are on: the suite's sanitizer build).
    assert(decodes_to(*protocol::encode(frame), frame));
    if (const auto at = link.push_whole(*wire_bytes, now)) {
      queue.push_back({.timed = {.at = *at, .frame = frame}, .wire_bytes = *wire_bytes});
    }
    return true;
  }

  static void pop_whole(LinkImpairment& link, std::vector<WholeFrame>& queue, timing::TimePoint now,
                        std::vector<TimedFrame>& out) {
    std::size_t n = 0;
    while (n < queue.size() && queue[n].timed.at <= now) {
      link.delivered_whole(queue[n].wire_bytes);
      out.push_back(queue[n++].timed);
    }
    queue.erase(queue.begin(), queue.begin() + static_cast<std::ptrdiff_t>(n));
  }

  static bool decodes_to(const protocol::EncodedFrame& encoded, const protocol::Frame& frame) {
    protocol::FrameDecoder decoder;
    bool equal = false;
    decoder.push(encoded.view(), [&](const protocol::Frame& decoded) { equal = decoded == frame; });
    return equal;
  }

  std::mt19937_64 h2b_rng_;
  std::mt19937_64 b2h_rng_;
  LinkImpairment h2b_;
  LinkImpairment b2h_;
  std::vector<protocol::Frame> out_;
  std::vector<TimedByte> due_;
  std::vector<std::byte> run_;  // the bytes of one run of due_
  bool whole_;
  std::vector<WholeFrame> h2b_frames_;
  std::vector<WholeFrame> b2h_frames_;
  std::vector<TimedFrame> due_frames_;
};

}  // namespace hilstation::daemon
