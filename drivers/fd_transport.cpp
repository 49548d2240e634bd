#include "drivers/fd_transport.hpp"

#include <sys/file.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cassert>
#include <cerrno>
#include <utility>

#include "drivers/fd_stream.hpp"

namespace hilstation::drivers {

FdTransport::FdTransport(boost::asio::io_context& io, spdlog::logger& logger,
                         TransportOptions options)
    : io_(io), logger_(logger), options_(options) {}

FdTransport::~FdTransport() { FdTransport::close(); }

void FdTransport::set_receive_handler(ReceiveHandler handler) { on_receive_ = std::move(handler); }

void FdTransport::set_error_handler(ErrorHandler handler) { on_error_ = std::move(handler); }

void FdTransport::adopt(int fd, std::string name, std::function<void(int)> before_close) {
  close();
  name_ = std::move(name);
  stream_ = detail::FdStream::create(io_, logger_, name_, fd, options_.tx_buffer_bytes,
                                     std::move(before_close));
}

void FdTransport::start() {
  assert(stream_ && "start() before open()");
  if (stream_) stream_->start(on_receive_, on_error_);
}

SendStatus FdTransport::send(std::span<const std::byte> bytes) noexcept {
  if (!stream_) return SendStatus::Error;
  return stream_->send(bytes);
}

void FdTransport::close() {
  if (!stream_) return;
  stream_->close();
  const TransportCounters last = stream_->counters();
  previous_.bytes_tx += last.bytes_tx;
  previous_.bytes_rx += last.bytes_rx;
  previous_.send_retries += last.send_retries;
  previous_.send_errors += last.send_errors;
  stream_.reset();  // pending handlers keep the engine alive until they have run
}

bool FdTransport::is_open() const noexcept { return stream_ && stream_->is_open(); }

std::size_t FdTransport::tx_pending_bytes() const noexcept {
  return stream_ ? stream_->tx_pending_bytes() : 0;
}

TransportCounters FdTransport::counters() const noexcept {
  TransportCounters total = previous_;
  if (stream_) {
    const TransportCounters now = stream_->counters();
    total.bytes_tx += now.bytes_tx;
    total.bytes_rx += now.bytes_rx;
    total.send_retries += now.send_retries;
    total.send_errors += now.send_errors;
  }
  return total;
}

namespace detail {

void acquire_exclusive(int fd, const std::string& device) {
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int error = errno;
    if (error == EWOULDBLOCK) {
      throw TransportOpenError(OpenErrorKind::Busy, device,
                               device +
                                   ": cannot open: port busy (another process holds it open "
                                   "and locked; close the other program or hilstation)");
    }
    // Some filesystems refuse flock; TIOCEXCL below still protects the port.
  }
  if (::ioctl(fd, TIOCEXCL) != 0 && errno == EBUSY) {
    throw open_error_from_errno(device, "cannot take exclusive access", EBUSY);
  }
}

void release_exclusive(int fd) noexcept { (void)::ioctl(fd, TIOCNXCL); }

}  // namespace detail
}  // namespace hilstation::drivers
