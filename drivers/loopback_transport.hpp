#pragma once
// Two connected in-process transport ends (the `loop:` link) for unit and link-tier tests, in
// the spirit of an F Prime test harness: each end records every chunk it sent, and a test can
// inject bytes or a device failure as if they came from the wire.
//
// Bytes sent on one end reach the other end's receive handler, in order, on the io_context
// (through a strand, so any number of threads may run it). Bytes that arrive before start() are
// held and delivered after it. Closing one end does not notify the other; a peer's sends after
// that are accepted and dropped, as by a radio with nobody listening. Unlike the fd transports
// this harness allocates per send (it copies and records chunks): tests only.

#include <cstddef>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <boost/asio/io_context.hpp>

#include "drivers/transport.hpp"

namespace hilstation::drivers {

class LoopbackTransport final : public Transport {
 public:
  using Pair = std::pair<std::unique_ptr<LoopbackTransport>, std::unique_ptr<LoopbackTransport>>;
  // Both ends are open (not started) when returned.
  static Pair make_pair(boost::asio::io_context& io, std::string name_a = "loop:a",
                        std::string name_b = "loop:b");

  ~LoopbackTransport() override;

  void set_receive_handler(ReceiveHandler handler) override;
  void set_error_handler(ErrorHandler handler) override;
  void start() override;
  SendStatus send(std::span<const std::byte> bytes) noexcept override;
  void close() override;
  [[nodiscard]] bool is_open() const noexcept override;
  [[nodiscard]] std::size_t tx_pending_bytes() const noexcept override;
  [[nodiscard]] TransportCounters counters() const noexcept override;
  [[nodiscard]] std::string_view name() const noexcept override { return name_; }

  // --- harness side ---
  // Every chunk this end sent, in order (one entry per successful send()).
  [[nodiscard]] std::vector<std::vector<std::byte>> sent_chunks() const;
  // The same, concatenated.
  [[nodiscard]] std::vector<std::byte> sent_bytes() const;
  void clear_sent();
  // Delivers bytes to this end's receive handler as if the peer had sent them.
  void inject(std::span<const std::byte> bytes);
  // Reports DeviceGone through this end's error handler (on the io_context) and closes it.
  void simulate_device_gone();
  // While false, this end's sends are recorded and answered Ok but never delivered (a dead link).
  void set_delivery(bool deliver);

  struct Link;  // shared state of a pair (public only for the implementation)
  LoopbackTransport(std::shared_ptr<Link> link, int side, std::string name);

 private:
  std::shared_ptr<Link> link_;
  int side_;
  std::string name_;
};

}  // namespace hilstation::drivers
