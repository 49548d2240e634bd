#pragma once
// A real serial port (the radio, a USB-serial adapter) through libserialport: lookup, open,
// configure (baud, 8N1, flow control), then the fd (sp_get_port_handle) is driven by Boost.Asio
// exactly as TtyTransport drives a pty. Open failures name the device and the cause: no such
// device, permission denied, port busy, unsupported baud rate, or "not a serial port" for a
// path libserialport does not know (a pty: use pty:PATH).

#include <spdlog/logger.h>
#include <boost/asio/io_context.hpp>

#include "drivers/fd_transport.hpp"
#include "drivers/link_config.hpp"

namespace hilstation::drivers {

class SerialTransport final : public FdTransport {
 public:
  SerialTransport(boost::asio::io_context& io, spdlog::logger& logger,
                  TransportOptions options = {});

  // Throws TransportOpenError (kind + message naming the device and the cause).
  void open(const SerialLink& link);
};

}  // namespace hilstation::drivers
