#pragma once
// A pty (the emulator's) or any other tty path, opened as a raw termios fd and driven by
// Boost.Asio. libserialport cannot open ptys (design.md §6), hence this second transport.
//
// open(): open(O_RDWR | O_NOCTTY | O_NONBLOCK), flock + TIOCEXCL (a second opener gets "port
// busy"), cfmakeraw, 8N1, CLOCAL | CREAD, flow control, and the baud rate when one is given (a
// pty accepts and ignores it; a rate outside the termios table is refused as unsupported).
// When the other end of a pty closes, the read fails (EIO or EOF): the error handler gets
// DeviceGone once, reading stops, the transport reports !is_open().

#include <spdlog/logger.h>
#include <boost/asio/io_context.hpp>

#include "drivers/fd_transport.hpp"
#include "drivers/link_config.hpp"

namespace hilstation::drivers {

class TtyTransport final : public FdTransport {
 public:
  TtyTransport(boost::asio::io_context& io, spdlog::logger& logger, TransportOptions options = {});

  // Throws TransportOpenError (kind + message naming the path and the cause).
  void open(const PtyLink& link);
};

namespace detail {
// The termios speed constant for a baud rate, or 0 (B0) when termios has none for it.
[[nodiscard]] unsigned int termios_speed(std::uint32_t baud_rate_Bd) noexcept;
}  // namespace detail

}  // namespace hilstation::drivers
