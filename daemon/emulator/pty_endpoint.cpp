#include "daemon/emulator/pty_endpoint.hpp"

#include <fcntl.h>
#include <stdlib.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace hilstation::daemon {
namespace {

[[noreturn]] void fail(const std::string& what, int error) {
  throw std::runtime_error("cannot create the emulator pty: " + what + ": " + std::strerror(error));
}

}  // namespace

PtyEndpoint::PtyEndpoint() {
  master_ = ::posix_openpt(O_RDWR | O_NOCTTY);
  if (master_ < 0) fail("posix_openpt", errno);
  if (::grantpt(master_) != 0 || ::unlockpt(master_) != 0) {
    const int error = errno;
    ::close(master_);
    fail("grantpt/unlockpt", error);
  }
  char name[128];
  if (::ptsname_r(master_, name, sizeof(name)) != 0) {
    const int error = errno;
    ::close(master_);
    fail("ptsname_r", error);
  }
  slave_path_ = name;
  const int flags = ::fcntl(master_, F_GETFL);
  if (flags < 0 || ::fcntl(master_, F_SETFL, flags | O_NONBLOCK) != 0 ||
      ::fcntl(master_, F_SETFD, FD_CLOEXEC) != 0) {
    const int error = errno;
    ::close(master_);
    fail("fcntl on the master", error);
  }
  try {
    hold_slave();
  } catch (...) {
    ::close(master_);
    throw;
  }
}

PtyEndpoint::~PtyEndpoint() {
  release_slave();
  if (master_ >= 0) ::close(master_);
}

void PtyEndpoint::hold_slave() {
  if (slave_ >= 0) return;
  const int fd = ::open(slave_path_.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) fail("open " + slave_path_, errno);
  termios tio{};
  if (::tcgetattr(fd, &tio) != 0) {
    const int error = errno;
    ::close(fd);
    fail("tcgetattr " + slave_path_, error);
  }
  ::cfmakeraw(&tio);  // no echo of the host's bytes back to it, no CR/LF translation
  tio.c_cflag |= CLOCAL | CREAD;
  if (::tcsetattr(fd, TCSANOW, &tio) != 0) {
    const int error = errno;
    ::close(fd);
    fail("tcsetattr " + slave_path_, error);
  }
  ::tcflush(fd, TCIOFLUSH);  // nothing stale from a previous host
  slave_ = fd;
}

void PtyEndpoint::release_slave() noexcept {
  if (slave_ >= 0) ::close(slave_);
  slave_ = -1;
}

}  // namespace hilstation::daemon
