#include "drivers/link_config.hpp"

#include <gtest/gtest.h>

namespace hilstation::drivers {
namespace {

LinkConfig parse_ok(std::string_view spec) {
  auto result = parse_link_spec(spec);
  EXPECT_TRUE(result.has_value()) << (result.has_value() ? "" : result.error());
  return result.has_value() ? result.value() : LinkConfig{LoopLink{}};
}

std::string parse_error(std::string_view spec) {
  auto result = parse_link_spec(spec);
  EXPECT_FALSE(result.has_value()) << "accepted '" << spec << "'";
  return result.has_value() ? std::string() : result.error();
}

TEST(LinkConfig, ParsesSerialWithBaud) {
  EXPECT_EQ(parse_ok("serial:/dev/ttyUSB0:115200"),
            LinkConfig(SerialLink{.device = "/dev/ttyUSB0", .baud_rate_Bd = 115200}));
}

TEST(LinkConfig, ParsesSerialFlowControl) {
  EXPECT_EQ(
      parse_ok("serial:/dev/ttyACM1:57600:rtscts"),
      LinkConfig(SerialLink{
          .device = "/dev/ttyACM1", .baud_rate_Bd = 57600, .flow_control = FlowControl::RtsCts}));
  EXPECT_EQ(std::get<SerialLink>(parse_ok("serial:/dev/ttyS0:9600:xonxoff")).flow_control,
            FlowControl::XonXoff);
  EXPECT_EQ(std::get<SerialLink>(parse_ok("serial:/dev/ttyS0:9600:none")).flow_control,
            FlowControl::None);
}

TEST(LinkConfig, ParsesPtyWithAndWithoutBaud) {
  EXPECT_EQ(parse_ok("pty:/dev/pts/7"), LinkConfig(PtyLink{.path = "/dev/pts/7"}));
  EXPECT_EQ(parse_ok("pty:/dev/pts/7:57600"),
            LinkConfig(PtyLink{.path = "/dev/pts/7", .baud_rate_Bd = 57600}));
}

TEST(LinkConfig, ParsesTcpAndLoop) {
  EXPECT_EQ(parse_ok("tcp:127.0.0.1:7600"), LinkConfig(TcpLink{.host = "127.0.0.1", .port = 7600}));
  EXPECT_EQ(parse_ok("loop:"), LinkConfig(LoopLink{}));
}

TEST(LinkConfig, SpecRoundTripsThroughToSpec) {
  for (const char* spec :
       {"serial:/dev/ttyUSB0:115200", "serial:/dev/ttyUSB0:57600:rtscts", "pty:/dev/pts/3",
        "pty:/dev/pts/3:9600:xonxoff", "tcp:host:1", "loop:"}) {
    EXPECT_EQ(to_spec(parse_ok(spec)), spec);
  }
}

TEST(LinkConfig, BadSpecsGiveMessagesThatQuoteTheSpecAndTheProblem) {
  const std::string no_baud = parse_error("serial:/dev/ttyUSB0");
  EXPECT_NE(no_baud.find("'serial:/dev/ttyUSB0'"), std::string::npos) << no_baud;
  EXPECT_NE(no_baud.find("needs a baud rate"), std::string::npos) << no_baud;

  EXPECT_NE(parse_error("serial:/dev/ttyUSB0:fast").find("baud rate 'fast'"), std::string::npos);
  EXPECT_NE(parse_error("serial:/dev/ttyUSB0:0").find("baud rate '0'"), std::string::npos);
  EXPECT_NE(parse_error("serial:/dev/ttyUSB0:-9600").find("baud rate"), std::string::npos);
  EXPECT_NE(parse_error("serial:/dev/ttyUSB0:115200x").find("baud rate"), std::string::npos);
  EXPECT_NE(parse_error("serial:/dev/ttyUSB0:115200:cts").find("flow control 'cts'"),
            std::string::npos);
  EXPECT_NE(parse_error("serial:/dev/ttyUSB0:115200:rtscts:extra").find("too many"),
            std::string::npos);
  EXPECT_NE(parse_error("serial::115200").find("empty device"), std::string::npos);
  EXPECT_NE(parse_error("pty:").find("nothing after"), std::string::npos);
  EXPECT_NE(parse_error("uart:/dev/ttyUSB0:57600").find("unknown link kind 'uart'"),
            std::string::npos);
  EXPECT_NE(parse_error("/dev/ttyUSB0").find("no 'kind:' prefix"), std::string::npos);
  EXPECT_NE(parse_error("tcp:host").find("tcp:HOST:PORT"), std::string::npos);
  EXPECT_NE(parse_error("tcp:host:70000").find("port '70000'"), std::string::npos);
  EXPECT_NE(parse_error("loop:x").find("no arguments"), std::string::npos);
  EXPECT_NE(parse_error("").find("expected serial:DEVICE:BAUD"), std::string::npos);
}

TEST(LinkConfig, FlowControlNamesRoundTrip) {
  for (FlowControl flow : {FlowControl::None, FlowControl::RtsCts, FlowControl::XonXoff}) {
    EXPECT_EQ(parse_flow_control(flow_control_name(flow)), flow);
  }
  EXPECT_FALSE(parse_flow_control("RTSCTS").has_value());
}

}  // namespace
}  // namespace hilstation::drivers
