#pragma once
// The emulator's board driven from the control thread on the session's manual clock
// (`hilstation simulate`): the same board rules and physics as `hilstation emulate`, and the same
// radio and exchange between them (daemon/emulator/board_radio.hpp: baud pacing, latency and
// jitter, loss, corruption, the link faults of the board-side fault list), the bytes decoded on
// each side as the process and the driver decode them. So a simulated session sees
// the round trip a HIL session sees, and runs it as fast as the CPU allows, reproducibly from the
// seed. Commands go in numbered as a host numbers them; the board's reports of type
// ReportMessage come back as the board client's Report (drivers::report_of), stamped with their
// arrival. Shared by the in-process wheel board (RWA) and valve bench (SAFE).
//
// On a link without corruption and link faults the radio carries the frames whole instead
// (BoardRadio::Carriage::Frames), which times, loses and delivers them as the bytes would.
//
// Board: anything with receive(bytes, now, out), receive_whole(frame, now, out), tick(now, out)
// and fault_origin(), e.g. WheelBoardEmulator or SafeBench; it must outlive this object.

#include <array>
#include <cstdint>
#include <optional>
#include <random>
#include <utility>
#include <variant>
#include <vector>

#include "daemon/emulator/board_radio.hpp"
#include "drivers/latest_value.hpp"
#include "drivers/valve_board_client.hpp"
#include "drivers/wheel_board_client.hpp"
#include "protocol/frame_decoder.hpp"
#include "protocol/frame_encoder.hpp"
#include "protocol/messages.hpp"
#include "timing/clock.hpp"
#include "timing/duration_histogram.hpp"

namespace hilstation::daemon {

template <class Board, class ReportMessage, class Report>
class InProcessBoard {
 public:
  // Says hello and arms the board at `now`, as a client's configure() and activate() do; like
  // activate(), the Arm goes again every kArmRetry until a board_status shows the armed flag (a
  // lost Arm left the board disarmed for the whole session: 1.2 % of the cases of a campaign at
  // 0-3 % frame loss). Each radio direction draws from its own stream of `seed` (streams 2 and
  // 3, as the process does).
  // On a link that keeps frames whole the radio carries frames, not bytes (BoardRadio::Carriage).
  InProcessBoard(Board& board, std::uint8_t board_id, const LinkImpairmentConfig& radio,
                 std::uint64_t seed, timing::TimePoint now)
      : InProcessBoard(board, board_id, radio, seed, now,
                       keeps_frames_whole(radio) ? BoardRadio::Carriage::Frames
                                                 : BoardRadio::Carriage::Bytes) {}
  InProcessBoard(Board& board, std::uint8_t board_id, const LinkImpairmentConfig& radio,
                 std::uint64_t seed, timing::TimePoint now, BoardRadio::Carriage carriage)
      : board_(board), board_id_(board_id), radio_(radio, seed, carriage), next_arm_(now + kArmRetry) {
    (void)send(protocol::Hello{.board_kind = protocol::BoardKind::Host}, now);
    (void)send(protocol::Arm{.armed = true}, now);
  }

  // Everything due up to `now` delivered both ways, then `message` onto the radio; returns its
  // sequence number.
  std::uint16_t send(protocol::Message message, timing::TimePoint now) {
    advance(now);
    if (arming_ && now >= next_arm_) {
      next_arm_ += kArmRetry;
      (void)send(protocol::Arm{.armed = true}, now);
    }
    const std::uint16_t seq = seq_++;
    const protocol::Frame frame{.board_id = board_id_, .seq = seq, .message = std::move(message)};
    if (radio_.carriage() == BoardRadio::Carriage::Frames) {
      (void)radio_.from_host_whole(frame, now);
    } else if (const auto encoded = protocol::encode(frame)) {
      radio_.from_host(encoded->view(), now);
    }
    sent_since_advance_ = true;
    sent_at_[seq % sent_at_.size()] = {seq, now};
    return seq;
  }

  // Everything due up to `now` delivered both ways; the newest report that reached the host
  // (nullopt before the first).
  std::optional<drivers::Versioned<Report>> latest(timing::TimePoint now) {
    advance(now);
    if (generation_ == 0) return std::nullopt;
    return drivers::Versioned<Report>{report_, generation_};
  }

