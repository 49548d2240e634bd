#pragma once
// A TCP byte stream to a remote emulator (`tcp:HOST:PORT`). The connected socket is driven by
// the same Asio engine as the tty transports; TCP_NODELAY is set because a control frame must not
// wait for Nagle. The peer closing the connection is reported as DeviceGone.

#include <chrono>

#include <spdlog/logger.h>
#include <boost/asio/io_context.hpp>

#include "drivers/fd_transport.hpp"
#include "drivers/link_config.hpp"

namespace hilstation::drivers {

class TcpTransport final : public FdTransport {
 public:
  TcpTransport(boost::asio::io_context& io, spdlog::logger& logger, TransportOptions options = {});

  // Resolves and connects (blocking, at startup, bounded by connect_timeout). Throws
  // TransportOpenError naming host:port and the cause (refused, unreachable, timed out).
  void open(const TcpLink& link,
            std::chrono::milliseconds connect_timeout = std::chrono::seconds(5));
};

}  // namespace hilstation::drivers
