#include "drivers/tty_transport.hpp"

#include <fcntl.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <string>
#include <utility>

namespace hilstation::drivers {
namespace {

// Closes the fd unless released (open() may throw half-way).
class FdGuard {
 public:
  explicit FdGuard(int fd) noexcept : fd_(fd) {}
  FdGuard(const FdGuard&) = delete;
  FdGuard& operator=(const FdGuard&) = delete;
  ~FdGuard() {
    if (fd_ >= 0) {
      detail::release_exclusive(fd_);
      ::close(fd_);
    }
  }
  [[nodiscard]] int get() const noexcept { return fd_; }
  int release() noexcept { return std::exchange(fd_, -1); }

 private:
  int fd_;
};

}  // namespace

namespace detail {

unsigned int termios_speed(std::uint32_t baud_rate_Bd) noexcept {
  switch (baud_rate_Bd) {
    case 50:
      return B50;
    case 75:
      return B75;
    case 110:
      return B110;
    case 134:
      return B134;
    case 150:
      return B150;
    case 200:
      return B200;
    case 300:
      return B300;
    case 600:
      return B600;
    case 1200:
      return B1200;
    case 1800:
      return B1800;
    case 2400:
      return B2400;
    case 4800:
      return B4800;
    case 9600:
      return B9600;
    case 19200:
      return B19200;
    case 38400:
      return B38400;
    case 57600:
      return B57600;
    case 115200:
      return B115200;
    case 230400:
      return B230400;
    case 460800:
      return B460800;
    case 500000:
      return B500000;
    case 576000:
      return B576000;
    case 921600:
      return B921600;
    case 1000000:
      return B1000000;
    case 1152000:
      return B1152000;
    case 1500000:
      return B1500000;
    case 2000000:
      return B2000000;
    case 2500000:
      return B2500000;
    case 3000000:
      return B3000000;
    case 3500000:
      return B3500000;
    case 4000000:
      return B4000000;
    default:
      return B0;
  }
}

}  // namespace detail

TtyTransport::TtyTransport(boost::asio::io_context& io, spdlog::logger& logger,
                           TransportOptions options)
    : FdTransport(io, logger, options) {}

void TtyTransport::open(const PtyLink& link) {
  const std::string& path = link.path;
  FdGuard fd(::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC));
  if (fd.get() < 0) throw open_error_from_errno(path, "cannot open tty", errno);
  if (!::isatty(fd.get())) {
    throw TransportOpenError(OpenErrorKind::NotATty, path,
                             path +
                                 ": cannot open tty: not a terminal device (a link needs a "
                                 "serial port or a pty)");
  }
  detail::acquire_exclusive(fd.get(), path);

  termios tio{};
  if (::tcgetattr(fd.get(), &tio) != 0) throw open_error_from_errno(path, "tcgetattr", errno);
  ::cfmakeraw(&tio);  // no echo, no line discipline, no CR/LF translation, CS8, no parity
  tio.c_cflag |= CLOCAL | CREAD;
  tio.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | PARENB | CRTSCTS);  // 8N1
  tio.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  if (link.flow_control == FlowControl::RtsCts) tio.c_cflag |= CRTSCTS;
  if (link.flow_control == FlowControl::XonXoff) tio.c_iflag |= IXON | IXOFF;
  tio.c_cc[VMIN] = 1;
  tio.c_cc[VTIME] = 0;
  if (link.baud_rate_Bd) {
    const speed_t speed = detail::termios_speed(*link.baud_rate_Bd);
    if (speed == B0) {
      throw TransportOpenError(
          OpenErrorKind::UnsupportedBaud, path,
          path + ": unsupported baud rate " + std::to_string(*link.baud_rate_Bd) +
              " (a tty link takes a standard termios rate such as 9600, 57600, 115200)");
    }
    ::cfsetispeed(&tio, speed);
    ::cfsetospeed(&tio, speed);
  }
  if (::tcsetattr(fd.get(), TCSANOW, &tio) != 0) {
    const int error = errno;
    if (error == EINVAL && link.baud_rate_Bd) {
      throw TransportOpenError(OpenErrorKind::UnsupportedBaud, path,
                               path + ": unsupported baud rate " +
                                   std::to_string(*link.baud_rate_Bd) + " (refused by the device)");
    }
    throw open_error_from_errno(path, "cannot configure tty", error);
  }
  if (link.baud_rate_Bd) {
    termios check{};
    if (::tcgetattr(fd.get(), &check) == 0 &&
        ::cfgetospeed(&check) != detail::termios_speed(*link.baud_rate_Bd)) {
      throw TransportOpenError(OpenErrorKind::UnsupportedBaud, path,
                               path + ": unsupported baud rate " +
                                   std::to_string(*link.baud_rate_Bd) +
                                   " (the device did not accept it)");
    }
  }
  const int owned = fd.release();
  adopt(owned, "pty:" + path, &detail::release_exclusive);
  logger_.info("pty:{}: open (raw termios{}{})", path,
               link.baud_rate_Bd ? ", " + std::to_string(*link.baud_rate_Bd) + " Bd" : "",
               link.flow_control != FlowControl::None
                   ? ", flow " + std::string(flow_control_name(link.flow_control))
                   : "");
}

}  // namespace hilstation::drivers
