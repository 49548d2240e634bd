#include "drivers/wheel_board_client.hpp"

#include <cmath>
#include <ctime>
#include <stdexcept>
#include <thread>

namespace hilstation::drivers {

namespace {

std::int64_t monotonic_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

constexpr std::array<std::uint8_t, 3> kHostVersion{0, 1, 0};

}  // namespace

WheelBoardClient::WheelBoardClient(FramedLink& link, std::uint8_t board_id, int wheel_count,
                                   spdlog::logger& logger)
    : link_(link), board_id_(board_id), wheel_count_(wheel_count), logger_(logger) {
  link_.set_frame_handler([this](const protocol::Frame& frame) { on_frame(frame); });
  link_.set_error_handler([this](const TransportError& error) {
    if (link_failed_.load()) return;
    link_error_ = error.message;
    link_failed_.store(true);
    state_.store(BoardState::Failed);
  });
}

std::string WheelBoardClient::link_error() const {
  return link_failed_.load() ? link_error_ : std::string();
}

SendStatus WheelBoardClient::send(protocol::Message message) noexcept {
  const protocol::Frame frame{
      .board_id = board_id_, .seq = next_seq_.fetch_add(1), .message = std::move(message)};
  return link_.send(frame);
}

BoardInfo WheelBoardClient::configure(std::chrono::milliseconds timeout) {
  link_.start();
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  const protocol::Hello host_hello{.board_kind = protocol::BoardKind::Host,
                                   .channel_count = 0,
                                   .firmware_version = kHostVersion};
  auto next_hello = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() < deadline) {
    if (link_failed_.load()) {
      throw std::runtime_error("wheel board link failed during the hello exchange: " +
                               link_error());
    }
    if (const auto stats = link_.stats(); stats.version_mismatches > 0) {
      const auto peer = link_.peer_version();
      throw std::runtime_error(
          "wheel board speaks protocol version " + (peer ? std::to_string(*peer) : "?") +
          ", this daemon speaks version " + std::to_string(protocol::kProtocolVersion) +
          ": update the firmware or the daemon");
    }
    if (const auto hello = hello_.try_get()) {
      const protocol::Hello& h = hello->value;
      if (h.board_kind != protocol::BoardKind::WheelBoard) {
        throw std::runtime_error("board " + std::to_string(board_id_) + " is a " +
                                 std::string(protocol::board_kind_name(h.board_kind)) +
                                 " board, not a wheel board");
      }
      if (h.channel_count != wheel_count_) {
        throw std::runtime_error("wheel board reports " + std::to_string(h.channel_count) +
                                 " wheels, the session is configured for " +
                                 std::to_string(wheel_count_));
      }
      state_.store(BoardState::Inactive);
      logger_.info("wheel board {} answered: {} wheels, firmware {}.{}.{}", board_id_,
                   h.channel_count, h.firmware_version[0], h.firmware_version[1],
                   h.firmware_version[2]);
      return BoardInfo{.channel_count = h.channel_count, .firmware_version = h.firmware_version};
    }
    if (std::chrono::steady_clock::now() >= next_hello) {
      (void)send(host_hello);
      next_hello += std::chrono::milliseconds(250);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  state_.store(BoardState::Failed);
  const auto stats = link_.stats();
  throw std::runtime_error("no hello from wheel board " + std::to_string(board_id_) + " within " +
                           std::to_string(timeout.count()) +
                           " ms (bytes received: " + std::to_string(stats.bytes_rx) +
                           ", CRC errors: " + std::to_string(stats.crc_errors) + ")");
}

void WheelBoardClient::activate(std::chrono::milliseconds timeout) {
  if (state_.load() != BoardState::Inactive) return;
  const auto start = std::chrono::steady_clock::now();
  const std::uint64_t status_before = board_status_.generation();
  auto next_arm = start;
  while (std::chrono::steady_clock::now() - start < timeout && !link_failed_.load()) {
    if (std::chrono::steady_clock::now() >= next_arm) {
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
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  throw std::runtime_error("wheel board " + std::to_string(board_id_) +
                           " did not confirm arming within " + std::to_string(timeout.count()) +
                           " ms (no board_status with the armed flag)" +
                           (link_failed_.load() ? ": " + link_error() : std::string()));
}

SendStatus WheelBoardClient::command_voltages(std::span<const double> voltage_V) noexcept {
  if (state_.load(std::memory_order_relaxed) != BoardState::Active) return SendStatus::Error;
  protocol::WheelVoltage command;
  command.wheel_count = static_cast<std::uint8_t>(wheel_count_);
  for (int i = 0; i < wheel_count_; ++i) {
    const double v = i < static_cast<int>(voltage_V.size()) ? voltage_V[i] : 0.0;
    if (std::isfinite(v)) {
      command.voltage_V[i] = static_cast<float>(v);
    } else {
      non_finite_.fetch_add(1, std::memory_order_relaxed);
    }
  }
  const std::uint16_t seq = next_seq_.fetch_add(1);
  const std::size_t slot = seq % kRttSlots;
  sent_seq_[slot].store(seq, std::memory_order_relaxed);
  sent_ns_[slot].store(monotonic_ns(), std::memory_order_release);
  last_cmd_seq_.store(seq, std::memory_order_relaxed);
  return link_.send(protocol::Frame{.board_id = board_id_, .seq = seq, .message = command});
}

DeactivateResult WheelBoardClient::deactivate(std::chrono::milliseconds timeout) {
  DeactivateResult result;
  if (state_.load() != BoardState::Active) return result;
  const auto start = std::chrono::steady_clock::now();
  const std::array<double, protocol::kMaxWheels> zero{};
  std::optional<std::uint16_t> first_zero_seq;
  auto next_send = start;
  while (std::chrono::steady_clock::now() - start < timeout && !link_failed_.load()) {
    if (std::chrono::steady_clock::now() >= next_send) {
      (void)command_voltages(zero);
      if (!first_zero_seq) first_zero_seq = last_cmd_seq_.load();
      next_send += std::chrono::milliseconds(20);
    }
    // Every command since first_zero_seq is a zero command, so a report acknowledging any of
    // them (sequence arithmetic modulo 2^16) proves the board applied 0 V.
    if (const auto report = reports_.try_get();
        report && first_zero_seq &&
        static_cast<std::int16_t>(report->value.ack_seq - *first_zero_seq) >= 0) {
      result.acknowledged = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  (void)send(protocol::Arm{.armed = false});
  result.waited = std::chrono::duration_cast<std::chrono::milliseconds>(
      std::chrono::steady_clock::now() - start);
  BoardState expected = BoardState::Active;
  state_.compare_exchange_strong(expected, BoardState::Inactive);
  return result;
}

std::optional<protocol::BoardStatus> WheelBoardClient::latest_board_status() const noexcept {
  const auto status = board_status_.try_get();
  if (!status) return std::nullopt;
  return status->value;
}

void WheelBoardClient::on_frame(const protocol::Frame& frame) {
  if (frame.board_id != board_id_) return;
  if (const auto* speed = std::get_if<protocol::WheelSpeed>(&frame.message)) {
    WheelReport report{.wheel_count = speed->wheel_count,
                       .speed_rad_s = speed->speed_rad_s,
                       .status = speed->status,
                       .ack_seq = speed->ack_seq,
                       .t_rx_ns = monotonic_ns()};
    const std::size_t slot = speed->ack_seq % kRttSlots;
    if (sent_seq_[slot].load(std::memory_order_relaxed) == speed->ack_seq) {
      const std::int64_t sent = sent_ns_[slot].exchange(0, std::memory_order_acquire);
      if (sent > 0) link_.recorder().record_rtt(std::chrono::nanoseconds(report.t_rx_ns - sent));
    }
    if (speed->wheel_count == wheel_count_) reports_.set(report);
  } else if (const auto* status = std::get_if<protocol::BoardStatus>(&frame.message)) {
    board_status_.set(*status);
  } else if (const auto* hello = std::get_if<protocol::Hello>(&frame.message)) {
    hello_.set(*hello);
  }
}

}  // namespace hilstation::drivers
