#pragma once
// Internal base of SerialTransport and TtyTransport: a Transport over one tty file descriptor,
// driven by detail::FdStream. Subclasses acquire and configure the fd in their open().

#include <cstddef>
#include <functional>
#include <memory>
#include <string>

#include <spdlog/logger.h>
#include <boost/asio/io_context.hpp>

#include "drivers/transport.hpp"

namespace hilstation::drivers {

namespace detail {
class FdStream;
}

struct TransportOptions {
  std::size_t tx_buffer_bytes = 64 * 1024;  // transmit ring; send() answers Retry when full
};

class FdTransport : public Transport {
 public:
  ~FdTransport() override;

  void set_receive_handler(ReceiveHandler handler) override;
  void set_error_handler(ErrorHandler handler) override;
  void start() override;
  SendStatus send(std::span<const std::byte> bytes) noexcept override;
  void close() override;
  [[nodiscard]] bool is_open() const noexcept override;
  [[nodiscard]] std::size_t tx_pending_bytes() const noexcept override;
  [[nodiscard]] TransportCounters counters() const noexcept override;
  [[nodiscard]] std::string_view name() const noexcept override { return name_; }

 protected:
  FdTransport(boost::asio::io_context& io, spdlog::logger& logger, TransportOptions options);

  // Hands a configured fd to the Asio engine (takes ownership). Closes any previous stream.
  void adopt(int fd, std::string name, std::function<void(int)> before_close);

  boost::asio::io_context& io_;
  spdlog::logger& logger_;

 private:
  TransportOptions options_;
  std::string name_;
  ReceiveHandler on_receive_;
  ErrorHandler on_error_;
  std::shared_ptr<detail::FdStream> stream_;
  TransportCounters previous_;  // counters of streams closed by a re-open
};

namespace detail {
// Shared open-time helpers for tty fds (throw TransportOpenError naming `device`).
// Takes an advisory flock and sets TIOCEXCL, so a second opener gets "port busy".
void acquire_exclusive(int fd, const std::string& device);
// Undoes TIOCEXCL; passed as before_close.
void release_exclusive(int fd) noexcept;
}  // namespace detail

}  // namespace hilstation::drivers
