#include "drivers/serial_transport.hpp"

#include <gtest/gtest.h>

#include "drivers/serial_ports.hpp"
#include "test_support.hpp"

namespace hilstation::drivers {
namespace {

struct SerialOpenFailure {
  OpenErrorKind kind = OpenErrorKind::Other;
  std::string message;
};

SerialOpenFailure open_failure(const SerialLink& link) {
  boost::asio::io_context io;
  auto logger = test::make_null_logger();
  SerialTransport transport(io, *logger);
  try {
    transport.open(link);
  } catch (const TransportOpenError& error) {
    EXPECT_EQ(error.device(), link.device);
    return {error.kind(), error.what()};
  }
  ADD_FAILURE() << "open(" << link.device << ") succeeded";
  return {};
}

TEST(SerialTransport, MissingDeviceNamesThePathAndNoSuchFile) {
  const auto failure = open_failure(SerialLink{.device = "/dev/ttyHILSTATION99"});
  EXPECT_EQ(failure.kind, OpenErrorKind::NotFound);
  EXPECT_NE(failure.message.find("/dev/ttyHILSTATION99"), std::string::npos) << failure.message;
  EXPECT_NE(failure.message.find("No such file"), std::string::npos) << failure.message;
  EXPECT_NE(failure.message.find("hilstation ports"), std::string::npos) << failure.message;
}

TEST(SerialTransport, PtyPathIsRefusedWithAHintToUsePty) {
  test::PtyPair pty;
  const auto failure = open_failure(SerialLink{.device = pty.slave_path()});
  EXPECT_EQ(failure.kind, OpenErrorKind::NotATty);
  EXPECT_NE(failure.message.find("pty:" + pty.slave_path()), std::string::npos) << failure.message;
}

TEST(SerialTransport, NonSerialCharacterDeviceIsRefused) {
  const auto failure = open_failure(SerialLink{.device = "/dev/null"});
  EXPECT_EQ(failure.kind, OpenErrorKind::NotATty);
  EXPECT_NE(failure.message.find("/dev/null"), std::string::npos) << failure.message;
}

TEST(SerialTransport, RegularFileIsNotACharacterDevice) {
  const auto failure = open_failure(SerialLink{.device = "/etc/hostname"});
  EXPECT_EQ(failure.kind, OpenErrorKind::NotATty);
  EXPECT_NE(failure.message.find("not a character device"), std::string::npos) << failure.message;
}

TEST(SerialPorts, ListingNeverThrowsAndFormatsEveryPort) {
  std::vector<SerialPortInfo> ports;
  ASSERT_NO_THROW(ports = list_serial_ports());
  const std::string text = format_port_list(ports);
  if (ports.empty()) {
    EXPECT_NE(text.find("No serial ports found"), std::string::npos);
  }
  for (const SerialPortInfo& port : ports) {
    EXPECT_NE(text.find(port.name), std::string::npos);
  }
}

TEST(SerialPorts, EmptyListSaysSo) {
  const std::string text = format_port_list({});
  EXPECT_NE(text.find("No serial ports found."), std::string::npos);
  EXPECT_EQ(text.back(), '\n');
}

TEST(SerialPorts, FormatShowsNameDescriptionAndUsbIds) {
  const std::vector<SerialPortInfo> ports = {
      {.name = "/dev/ttyUSB0",
       .description = "CP2102 USB to UART Bridge Controller",
       .transport = "usb",
       .usb_vid = 0x10c4,
       .usb_pid = 0xea60,
       .usb_manufacturer = "Silicon Labs",
       .usb_serial = "0001"},
      {.name = "/dev/ttyS0", .description = "ttyS0", .transport = "native"},
  };
  const std::string text = format_port_list(ports);
  EXPECT_NE(text.find("/dev/ttyUSB0"), std::string::npos) << text;
  EXPECT_NE(text.find("10c4:ea60"), std::string::npos) << text;
  EXPECT_NE(text.find("CP2102 USB to UART Bridge Controller (Silicon Labs, SN 0001)"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("/dev/ttyS0"), std::string::npos) << text;
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 2);
}

}  // namespace
}  // namespace hilstation::drivers
