#include "daemon/emulator/board_core.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>
#include <utility>
#include <variant>

namespace hilstation::daemon {
namespace {

std::uint16_t saturate_u16(std::uint64_t value) noexcept {
  return static_cast<std::uint16_t>(
      std::min<std::uint64_t>(value, std::numeric_limits<std::uint16_t>::max()));
}

}  // namespace

std::chrono::nanoseconds period_of(double rate_Hz) noexcept {
  if (!(rate_Hz > 0.0)) return std::chrono::nanoseconds{0};
  const auto ns = static_cast<std::int64_t>(std::llround(1e9 / rate_Hz));
  return std::chrono::nanoseconds{std::max<std::int64_t>(ns, 1)};
}


BoardCore::BoardCore(const BoardCoreConfig& config, timing::TimePoint power_on)
    : config_(config),
      power_on_(power_on),
      status_period_(period_of(config.status_rate_Hz)),
      report_period_(period_of(config.report_rate_Hz)) {
  std::erase_if(config_.faults, [](const FaultSpec& f) { return f.target != FaultTarget::Board; });
}

std::optional<timing::TimePoint> BoardCore::fault_origin() const noexcept {
  if (config_.fault_clock == FaultClock::Start) return power_on_;
  return session_start_;
}

std::optional<double> BoardCore::fault_time_s(timing::TimePoint t) const noexcept {
  const auto origin = fault_origin();
  if (!origin) return std::nullopt;
  return timing::to_s(t - *origin);
}

bool BoardCore::silent_at(timing::TimePoint t) const noexcept {
  const auto t_s = fault_time_s(t);
  if (!t_s) return false;
  return std::any_of(config_.faults.begin(), config_.faults.end(), [&](const FaultSpec& f) {
    return f.kind == FaultKind::Silent && f.active_at(*t_s);
  });
}

void BoardCore::check_watchdog(timing::TimePoint t) noexcept {
  if (armed_ && !watchdog_active_ && watchdog_deadline_ && t >= *watchdog_deadline_) {
    watchdog_active_ = true;
    watchdog_deadline_.reset();
    ++stats_storage().watchdog_trips;
  }
}

bool BoardCore::accept_command(const protocol::Frame& frame, timing::TimePoint now) noexcept {
  if (!session_start_) session_start_ = now;
  ack_seq_ = frame.seq;
  if (!armed_) {
    ++stats_storage().commands_disarmed;
    return false;
  }
  watchdog_active_ = false;
  watchdog_deadline_ = now + config_.watchdog_timeout;
  ++stats_storage().commands_applied;
  return true;
}

void BoardCore::send(protocol::Message message, timing::TimePoint now, std::vector<protocol::Frame>& out) {
  if (silent_at(now)) {
    ++stats_storage().frames_suppressed;
    return;
  }
  out.push_back(protocol::Frame{
      .board_id = config_.board_id, .seq = tx_seq_++, .message = std::move(message)});
  ++stats_storage().frames_tx;
}

void BoardCore::send_report_message(protocol::Message report, timing::TimePoint now,
                                    std::vector<protocol::Frame>& out) {
  send(std::move(report), now, out);
  if (report_period_.count() > 0) next_report_ = now + report_period_;
}

void BoardCore::send_board_status(timing::TimePoint now, std::vector<protocol::Frame>& out) {
  const BoardStats& stats = stats_storage();
  protocol::BoardStatus status;
  if (armed_) status.flags |= protocol::board_flag::kArmed;
  if (armed_ && watchdog_active_) status.flags |= protocol::board_flag::kWatchdogActive;
  if (fault_present()) status.flags |= protocol::board_flag::kFault;
  status.watchdog_trips = saturate_u16(stats.watchdog_trips);
  status.crc_errors = saturate_u16(stats.decoder.crc_errors);
  status.frames_rx = static_cast<std::uint32_t>(stats.frames_rx);
  send(status, now, out);
  if (status_period_.count() > 0) next_status_ = now + status_period_;
}

void BoardCore::receive(std::span<const std::byte> bytes, timing::TimePoint now,
                        std::vector<protocol::Frame>& out) {
  protocol::Frame frame;
  for (const std::byte b : bytes) {
    if (decoder_.push(b, frame) == protocol::DecodeStatus::Frame) {
      stats_storage().decoder = decoder_.stats();
      on_frame(frame, now, out);
    }
  }
  stats_storage().decoder = decoder_.stats();
}

void BoardCore::receive_whole(const protocol::Frame& frame, timing::TimePoint now,
                              std::vector<protocol::Frame>& out) {
  decoder_.count_whole_frame();
  stats_storage().decoder = decoder_.stats();
  on_frame(frame, now, out);
}

bool BoardCore::accepts(const protocol::Frame& frame) const noexcept {
  const bool hello_to_any = std::holds_alternative<protocol::Hello>(frame.message) &&
                            frame.board_id == protocol::kHostBoardId;  // "who is there?"
  return frame.board_id == config_.board_id || frame.board_id == protocol::kBroadcastBoardId ||
         hello_to_any;
}

void BoardCore::on_arm(bool armed, timing::TimePoint now) {
  armed_ = armed;
  watchdog_active_ = false;
  watchdog_deadline_.reset();
  if (armed_) watchdog_deadline_ = now + config_.watchdog_timeout;  // Arm feeds it
  forget_command(now);  // no stale command on re-arm
}

void BoardCore::on_frame(const protocol::Frame& frame, timing::TimePoint now,
                         std::vector<protocol::Frame>& out) {
  advance_to(now);
  if (!accepts(frame)) {
    ++stats_storage().frames_ignored;
    return;
  }
  ++stats_storage().frames_rx;
  if (!talking_) {
    talking_ = true;
    if (status_period_.count() > 0) next_status_ = now + status_period_;
    if (report_period_.count() > 0) next_report_ = now + report_period_;
  }
  std::visit(
      [&](const auto& message) {
        using T = std::decay_t<decltype(message)>;
        if constexpr (std::is_same_v<T, protocol::Hello>) {
          send(hello(), now, out);
        } else if constexpr (std::is_same_v<T, protocol::Heartbeat>) {
          const auto uptime_ms =
              std::chrono::duration_cast<std::chrono::milliseconds>(now - power_on_);
          send(protocol::Heartbeat{.uptime_ms = static_cast<std::uint32_t>(uptime_ms.count())}, now,
               out);
        } else if constexpr (std::is_same_v<T, protocol::Arm>) {
          on_arm(message.armed, now);
          send_board_status(now, out);  // the host sees the armed flag at once
        } else {
          on_board_message(frame, now, out);
        }
      },
      frame.message);
}

void BoardCore::tick(timing::TimePoint now, std::vector<protocol::Frame>& out) {
  advance_to(now);
  if (!talking_) return;
  if (next_status_ && now >= *next_status_) send_board_status(now, out);
  if (next_report_ && now >= *next_report_) send_report(now, out);
}

std::optional<timing::TimePoint> BoardCore::next_deadline() const noexcept {
  std::optional<timing::TimePoint> next;
  const auto consider = [&next](const std::optional<timing::TimePoint>& t) {
    if (t && (!next || *t < *next)) next = t;
  };
  if (armed_ && !watchdog_active_) consider(watchdog_deadline_);
  if (talking_) {
    consider(next_status_);
    consider(next_report_);
  }
  return next;
}

void BoardCore::host_lost(timing::TimePoint now) {
  advance_to(now);
  armed_ = false;
  watchdog_active_ = false;
  watchdog_deadline_.reset();
  talking_ = false;
  next_status_.reset();
  next_report_.reset();
  session_start_.reset();
  forget_command(now);
}

}  // namespace hilstation::daemon
