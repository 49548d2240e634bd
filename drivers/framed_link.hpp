#pragma once
// The host side of the wire protocol on one transport, below any board logic: encodes and sends
// frames, decodes received bytes into frames, keeps LinkStats. Board clients build on it.
//
// Threads: send() from any thread (encodes on the caller's stack, allocation-free); the frame and
// error handlers run on the I/O thread; stats() from anywhere. Install handlers before start().

#include <atomic>
#include <functional>
#include <optional>

#include <spdlog/logger.h>

#include "drivers/link_stats.hpp"
#include "drivers/transport.hpp"
#include "protocol/frame_decoder.hpp"
#include "protocol/messages.hpp"

namespace hilstation::drivers {

class FramedLink {
 public:
  using FrameHandler = std::function<void(const protocol::Frame&)>;

  // Installs itself as the transport's receive and error handler. `transport` must outlive it.
  FramedLink(Transport& transport, spdlog::logger& logger);
  FramedLink(const FramedLink&) = delete;
  FramedLink& operator=(const FramedLink&) = delete;

  void set_frame_handler(FrameHandler handler) { on_frame_ = std::move(handler); }
  void set_error_handler(Transport::ErrorHandler handler) { on_error_ = std::move(handler); }
  void start() { transport_.start(); }

  // Encodes and queues one frame. A frame the encoder refuses (NaN, bad channel count) is never
  // sent: Error, counted in tx_refused, like a frame the transport refused.
  SendStatus send(const protocol::Frame& frame) noexcept;

  [[nodiscard]] LinkStats stats() const noexcept { return stats_.snapshot(); }
  // Protocol version of the last frame the decoder refused for its version, if any.
  [[nodiscard]] std::optional<std::uint8_t> peer_version() const noexcept {
    const int v = peer_version_.load(std::memory_order_relaxed);
    return v < 0 ? std::nullopt : std::optional<std::uint8_t>(static_cast<std::uint8_t>(v));
  }
  // For the board client's record_rtt() (I/O thread).
  [[nodiscard]] LinkStatsRecorder& recorder() noexcept { return stats_; }
  [[nodiscard]] Transport& transport() noexcept { return transport_; }

 private:
  void on_bytes(std::span<const std::byte> bytes);

  Transport& transport_;
  spdlog::logger& logger_;
  protocol::FrameDecoder decoder_;  // I/O thread only
  LinkStatsRecorder stats_;
  std::atomic<int> peer_version_{-1};
  FrameHandler on_frame_;
  Transport::ErrorHandler on_error_;
};

}  // namespace hilstation::drivers
