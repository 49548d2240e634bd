#pragma once
// `--udp HOST:PORT`: one flat JSON object per telemetry row to PlotJuggler's UDP server (JSON
// protocol; timestamp field "t", session seconds), e.g. {"t": 12.34, "attitude.euler_x_deg":
// 0.012, ...}. Sent without waiting from the recorder thread; a datagram the socket does not take
// is dropped (counted), never retried.

#include <atomic>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "daemon/session/live_session.hpp"

namespace hilstation::daemon {

class UdpFeed final : public LiveSink {
 public:
  // Throws std::invalid_argument when HOST:PORT is not an address and port, std::runtime_error
  // when no socket can be opened.
  UdpFeed(const std::string& host_port, const std::vector<LivePoint>& points);
  ~UdpFeed() override;

  void on_sample(double t_s, std::span<const double> values) override;
  void on_event(double, std::string_view) override {}

  [[nodiscard]] std::uint64_t sent() const noexcept { return sent_; }
  [[nodiscard]] std::uint64_t dropped() const noexcept { return dropped_; }

 private:
  class Socket;
  std::unique_ptr<Socket> socket_;
  std::vector<std::string> keys_;
  std::string buffer_;
  std::atomic<std::uint64_t> sent_{0};
  std::atomic<std::uint64_t> dropped_{0};
};

}  // namespace hilstation::daemon
