#include "drivers/tcp_transport.hpp"

#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

namespace hilstation::drivers {
namespace {

// Connects one address with a deadline; returns the fd or -1 with errno set.
int connect_with_timeout(const addrinfo& address, std::chrono::milliseconds timeout) {
  const int fd = ::socket(address.ai_family, address.ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC,
                          address.ai_protocol);
  if (fd < 0) return -1;
  if (::connect(fd, address.ai_addr, address.ai_addrlen) != 0) {
    if (errno != EINPROGRESS) {
      const int error = errno;
      ::close(fd);
      errno = error;
      return -1;
    }
    pollfd pfd{fd, POLLOUT, 0};
    int ready = 0;
    do {
      ready = ::poll(&pfd, 1, static_cast<int>(timeout.count()));
    } while (ready < 0 && errno == EINTR);
    int error = ETIMEDOUT;
    if (ready > 0) {
      socklen_t length = sizeof(error);
      if (::getsockopt(fd, SOL_SOCKET, SO_ERROR, &error, &length) != 0) error = errno;
    } else if (ready < 0) {
      error = errno;
    }
    if (error != 0) {
      ::close(fd);
      errno = error;
      return -1;
    }
  }
  return fd;
}

}  // namespace

TcpTransport::TcpTransport(boost::asio::io_context& io, spdlog::logger& logger,
                           TransportOptions options)
    : FdTransport(io, logger, options) {}

void TcpTransport::open(const TcpLink& link, std::chrono::milliseconds connect_timeout) {
  const std::string endpoint = link.host + ":" + std::to_string(link.port);
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* addresses = nullptr;
  const std::string port = std::to_string(link.port);
  if (const int status = ::getaddrinfo(link.host.c_str(), port.c_str(), &hints, &addresses);
      status != 0) {
    throw TransportOpenError(
        OpenErrorKind::NotFound, endpoint,
        "tcp:" + endpoint + ": cannot resolve host (" + ::gai_strerror(status) + ")");
  }
  int fd = -1;
  int last_error = ECONNREFUSED;
  for (const addrinfo* address = addresses; address != nullptr; address = address->ai_next) {
    fd = connect_with_timeout(*address, connect_timeout);
    if (fd >= 0) break;
    last_error = errno;
  }
  ::freeaddrinfo(addresses);
  if (fd < 0) {
    std::string hint;
    if (last_error == ECONNREFUSED) hint = "; is the emulator running and listening there?";
    throw TransportOpenError(
        OpenErrorKind::Other, endpoint,
        "tcp:" + endpoint + ": cannot connect (" + std::strerror(last_error) + ")" + hint);
  }
  const int one = 1;
  (void)::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
  adopt(fd, "tcp:" + endpoint, nullptr);
  logger_.info("tcp:{}: connected", endpoint);
}

}  // namespace hilstation::drivers
