#include "drivers/tty_transport.hpp"

#include <sys/stat.h>

#include <gtest/gtest.h>

#include <random>

#include "drivers/transport_factory.hpp"
#include "test_support.hpp"

namespace hilstation::drivers {
namespace {

using namespace std::chrono_literals;
using namespace std::string_view_literals;
using test::bytes_of;
using test::run_until;

struct TtyFixture : ::testing::Test {
  boost::asio::io_context io;
  test::CapturingLogger log;
  test::PtyPair pty;
  std::vector<std::byte> received;
  std::vector<TransportError> errors;

  std::unique_ptr<TtyTransport> open_slave(TransportOptions options = {}) {
    auto transport = std::make_unique<TtyTransport>(io, *log.logger, options);
    transport->set_receive_handler([this](std::span<const std::byte> bytes) {
      received.insert(received.end(), bytes.begin(), bytes.end());
    });
    transport->set_error_handler([this](const TransportError& error) { errors.push_back(error); });
    transport->open(PtyLink{.path = pty.slave_path()});
    return transport;
  }
};

OpenErrorKind open_error_kind(boost::asio::io_context& io, spdlog::logger& logger,
                              const PtyLink& link, std::string* message = nullptr) {
  TtyTransport transport(io, logger);
  try {
    transport.open(link);
  } catch (const TransportOpenError& error) {
    if (message) *message = error.what();
    EXPECT_EQ(error.device(), link.path);
    return error.kind();
  }
  ADD_FAILURE() << "open(" << link.path << ") succeeded";
  return OpenErrorKind::Other;
}

TEST_F(TtyFixture, RoundTripsBytesOverARealPty) {
  auto transport = open_slave();
  EXPECT_TRUE(transport->is_open());
  EXPECT_EQ(transport->name(), "pty:" + pty.slave_path());
  transport->start();

  ASSERT_EQ(transport->send(bytes_of("ping\x00\x01\xff"sv)), SendStatus::Ok);
  ASSERT_TRUE(run_until(io, [&] { return transport->tx_pending_bytes() == 0; }));
  EXPECT_EQ(pty.read_exactly(7), bytes_of("ping\x00\x01\xff"sv));

  pty.write_all(bytes_of("pong\r\n\x03\x11\x13"));  // raw: no CR/LF mangling, no signals, no XON
  ASSERT_TRUE(run_until(io, [&] { return received.size() >= 9; }));
  EXPECT_EQ(received, bytes_of("pong\r\n\x03\x11\x13"));
  EXPECT_EQ(transport->counters().bytes_tx, 7u);
  EXPECT_EQ(transport->counters().bytes_rx, 9u);
  EXPECT_TRUE(errors.empty());
}

TEST_F(TtyFixture, ClosingTheMasterReportsDeviceGoneOnceWithoutSpinning) {
  auto transport = open_slave();
  transport->start();
  pty.close_master();
  ASSERT_TRUE(run_until(io, [&] { return !errors.empty(); }));
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].kind, TransportErrorKind::DeviceGone);
  EXPECT_NE(errors[0].message.find(pty.slave_path()), std::string::npos) << errors[0].message;
  EXPECT_NE(errors[0].message.find("disappeared"), std::string::npos) << errors[0].message;
  EXPECT_NE(log.text().find("disappeared"), std::string::npos);
  EXPECT_FALSE(transport->is_open());
  EXPECT_EQ(transport->send(bytes_of("x")), SendStatus::Error);
  // Reading stopped: nothing is left to run (a spinning reader would run handlers forever).
  io.restart();
  EXPECT_LT(io.poll(), 3u);
  EXPECT_EQ(errors.size(), 1u);
}