  // A board client's safe stop (drivers::BoardClient::deactivate) on simulated time from `now`:
  // `safe` every 20 ms until a report acknowledges one of them with applied(report) true (every
  // output safe), or `timeout`; then disarm.
  template <class Applied>
  drivers::DeactivateResult deactivate(const protocol::Message& safe, timing::TimePoint now,
                                       std::chrono::milliseconds timeout, Applied applied) {
    using std::chrono::milliseconds;
    drivers::DeactivateResult result;
    std::optional<std::uint16_t> first_safe;
    timing::TimePoint t = now;
    for (timing::TimePoint next_send = now; t - now < timeout; t += milliseconds(2)) {
      if (t >= next_send) {
        const std::uint16_t seq = send(safe, t);
        if (!first_safe) first_safe = seq;
        next_send += milliseconds(20);
      }
      const auto r = latest(t);
      if (r && static_cast<std::int16_t>(r->value.ack_seq - *first_safe) >= 0 && applied(r->value)) {
        result.acknowledged = true;
        break;
      }
    }
    arming_ = false;
    (void)send(protocol::Arm{.armed = false}, t);
    result.waited = std::chrono::duration_cast<milliseconds>(t - now);
    return result;
  }

  // The radio's exchange up to `now` (BoardRadio), then the bytes that reached the host decoded.
  // Every other call does this first; the SAFE bench's camera calls it before each frame, so
  // that the platform it renders has seen every command due by then.
  void advance(timing::TimePoint now) {
    // Again at the same time with nothing sent since: nothing can be due that was not already.
    if (now == last_now_ && exchanged_ && !sent_since_advance_) return;
    exchanged_ = true;
    sent_since_advance_ = false;
    if (radio_.carriage() == BoardRadio::Carriage::Frames) {
      for (const TimedFrame& f : radio_.exchange_whole(board_, now)) {
        decoder_.count_whole_frame();
        on_frame(f.frame, f.at);
      }
    } else {
      for (const TimedByte& b : radio_.exchange(board_, now)) {
        if (decoder_.push(b.value, frame_) == protocol::DecodeStatus::Frame) on_frame(frame_, b.at);
      }
    }
    last_now_ = now;
  }

  [[nodiscard]] const Report& report() const noexcept { return report_; }
  // The latest time the board and the radio were brought to.
  [[nodiscard]] timing::TimePoint last_now() const noexcept { return last_now_; }
  [[nodiscard]] const protocol::DecoderStats& host_decoder_stats() const noexcept {
    return decoder_.stats();
  }
  // Frames the radio lost each way (loss and outages; corrupted ones fail the CRC instead).
  [[nodiscard]] std::uint64_t frames_lost() const noexcept {
    return radio_.host_to_board().frames_lost + radio_.board_to_host().frames_lost;
  }
  // Command to acknowledging report, as the board client measures it.
  [[nodiscard]] timing::TimingSummary round_trip() const noexcept { return rtt_.summary(); }

 private:
  static constexpr std::chrono::milliseconds kArmRetry{100};  // as BoardClient::activate()

  // A frame that reached the host at `at`.
  void on_frame(const protocol::Frame& frame, timing::TimePoint at) {
    if (const auto* s = std::get_if<protocol::BoardStatus>(&frame.message)) {
      if ((s->flags & protocol::board_flag::kArmed) != 0) arming_ = false;
    } else if (const auto* m = std::get_if<ReportMessage>(&frame.message)) {
      report_ = drivers::report_of(*m, at.time_since_epoch().count());
      ++generation_;
      const Sent& sent = sent_at_[m->ack_seq % sent_at_.size()];
      if (sent.seq == m->ack_seq && sent.at) {
        rtt_.record(at - *sent.at);
        sent_at_[m->ack_seq % sent_at_.size()].at.reset();  // once per command
      }
    }
  }

  Board& board_;
  std::uint8_t board_id_;
  BoardRadio radio_;
  bool arming_ = true;  // no board_status with the armed flag seen yet
  timing::TimePoint next_arm_;
  protocol::FrameDecoder decoder_;
  protocol::Frame frame_;
  struct Sent {
    std::uint16_t seq = 0;
    std::optional<timing::TimePoint> at;
  };
  std::array<Sent, 256> sent_at_{};  // send time of each command by seq, for the round trip
  timing::DurationHistogram rtt_;
  Report report_{};
  std::uint64_t generation_ = 0;
  std::uint16_t seq_ = 0;
  timing::TimePoint last_now_{};
  bool exchanged_ = false;           // advance() has run the exchange once
  bool sent_since_advance_ = false;  // send() put bytes on the radio since the last exchange
};

}  // namespace hilstation::daemon
