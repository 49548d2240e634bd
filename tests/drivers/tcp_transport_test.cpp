#include "drivers/tcp_transport.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "drivers/transport_factory.hpp"
#include "test_support.hpp"

namespace hilstation::drivers {
namespace {

using test::bytes_of;
using test::run_until;

// A listening socket on 127.0.0.1 with a kernel-chosen port.
class Listener {
 public:
  Listener() {
    fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::bind(fd_, reinterpret_cast<sockaddr*>(&address), sizeof(address)) != 0 ||
        ::listen(fd_, 1) != 0) {
      throw std::runtime_error("cannot listen");
    }
    socklen_t length = sizeof(address);
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&address), &length);
    port_ = ntohs(address.sin_port);
  }
  Listener(const Listener&) = delete;
  Listener& operator=(const Listener&) = delete;
  ~Listener() {
    if (peer_ >= 0) ::close(peer_);
    if (fd_ >= 0) ::close(fd_);
  }
  [[nodiscard]] std::uint16_t port() const { return port_; }
  int accept_peer() { return peer_ = ::accept4(fd_, nullptr, nullptr, SOCK_CLOEXEC); }
  void close_listener() {
    ::close(fd_);
    fd_ = -1;
  }
  void close_peer() {
    ::close(peer_);
    peer_ = -1;
  }

 private:
  int fd_ = -1;
  int peer_ = -1;
  std::uint16_t port_ = 0;
};

TEST(TcpTransport, RoundTripsAndReportsThePeerClosingAsDeviceGone) {
  boost::asio::io_context io;
  auto logger = test::make_null_logger();
  Listener listener;
  TcpTransport transport(io, *logger);
  std::vector<std::byte> received;
  std::vector<TransportError> errors;
  transport.set_receive_handler([&](std::span<const std::byte> bytes) {
    received.insert(received.end(), bytes.begin(), bytes.end());
  });
  transport.set_error_handler([&](const TransportError& error) { errors.push_back(error); });
  transport.open(TcpLink{.host = "127.0.0.1", .port = listener.port()});
  const int peer = listener.accept_peer();
  ASSERT_GE(peer, 0);
  transport.start();

  ASSERT_EQ(transport.send(bytes_of("to emulator")), SendStatus::Ok);
  ASSERT_TRUE(run_until(io, [&] { return transport.tx_pending_bytes() == 0; }));
  char buffer[64] = {};
  std::size_t got = 0;
  while (got < 11) {
    const ssize_t n = ::read(peer, buffer + got, sizeof(buffer) - got);
    ASSERT_GT(n, 0);
    got += static_cast<std::size_t>(n);
  }
  EXPECT_EQ(std::string(buffer, got), "to emulator");

  ASSERT_EQ(::write(peer, "from emulator", 13), 13);
  ASSERT_TRUE(run_until(io, [&] { return received.size() >= 13; }));
  EXPECT_EQ(received, bytes_of("from emulator"));

  listener.close_peer();
  ASSERT_TRUE(run_until(io, [&] { return !errors.empty(); }));
  EXPECT_EQ(errors[0].kind, TransportErrorKind::DeviceGone);
  EXPECT_NE(errors[0].message.find("tcp:127.0.0.1:"), std::string::npos) << errors[0].message;
  EXPECT_FALSE(transport.is_open());
}

TEST(TcpTransport, RefusedConnectionNamesTheEndpointAndTheCause) {
  boost::asio::io_context io;
  auto logger = test::make_null_logger();
  std::uint16_t port = 0;
  {
    Listener listener;  // a port that was free a moment ago, closed again: nothing listens
    port = listener.port();
  }
  try {
    (void)open_transport(TcpLink{.host = "127.0.0.1", .port = port}, io, *logger);
    ADD_FAILURE() << "connected to a closed port";
  } catch (const TransportOpenError& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("tcp:127.0.0.1:" + std::to_string(port)), std::string::npos) << message;
    EXPECT_NE(message.find("refused"), std::string::npos) << message;
  }
}

}  // namespace
}  // namespace hilstation::drivers
