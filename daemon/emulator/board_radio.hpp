#pragma once
// The radio between the host and an emulated board, and the exchange every emulated board runs on
// it, in the `hilstation emulate` process (BoardProcessLoop) and in process for `simulate`
// (daemon/session/in_process_board.hpp) alike: the bytes due on the board's side delivered at
// their arrival times (its answers go on the radio at those times), the board caught up to
// `now`, then the bytes due on the host's side handed back. Each direction is a LinkImpairment
// with its own stream of the seed (streams 2 and 3).
//
// Board: anything with receive(bytes, at, out), tick(now, out) and fault_origin().

#include <cstdint>
#include <optional>
#include <random>
#include <span>
#include <vector>

#include "daemon/emulator/link_impairment.hpp"
#include "protocol/frame_encoder.hpp"
#include "protocol/messages.hpp"
#include "timing/clock.hpp"

namespace hilstation::daemon {

// One engine per consumer (board, each radio direction), each its own stream of the seed, so
// that a run is reproducible from the seed whatever the interleaving of events.
[[nodiscard]] std::mt19937_64 emulator_engine(std::uint64_t seed, std::uint64_t stream);

class BoardRadio {
 public:
  BoardRadio(const LinkImpairmentConfig& config, std::uint64_t seed)
      : h2b_rng_(emulator_engine(seed, 2)),
        b2h_rng_(emulator_engine(seed, 3)),
        h2b_(config, h2b_rng_),
        b2h_(config, b2h_rng_) {
    out_.reserve(16);
    run_.reserve(protocol::kMaxWireBytes);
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
  // The board's frames, encoded, onto the board -> host direction at `at`.
  void transmit(timing::TimePoint at) {
    for (const protocol::Frame& frame : out_) {
      if (const auto encoded = protocol::encode(frame)) b2h_.push(encoded->view(), at);
    }
    out_.clear();
  }

  std::mt19937_64 h2b_rng_;
  std::mt19937_64 b2h_rng_;
  LinkImpairment h2b_;
  LinkImpairment b2h_;
  std::vector<protocol::Frame> out_;
  std::vector<TimedByte> due_;
  std::vector<std::byte> run_;  // the bytes of one run of due_
};

}  // namespace hilstation::daemon
