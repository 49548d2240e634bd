#pragma once
// The emulator's board driven frame by frame from the control thread on the session's manual
// clock (`hilstation simulate`): the same board rules and physics as `hilstation emulate`, with
// no bytes and no radio. Commands go in numbered as a host numbers them; the board's reports of
// type ReportMessage come back as the board client's Report (drivers::report_of), stamped with
// the time they left the board. Shared by the in-process wheel board (RWA) and valve bench (SAFE).
//
// Board: anything with tick(now, out) and on_frame(frame, now, out), e.g. WheelBoardEmulator or
// SafeBench; it must outlive this object.

#include <cstdint>
#include <optional>
#include <utility>
#include <variant>
#include <vector>

#include "drivers/latest_value.hpp"
#include "drivers/valve_board_client.hpp"
#include "drivers/wheel_board_client.hpp"
#include "protocol/messages.hpp"
#include "timing/clock.hpp"

namespace hilstation::daemon {

template <class Board, class ReportMessage, class Report>
class InProcessBoard {
 public:
  // Says hello and arms the board at `now`, as a client's configure() and activate() do.
  InProcessBoard(Board& board, std::uint8_t board_id, timing::TimePoint now)
      : board_(board), board_id_(board_id) {
    out_.reserve(16);
    (void)send(protocol::Hello{.board_kind = protocol::BoardKind::Host}, now);
    (void)send(protocol::Arm{.armed = true}, now);
  }

  // The board caught up to `now`, then `message` delivered to it; returns its sequence number.
  std::uint16_t send(protocol::Message message, timing::TimePoint now) {
    const std::uint16_t seq = seq_++;
    out_.clear();
    board_.tick(now, out_);
    board_.on_frame(protocol::Frame{.board_id = board_id_, .seq = seq, .message = std::move(message)},
                    now, out_);
    absorb(now);
    return seq;
  }

  // The board caught up to `now`; its newest report (nullopt before the first).
  std::optional<drivers::Versioned<Report>> latest(timing::TimePoint now) {
    out_.clear();
    board_.tick(now, out_);
    absorb(now);
    if (generation_ == 0) return std::nullopt;
    return drivers::Versioned<Report>{report_, generation_};
  }

  [[nodiscard]] const Report& report() const noexcept { return report_; }
  // The latest time the board was brought to.
  [[nodiscard]] timing::TimePoint last_now() const noexcept { return last_now_; }

 private:
  void absorb(timing::TimePoint now) {
    last_now_ = now;
    for (const auto& frame : out_) {
      if (const auto* r = std::get_if<ReportMessage>(&frame.message)) {
        report_ = drivers::report_of(*r, now.time_since_epoch().count());
        ++generation_;
      }
    }
  }

  Board& board_;
  std::uint8_t board_id_;
  std::vector<protocol::Frame> out_;
  Report report_{};
  std::uint64_t generation_ = 0;
  std::uint16_t seq_ = 0;
  timing::TimePoint last_now_{};
};

}  // namespace hilstation::daemon
