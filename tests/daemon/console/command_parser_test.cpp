// The console's command language (daemon/console/command_parser.hpp): every form and its errors.

#include <gtest/gtest.h>

#include "daemon/console/command_parser.hpp"

namespace hilstation::daemon {
namespace {

SessionCommand parsed(std::string_view text) {
  ParsedCommand p = parse_command(text);
  EXPECT_TRUE(p.command) << text << ": " << p.error;
  return p.command ? *p.command : SessionCommand{};
}

std::string refused(std::string_view text) {
  ParsedCommand p = parse_command(text);
  EXPECT_FALSE(p.command) << text;
  return p.error;
}

TEST(CommandParser, FaultWithoutStartStartsNowAndKeepsTheTextAsWritten) {
  const SessionCommand c = parsed("  fault wheel2:bias=0.1 ");
  EXPECT_EQ(c.kind, CommandKind::Fault);
  EXPECT_TRUE(c.starts_now);
  EXPECT_EQ(c.fault.text, "wheel2:bias=0.1");
  EXPECT_EQ(c.fault.target, FaultTarget::Wheel);
  EXPECT_EQ(c.fault.channel, 2);
  EXPECT_DOUBLE_EQ(c.fault.value, 0.1);
  EXPECT_EQ(c.text, "fault wheel2:bias=0.1");
}

TEST(CommandParser, FaultWithAWindowKeepsItsTimes) {
  const SessionCommand c = parsed("fault link:loss=0.2@30-40");
  EXPECT_FALSE(c.starts_now);
  EXPECT_DOUBLE_EQ(c.fault.start_s, 30.0);
  ASSERT_TRUE(c.fault.end_s);
  EXPECT_DOUBLE_EQ(*c.fault.end_s, 40.0);
}

TEST(CommandParser, ABadFaultSaysWhatIsWrongWithTheSpecAsWritten) {
  const std::string why = refused("fault wheel7:bias=0.1");
  EXPECT_NE(why.find("\"wheel7:bias=0.1\""), std::string::npos) << why;
  EXPECT_NE(why.find("1..4"), std::string::npos) << why;
  EXPECT_NE(refused("fault wheel1:bias").find("needs =VALUE"), std::string::npos);
  EXPECT_NE(refused("fault").find("fault SPEC"), std::string::npos);
  EXPECT_NE(refused("fault a b").find("one word"), std::string::npos);
}

TEST(CommandParser, ClearNamesATargetOrAll) {
  const SessionCommand c = parsed("clear valve3");
  EXPECT_EQ(c.kind, CommandKind::Clear);
  EXPECT_EQ(c.clear_target, FaultTarget::Valve);
  EXPECT_EQ(c.clear_channel, 3);
  EXPECT_TRUE(parsed("clear all").clear_all);
  EXPECT_EQ(parsed("clear link").clear_target, FaultTarget::Link);
  EXPECT_NE(refused("clear wheel9").find("1..4"), std::string::npos);
  EXPECT_NE(refused("clear sun").find("unknown target"), std::string::npos);
}

TEST(CommandParser, TargetsInEachForm) {
  SessionCommand c = parsed("target euler 10 -5 2.5");
  EXPECT_EQ(c.target_form, TargetForm::EulerDeg);
  EXPECT_EQ(c.target_size, 3);
  EXPECT_DOUBLE_EQ(c.target[1], -5.0);
  c = parsed("target quat 0 0 0.7071068 0.7071068");
  EXPECT_EQ(c.target_form, TargetForm::Quaternion);
  EXPECT_EQ(c.target_size, 4);
  c = parsed("target 0.5 -0.25");
  EXPECT_EQ(c.target_form, TargetForm::PositionM);
  EXPECT_DOUBLE_EQ(c.target[0], 0.5);
  EXPECT_NE(refused("target euler 1 2").find("got 3 words"), std::string::npos);
  EXPECT_NE(refused("target euler 1 2 x").find("\"x\" is not a number"), std::string::npos);
  EXPECT_NE(refused("target").find("target euler X Y Z"), std::string::npos);
}

TEST(CommandParser, MarkTakesTheRestOfTheLineAndStopTakesNothing) {
  const SessionCommand m = parsed("mark  valve 3 hissing, checking the hose ");
  EXPECT_EQ(m.kind, CommandKind::Mark);
  EXPECT_EQ(m.note, "valve 3 hissing, checking the hose");
  EXPECT_NE(refused("mark").find("mark TEXT"), std::string::npos);
  EXPECT_NE(refused("mark " + std::string(kMaxMarkBytes + 1, 'x')).find("longer"), std::string::npos);
  EXPECT_EQ(parsed("stop").kind, CommandKind::Stop);
  EXPECT_NE(refused("stop now").find("no arguments"), std::string::npos);
}

TEST(CommandParser, AnythingElseIsAnsweredNotThrown) {
  EXPECT_NE(refused("").find("empty command"), std::string::npos);
  EXPECT_NE(refused("launch").find("unknown command \"launch\""), std::string::npos);
  EXPECT_NE(refused("mark a\x01" "b").find("control characters"), std::string::npos);
  EXPECT_NE(refused(std::string(kMaxCommandBytes + 1, 'a')).find("longer than"), std::string::npos);
  EXPECT_FALSE(parse_command(std::string_view("fault \0wheel", 11)).command);
}

}  // namespace
}  // namespace hilstation::daemon
