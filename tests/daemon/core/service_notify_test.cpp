#include "daemon/core/service_notify.hpp"

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <string>

#include "support/scratch_dir.hpp"

namespace hilstation::daemon {
namespace {

// A datagram socket standing in for systemd's notify socket, named by `name` as NOTIFY_SOCKET
// names it (a path, or '@' for an abstract name).
class NotifySocket {
 public:
  explicit NotifySocket(const std::string& name) : fd_(socket(AF_UNIX, SOCK_DGRAM, 0)) {
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    std::memcpy(address.sun_path, name.data(), name.size());
    if (name[0] == '@') address.sun_path[0] = '\0';
    const auto size = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + name.size());
    EXPECT_EQ(bind(fd_, reinterpret_cast<const sockaddr*>(&address), size), 0) << name;
    setenv("NOTIFY_SOCKET", name.c_str(), 1);
  }
  ~NotifySocket() {
    unsetenv("NOTIFY_SOCKET");
    close(fd_);
  }
  std::string receive() const {
    char text[256];
    const ssize_t n = recv(fd_, text, sizeof text, MSG_DONTWAIT);
    return n < 0 ? std::string("(nothing)") : std::string(text, static_cast<std::size_t>(n));
  }

 private:
  int fd_;
};

TEST(ServiceNotify, SendsTheStateToTheSocketPath) {
  const test::ScratchDir dir("service_notify_test");
  const NotifySocket systemd((dir / "notify").string());
  EXPECT_TRUE(notify_service_manager("READY=1\nSTATUS=running"));
  EXPECT_EQ(systemd.receive(), "READY=1\nSTATUS=running");
}

TEST(ServiceNotify, SendsToAnAbstractSocketName) {
  const NotifySocket systemd("@hilstation-notify-test-" + std::to_string(getpid()));
  EXPECT_TRUE(notify_service_manager("STOPPING=1"));
  EXPECT_EQ(systemd.receive(), "STOPPING=1");
}

TEST(ServiceNotify, OutsideAServiceItDoesNothing) {
  unsetenv("NOTIFY_SOCKET");
  EXPECT_FALSE(notify_service_manager("READY=1"));
  setenv("NOTIFY_SOCKET", "/nonexistent/notify", 1);
  EXPECT_FALSE(notify_service_manager("READY=1"));
  unsetenv("NOTIFY_SOCKET");
}

}  // namespace
}  // namespace hilstation::daemon
