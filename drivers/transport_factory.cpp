#include "drivers/transport_factory.hpp"

#include "drivers/serial_transport.hpp"
#include "drivers/tcp_transport.hpp"
#include "drivers/tty_transport.hpp"

namespace hilstation::drivers {

std::unique_ptr<Transport> open_transport(const LinkConfig& config, boost::asio::io_context& io,
                                          spdlog::logger& logger, TransportOptions options) {
  if (const auto* serial = std::get_if<SerialLink>(&config)) {
    auto transport = std::make_unique<SerialTransport>(io, logger, options);
    transport->open(*serial);
    return transport;
  }
  if (const auto* pty = std::get_if<PtyLink>(&config)) {
    auto transport = std::make_unique<TtyTransport>(io, logger, options);
    transport->open(*pty);
    return transport;
  }
  if (const auto* tcp = std::get_if<TcpLink>(&config)) {
    auto transport = std::make_unique<TcpTransport>(io, logger, options);
    transport->open(*tcp);
    return transport;
  }
  throw TransportOpenError(OpenErrorKind::Unsupported, "loop:",
                           "loop: is an in-process link; the session creates both ends with "
                           "LoopbackTransport::make_pair");
}

}  // namespace hilstation::drivers