TEST_F(TtyFixture, DeviceGoneIsReportedFromTheIoThreadWithinADeadline) {
  test::Collector<TransportError> gone;
  auto transport = std::make_unique<TtyTransport>(io, *log.logger);
  transport->set_receive_handler([](std::span<const std::byte>) {});
  transport->set_error_handler([&](const TransportError& error) { gone.push(error); });
  transport->open(PtyLink{.path = pty.slave_path()});
  transport->start();
  test::IoThread io_thread(io);
  pty.close_master();
  ASSERT_TRUE(gone.wait_for_count(1));
  EXPECT_EQ(gone.values()[0].kind, TransportErrorKind::DeviceGone);
  transport->close();  // from the owner thread while the I/O thread runs: no hang, no crash
  transport.reset();
}

TEST_F(TtyFixture, ControlThreadSendsArriveInOrderThroughASmallRing) {
  // A 64-byte ring forces Retry and wraparound; the test thread plays the control thread.
  auto transport = open_slave(TransportOptions{.tx_buffer_bytes = 64});
  transport->start();
  test::IoThread io_thread(io);

  std::vector<std::byte> expected;
  std::mt19937 rng(7);
  for (int i = 0; i < 4000; ++i) expected.push_back(static_cast<std::byte>(rng() & 0xff));

  std::vector<std::byte> read_back;
  std::thread reader([&] { read_back = pty.read_exactly(expected.size()); });
  std::size_t offset = 0;
  std::uint64_t retries = 0;
  const auto deadline = std::chrono::steady_clock::now() + test::kDeadline;
  while (offset < expected.size() && std::chrono::steady_clock::now() < deadline) {
    const std::size_t n = std::min<std::size_t>(1 + rng() % 40, expected.size() - offset);
    const SendStatus status =
        transport->send(std::span<const std::byte>(expected).subspan(offset, n));
    ASSERT_NE(status, SendStatus::Error);
    if (status == SendStatus::Ok) {
      offset += n;
    } else {
      ++retries;
      std::this_thread::yield();  // a real control thread would keep the frame for next cycle
    }
  }
  reader.join();
  EXPECT_EQ(read_back, expected);
  EXPECT_EQ(transport->counters().send_retries, retries);
}

TEST_F(TtyFixture, AChunkLargerThanTheRingIsAnError) {
  auto transport = open_slave(TransportOptions{.tx_buffer_bytes = 64});
  const std::vector<std::byte> big(65, std::byte{1});
  EXPECT_EQ(transport->send(big), SendStatus::Error);
  EXPECT_EQ(transport->counters().send_errors, 1u);
}

TEST_F(TtyFixture, SecondOpenOfTheSamePtyIsPortBusy) {
  auto first = open_slave();
  std::string message;
  EXPECT_EQ(open_error_kind(io, *log.logger, PtyLink{.path = pty.slave_path()}, &message),
            OpenErrorKind::Busy);
  EXPECT_NE(message.find(pty.slave_path()), std::string::npos) << message;
  EXPECT_NE(message.find("busy"), std::string::npos) << message;
  first->close();
  EXPECT_NO_THROW(open_slave());  // released on close
}

TEST_F(TtyFixture, StandardBaudIsAcceptedAndANonStandardOneIsRefused) {
  {
    TtyTransport transport(io, *log.logger);
    EXPECT_NO_THROW(transport.open(PtyLink{.path = pty.slave_path(), .baud_rate_Bd = 57600}));
  }
  std::string message;
  EXPECT_EQ(open_error_kind(io, *log.logger,
                            PtyLink{.path = pty.slave_path(), .baud_rate_Bd = 12345}, &message),
            OpenErrorKind::UnsupportedBaud);
  EXPECT_NE(message.find("unsupported baud rate 12345"), std::string::npos) << message;
  EXPECT_NE(message.find(pty.slave_path()), std::string::npos) << message;
}

