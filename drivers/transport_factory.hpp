#pragma once
// Opens the transport a LinkConfig names (serial:, pty: or tcp:). Throws TransportOpenError
// with a message naming the device and the cause. loop: links are in-process pairs: make them
// with LoopbackTransport::make_pair (asking this function for one is OpenErrorKind::Unsupported).

#include <memory>

#include <spdlog/logger.h>
#include <boost/asio/io_context.hpp>

#include "drivers/fd_transport.hpp"
#include "drivers/link_config.hpp"
#include "drivers/transport.hpp"

namespace hilstation::drivers {

[[nodiscard]] std::unique_ptr<Transport> open_transport(const LinkConfig& config,
                                                        boost::asio::io_context& io,
                                                        spdlog::logger& logger,
                                                        TransportOptions options = {});

}  // namespace hilstation::drivers
