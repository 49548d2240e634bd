// End to end: under systemd (hilstation@.service, Type=notify) a session says READY once its
// board is armed and STOPPING when the safe stop starts; one that cannot reach its board never
// says READY, so `systemctl start` fails instead of reporting a running session.

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <string>

#include "support/daemon_process.hpp"
#include "support/scratch_dir.hpp"

namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

// The socket systemd would listen on, named to the daemon through NOTIFY_SOCKET.
class NotifySocket {
 public:
  explicit NotifySocket(const fs::path& path) : fd_(socket(AF_UNIX, SOCK_DGRAM, 0)) {
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    std::strncpy(address.sun_path, path.c_str(), sizeof address.sun_path - 1);
    EXPECT_EQ(bind(fd_, reinterpret_cast<const sockaddr*>(&address), sizeof address), 0);
    timeval timeout{.tv_sec = 60, .tv_usec = 0};
    setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
    setenv("NOTIFY_SOCKET", path.c_str(), 1);
  }
  ~NotifySocket() {
    unsetenv("NOTIFY_SOCKET");
    close(fd_);
  }
  // The next notice, or "" after `wait` without one.
  std::string next(bool wait = true) const {
    char text[256];
    const ssize_t n = recv(fd_, text, sizeof text, wait ? 0 : MSG_DONTWAIT);
    return n < 0 ? std::string() : std::string(text, static_cast<std::size_t>(n));
  }

 private:
  int fd_;
};

TEST(ServiceNotify, ASessionIsReadyWhenArmedAndSaysWhenTheSafeStopStarts) {
  const hilstation::test::ScratchDir dir("service_notify_e2e");
  const NotifySocket systemd(dir / "notify");
  hilstation::test::DaemonProcess daemon(
      {"run", (fs::path(HILSTATION_SOURCE_DIR) / "config/rwa_orthogonal3.toml").string(),
       "--emulate", "--duration", "2", "--quiet", "--out", (dir / "run").string()});
  EXPECT_EQ(systemd.next(), "READY=1\nSTATUS=running");
  EXPECT_EQ(systemd.next(), "STOPPING=1\nSTATUS=safe stop: completed");
  EXPECT_EQ(daemon.wait(60s), 0);
}

TEST(ServiceNotify, ASessionWithoutItsBoardIsNeverReady) {
  const hilstation::test::ScratchDir dir("service_notify_e2e");
  const NotifySocket systemd(dir / "notify");
  const fs::path config = hilstation::test::write_session_file(
      dir.path(), "no_radio", "[link]\ndevice = \"serial:/dev/ttyUSB-hilstation-absent:57600\"\n");
  hilstation::test::DaemonProcess daemon(
      {"run", config.string(), "--quiet", "--out", (dir / "run").string()});
  EXPECT_NE(daemon.wait(60s), 0);
  EXPECT_EQ(systemd.next(false).find("READY=1"), std::string::npos);
}

}  // namespace