TEST_F(TtyFixture, CloseIsIdempotentAndReopenWorks) {
  auto transport = open_slave();
  transport->start();
  transport->close();
  transport->close();
  EXPECT_FALSE(transport->is_open());
  transport->open(PtyLink{.path = pty.slave_path()});
  transport->start();
  pty.write_all(bytes_of("again"));
  ASSERT_TRUE(run_until(io, [&] { return received.size() >= 5; }));
  EXPECT_EQ(received, bytes_of("again"));
}

TEST(TtyTransport, MissingDeviceNamesThePathAndNoSuchFile) {
  boost::asio::io_context io;
  auto logger = test::make_null_logger();
  std::string message;
  EXPECT_EQ(open_error_kind(io, *logger, PtyLink{.path = "/dev/pts/hilstation-missing"}, &message),
            OpenErrorKind::NotFound);
  EXPECT_NE(message.find("/dev/pts/hilstation-missing"), std::string::npos) << message;
  EXPECT_NE(message.find("No such file"), std::string::npos) << message;
}

TEST(TtyTransport, NonTerminalIsRefusedClearly) {
  boost::asio::io_context io;
  auto logger = test::make_null_logger();
  std::string message;
  EXPECT_EQ(open_error_kind(io, *logger, PtyLink{.path = "/dev/null"}, &message),
            OpenErrorKind::NotATty);
  EXPECT_NE(message.find("/dev/null"), std::string::npos);
  EXPECT_NE(message.find("not a terminal"), std::string::npos) << message;
}

TEST(TtyTransport, PermissionDeniedNamesThePathAndTheCause) {
  if (::geteuid() == 0) GTEST_SKIP() << "root bypasses file permissions";
  test::PtyPair pty;
  ASSERT_EQ(::chmod(pty.slave_path().c_str(), 0), 0);
  boost::asio::io_context io;
  auto logger = test::make_null_logger();
  std::string message;
  EXPECT_EQ(open_error_kind(io, *logger, PtyLink{.path = pty.slave_path()}, &message),
            OpenErrorKind::PermissionDenied);
  EXPECT_NE(message.find("permission denied"), std::string::npos) << message;
}

TEST(TransportFactory, OpensAPtyFromItsSpecAndRefusesLoopWithAHint) {
  boost::asio::io_context io;
  auto logger = test::make_null_logger();
  test::PtyPair pty;
  auto parsed = parse_link_spec("pty:" + pty.slave_path());
  ASSERT_TRUE(parsed.has_value());
  auto transport = open_transport(parsed.value(), io, *logger);
  EXPECT_TRUE(transport->is_open());
  try {
    (void)open_transport(LoopLink{}, io, *logger);
    ADD_FAILURE() << "loop: opened";
  } catch (const TransportOpenError& error) {
    EXPECT_EQ(error.kind(), OpenErrorKind::Unsupported);
    EXPECT_NE(std::string(error.what()).find("make_pair"), std::string::npos);
  }
}

TEST(OpenError, MapsErrnoToKindAndNamesDeviceAndCause) {
  const auto denied = open_error_from_errno("/dev/ttyUSB3", "cannot open serial port", EACCES);
  EXPECT_EQ(denied.kind(), OpenErrorKind::PermissionDenied);
  EXPECT_NE(std::string(denied.what()).find("/dev/ttyUSB3"), std::string::npos);
  EXPECT_NE(std::string(denied.what()).find("permission denied"), std::string::npos);
  EXPECT_NE(std::string(denied.what()).find("dialout"), std::string::npos);
  EXPECT_EQ(open_error_from_errno("/dev/x", "open", EBUSY).kind(), OpenErrorKind::Busy);
  EXPECT_EQ(open_error_from_errno("/dev/x", "open", ENOENT).kind(), OpenErrorKind::NotFound);
  EXPECT_EQ(open_error_from_errno("/dev/x", "open", ENODEV).kind(), OpenErrorKind::NotFound);
  EXPECT_EQ(open_error_from_errno("/dev/x", "open", EIO).kind(), OpenErrorKind::Other);
}

}  // namespace
}  // namespace hilstation::drivers
