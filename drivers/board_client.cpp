#include "drivers/board_client.hpp"

#include <stdexcept>
#include <utility>

namespace hilstation::drivers {
namespace {

constexpr std::array<std::uint8_t, 3> kHostVersion{0, 1, 0};

}  // namespace

BoardClient::BoardClient(FramedLink& link, timing::Clock& clock, std::uint8_t board_id,
                         protocol::BoardKind kind, int channel_count, const char* channel_noun,
                         spdlog::logger& logger)
    : link_(link),
      clock_(clock),
      board_id_(board_id),
      kind_(kind),
      channel_count_(channel_count),
      channel_noun_(channel_noun),
      logger_(logger) {
  link_.set_frame_handler([this](const protocol::Frame& frame) { on_frame(frame); });
  link_.set_error_handler([this](const TransportError& error) {
    if (link_failed_.load()) return;
    link_error_ = error.message;
    link_failed_.store(true);
    state_.store(BoardState::Failed);
  });
}

std::int64_t BoardClient::now_ns() const noexcept {
  return clock_.now().time_since_epoch().count();
}

void BoardClient::pause(std::chrono::milliseconds step) const noexcept {
  clock_.sleep_until(clock_.now() + step);
}

std::string BoardClient::link_error() const {
  return link_failed_.load() ? link_error_ : std::string();
}

std::string BoardClient::kind_name() const {
  return std::string(protocol::board_kind_name(kind_)) + " board";
}

SendStatus BoardClient::send(protocol::Message message) noexcept {
  const protocol::Frame frame{
      .board_id = board_id_, .seq = next_seq_.fetch_add(1), .message = std::move(message)};
  return link_.send(frame);
}

SendStatus BoardClient::send_command(protocol::Message command) noexcept {
  const std::uint16_t seq = next_seq_.fetch_add(1);
  const std::size_t slot = seq % kRttSlots;
  sent_seq_[slot].store(seq, std::memory_order_relaxed);
  sent_ns_[slot].store(now_ns(), std::memory_order_release);
  last_cmd_seq_.store(seq, std::memory_order_relaxed);
  return link_.send(protocol::Frame{.board_id = board_id_, .seq = seq, .message = std::move(command)});
}

void BoardClient::note_ack(std::uint16_t ack_seq, std::int64_t t_rx_ns) noexcept {
  const std::size_t slot = ack_seq % kRttSlots;
  if (sent_seq_[slot].load(std::memory_order_relaxed) != ack_seq) return;
  const std::int64_t sent = sent_ns_[slot].exchange(0, std::memory_order_acquire);
  if (sent > 0) link_.recorder().record_rtt(std::chrono::nanoseconds(t_rx_ns - sent));
}

void BoardClient::check_hello(const protocol::Hello& h) const {
  if (h.board_kind != kind_) {
    throw std::runtime_error("board " + std::to_string(board_id_) + " is a " +
                             std::string(protocol::board_kind_name(h.board_kind)) +
                             " board, not a " + kind_name());
  }
  if (h.channel_count != channel_count_) {
    throw std::runtime_error(kind_name() + " reports " + std::to_string(h.channel_count) + " " +
                             channel_noun_ + ", the session is configured for " +
                             std::to_string(channel_count_));
  }
}

BoardInfo BoardClient::configure(std::chrono::milliseconds timeout) {
  link_.start();
  const auto deadline = clock_.now() + timeout;
  const protocol::Hello host_hello{.board_kind = protocol::BoardKind::Host,
                                   .channel_count = 0,
                                   .firmware_version = kHostVersion};
  auto next_hello = clock_.now();
  while (clock_.now() < deadline) {
    if (link_failed_.load()) {
      throw std::runtime_error(kind_name() + " link failed during the hello exchange: " +
                               link_error());
    }
    if (const auto stats = link_.stats(); stats.version_mismatches > 0) {
      const auto peer = link_.peer_version();
      throw std::runtime_error(
          kind_name() + " speaks protocol version " + (peer ? std::to_string(*peer) : "?") +
          ", this daemon speaks version " + std::to_string(protocol::kProtocolVersion) +
          ": update the firmware or the daemon");
    }
    if (const auto hello = hello_.try_get()) {
      const protocol::Hello& h = hello->value;
      check_hello(h);
      state_.store(BoardState::Inactive);
      logger_.info("{} {} answered: {} {}, firmware {}.{}.{}", kind_name(), board_id_,
                   h.channel_count, channel_noun_, h.firmware_version[0], h.firmware_version[1],
                   h.firmware_version[2]);
      return BoardInfo{.channel_count = h.channel_count, .firmware_version = h.firmware_version};
    }
    if (clock_.now() >= next_hello) {
      (void)send(host_hello);
      next_hello += std::chrono::milliseconds(250);
    }
    pause(std::chrono::milliseconds(5));
  }
  state_.store(BoardState::Failed);
  const auto stats = link_.stats();
  throw std::runtime_error("no hello from " + kind_name() + " " + std::to_string(board_id_) +
                           " within " + std::to_string(timeout.count()) +
                           " ms (bytes received: " + std::to_string(stats.bytes_rx) +
                           ", CRC errors: " + std::to_string(stats.crc_errors) + ")");
}

void BoardClient::activate(std::chrono::milliseconds timeout) {
  if (state_.load() != BoardState::Inactive) return;
  const auto start = clock_.now();
  const std::uint64_t status_before = board_status_.generation();
  auto next_arm = start;
  while (clock_.now() - start < timeout && !link_failed_.load()) {
    if (clock_.now() >= next_arm) {
      (void)send(protocol::Arm{.armed = true});
      next_arm += std::chrono::milliseconds(100);
    }
    if (const auto status = board_status_.try_get();
        status && status->generation != status_before &&
        (status->value.flags & protocol::board_flag::kArmed) != 0) {
      BoardState expected = BoardState::Inactive;
      state_.compare_exchange_strong(expected, BoardState::Active);
      return;
    }
    pause(std::chrono::milliseconds(2));
  }
  throw std::runtime_error(kind_name() + " " + std::to_string(board_id_) +
                           " did not confirm arming within " + std::to_string(timeout.count()) +
                           " ms (no board_status with the armed flag)" +
                           (link_failed_.load() ? ": " + link_error() : std::string()));
}

DeactivateResult BoardClient::deactivate(std::chrono::milliseconds timeout) {
  DeactivateResult result;
  if (state_.load() != BoardState::Active) return result;
  const auto start = clock_.now();
  std::optional<std::uint16_t> first_safe_seq;
  auto next_send = start;
  while (clock_.now() - start < timeout && !link_failed_.load()) {
    if (clock_.now() >= next_send) {
      (void)send_safe_command();
      if (!first_safe_seq) first_safe_seq = last_cmd_seq_.load();
      next_send += std::chrono::milliseconds(20);
    }
    // Every command since first_safe_seq is a safe command, so a report acknowledging any of
    // them proves the board applied it.
    if (first_safe_seq && safe_acknowledged(*first_safe_seq)) {
      result.acknowledged = true;
      break;
    }
    pause(std::chrono::milliseconds(2));
  }
  (void)send(protocol::Arm{.armed = false});
  result.waited = std::chrono::duration_cast<std::chrono::milliseconds>(
      clock_.now() - start);
  BoardState expected = BoardState::Active;
  state_.compare_exchange_strong(expected, BoardState::Inactive);
  return result;
}

std::optional<protocol::BoardStatus> BoardClient::latest_board_status() const noexcept {
  const auto status = board_status_.try_get();
  if (!status) return std::nullopt;
  return status->value;
}

void BoardClient::on_frame(const protocol::Frame& frame) {
  if (frame.board_id != board_id_) return;
  if (const auto* status = std::get_if<protocol::BoardStatus>(&frame.message)) {
    board_status_.set(*status);
  } else if (const auto* hello = std::get_if<protocol::Hello>(&frame.message)) {
    hello_.set(*hello);
  } else {
    on_board_frame(frame, now_ns());
  }
}

}  // namespace hilstation::drivers
