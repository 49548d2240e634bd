// The session side of the console's commands (daemon/session/live_control.hpp): what is checked
// on the console's thread, what reaches the control thread, and that a refused command changes
// nothing.

#include <gtest/gtest.h>

#include <stdexcept>

#include "daemon/console/command_parser.hpp"
#include "daemon/session/live_control.hpp"

namespace hilstation::daemon {
namespace {

struct Harness {
  std::vector<std::pair<std::size_t, std::string>> labels;
  std::vector<std::string> logged;
  LiveControl control{parse_fault_specs({"wheel1:bias=0.05@0-100"}),
                      {.faults =
                           [](std::span<const FaultSpec> faults) {
                             for (const auto& f : faults) {
                               if (f.target != FaultTarget::Wheel || f.channel > 3) {
                                 throw std::invalid_argument("not here: " + f.text);
                               }
                             }
                           },
                       .target = [](const SessionCommand& c) -> std::optional<std::string> {
                         if (c.target_form != TargetForm::EulerDeg) return "euler only";
                         return std::nullopt;
                       },
                       .fault_added = [this](std::size_t i, const std::string& text) {
                         labels.emplace_back(i, text);
                       }}};

  CommandReply submit(std::string_view text, double at_s) {
    ParsedCommand p = parse_command(text);
    EXPECT_TRUE(p.command) << p.error;
    return control.submit(std::move(*p.command), "test", at_s,
                          [this](double, const std::string& line) { logged.push_back(line); });
  }
  std::vector<SessionCommand> drain() {
    std::vector<SessionCommand> other;
    control.take_commands([&](const SessionCommand& c) { other.push_back(c); });
    return other;
  }
};

TEST(LiveControl, AFaultWithoutStartIsStampedWithTheNextCycleAndReachesTheControlThread) {
  Harness h;
  const CommandReply r = h.submit("fault wheel2:scale=0.5", 12.34);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_DOUBLE_EQ(r.t_s, 12.34);
  EXPECT_EQ(h.control.faults().size(), 1u);  // not before the control thread takes it
  EXPECT_TRUE(h.drain().empty());
  ASSERT_EQ(h.control.faults().size(), 2u);
  EXPECT_EQ(h.control.faults()[1].text, "wheel2:scale=0.5@12.340");
  EXPECT_DOUBLE_EQ(h.control.faults()[1].start_s, 12.34);
  EXPECT_FALSE(h.control.faults()[1].end_s);
  ASSERT_EQ(h.labels.size(), 1u);
  EXPECT_EQ(h.labels[0], (std::pair<std::size_t, std::string>{1, "wheel2:scale=0.5@12.340"}));
  EXPECT_EQ(h.logged, std::vector<std::string>{"test: fault wheel2:scale=0.5@12.340"});
  EXPECT_EQ(h.control.active_faults(13.0),
            (std::vector<std::string>{"wheel1:bias=0.05@0-100", "wheel2:scale=0.5@12.340"}));
  EXPECT_EQ(h.control.commands_json().size(), 1u);
}

TEST(LiveControl, ARefusedCommandChangesNothing) {
  Harness h;
  const auto refused = [&](std::string_view text, std::string_view why) {
    const CommandReply r = h.submit(text, 5.0);
    EXPECT_FALSE(r.ok) << text;
    EXPECT_NE(r.error.find(why), std::string::npos) << r.error;
  };
  refused("fault wheel4:fail", "not here: wheel4:fail@5.000");
  refused("fault wheel2:fail@1-4", "before the next cycle");
  refused("clear wheel2", "no fault is active on wheel2");
  refused("target 0.1 0.2", "euler only");
  EXPECT_TRUE(h.drain().empty());
  EXPECT_EQ(h.control.faults().size(), 1u);
  EXPECT_TRUE(h.labels.empty());
  EXPECT_TRUE(h.logged.empty());
  EXPECT_TRUE(h.control.commands_json().empty());
}

TEST(LiveControl, ClearEndsTheActiveFaultsOnItsTargetAtTheStampedTime) {
  Harness h;
  ASSERT_TRUE(h.submit("fault wheel2:fail@50", 10.0).ok);  // not active yet at 20 s
  ASSERT_TRUE(h.submit("clear wheel1", 20.0).ok);
  h.drain();
  ASSERT_EQ(h.control.faults().size(), 2u);
  ASSERT_TRUE(h.control.faults()[0].end_s);
  EXPECT_DOUBLE_EQ(*h.control.faults()[0].end_s, 20.0);
  EXPECT_FALSE(h.control.faults()[1].end_s);
  EXPECT_TRUE(h.control.active_faults(30.0).empty());
  EXPECT_EQ(h.control.active_faults(60.0), std::vector<std::string>{"wheel2:fail@50"});
  ASSERT_TRUE(h.submit("clear all", 60.0).ok);
  h.drain();
  EXPECT_TRUE(h.control.active_faults(61.0).empty());
}

TEST(LiveControl, TargetAndStopGoToTheSessionAndAMarkOnlyToTheLog) {
  Harness h;
  ASSERT_TRUE(h.submit("target euler 10 0 0", 1.0).ok);
  ASSERT_TRUE(h.submit("mark checking wheel 2", 1.0).ok);
  ASSERT_TRUE(h.submit("stop", 1.02).ok);
  const std::vector<SessionCommand> other = h.drain();
  ASSERT_EQ(other.size(), 2u);
  EXPECT_EQ(other[0].kind, CommandKind::Target);
  EXPECT_EQ(other[1].kind, CommandKind::Stop);
  EXPECT_EQ(h.logged.size(), 3u);
  EXPECT_EQ(h.logged[1], "test: mark checking wheel 2");
}

TEST(LiveControl, AFullQueueRefusesTheCommandInsteadOfWaiting) {
  Harness h;
  int accepted = 0;
  for (int i = 0; i < 100; ++i) accepted += h.submit("target euler 1 2 3", 1.0).ok ? 1 : 0;
  EXPECT_EQ(accepted, 64);
  const CommandReply r = h.submit("stop", 1.0);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("try again"), std::string::npos);
  EXPECT_EQ(h.drain().size(), 64u);
  EXPECT_TRUE(h.submit("stop", 1.0).ok);
}

}  // namespace
}  // namespace hilstation::daemon
