#include "daemon/telemetry/events_log.hpp"

#include <gtest/gtest.h>


#include <chrono>
#include <filesystem>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "support/scratch_dir.hpp"

namespace hilstation::daemon {
namespace {

using namespace std::chrono_literals;

TEST(EventsLog, WritesWallClockSessionTimeLevelCategoryAndMessage) {
  test::ScratchDir dir("events_log_test");
  timing::ManualClock clock(timing::TimePoint{5s});
  EventsLog log(dir / "events.log", clock);
  clock.advance(1500ms);
  log.write(EventLevel::Warn, "realtime", "SCHED_FIFO refused (EPERM), running anyway");

  const auto lines = test::read_lines(dir / "events.log");  // file still open: flushed per line
  ASSERT_EQ(lines.size(), 1U);
  const std::regex format(
      R"(^\d{4}-\d{2}-\d{2}T\d{2}:\d{2}:\d{2}\.\d{3}Z t=1\.500000 WARN realtime: SCHED_FIFO refused \(EPERM\), running anyway$)");
  EXPECT_TRUE(std::regex_match(lines[0], format)) << lines[0];
  EXPECT_EQ(log.lines_written(), 1U);
}

TEST(EventsLog, SessionTimeCountsFromTheSessionStart) {
  test::ScratchDir dir("events_log_test");
  timing::ManualClock clock(timing::TimePoint{100s});
  EventsLog log(dir / "events.log", clock);
  log.set_session_start(timing::TimePoint{102s});
  clock.advance_to(timing::TimePoint{104250ms});
  log.write(EventLevel::Info, "session", "started");
  log.write_at(7.125, EventLevel::Error, "fault", "wheel 2 dead");
  const auto lines = test::read_lines(dir / "events.log");
  ASSERT_EQ(lines.size(), 2U);
  EXPECT_NE(lines[0].find(" t=2.250000 INFO session: started"), std::string::npos) << lines[0];
  EXPECT_NE(lines[1].find(" t=7.125000 ERROR fault: wheel 2 dead"), std::string::npos) << lines[1];
}

TEST(EventsLog, KeepsEveryEventOnOneLine) {
  test::ScratchDir dir("events_log_test");
  timing::ManualClock clock;
  EventsLog log(dir / "events.log", clock);
  log.write(EventLevel::Info, "link", "state changed\nto degraded\r\n");
  const auto lines = test::read_lines(dir / "events.log");
  ASSERT_EQ(lines.size(), 1U);
  EXPECT_NE(lines[0].find("link: state changed to degraded"), std::string::npos) << lines[0];
}

TEST(EventsLog, ConcurrentWritersProduceWholeLines) {
  test::ScratchDir dir("events_log_test");
  timing::ManualClock clock;
  EventsLog log(dir / "events.log", clock);
  constexpr int kThreads = 4;
  constexpr int kLines = 250;
  std::vector<std::thread> writers;
  for (int w = 0; w < kThreads; ++w) {
    writers.emplace_back([&log, w] {
      for (int i = 0; i < kLines; ++i) {
        log.write(EventLevel::Info, "writer" + std::to_string(w),
                  "line " + std::to_string(i) + " of a message long enough to interleave");
      }
    });
  }
  for (auto& t : writers) {
    t.join();
  }
  const auto lines = test::read_lines(dir / "events.log");
  ASSERT_EQ(lines.size(), static_cast<std::size_t>(kThreads * kLines));
  const std::regex whole(
      R"(^\S+ t=0\.000000 INFO writer\d: line \d+ of a message long enough to interleave$)");
  for (const auto& line : lines) {
    ASSERT_TRUE(std::regex_match(line, whole)) << line;
  }
  EXPECT_EQ(log.lines_written(), static_cast<std::uint64_t>(kThreads * kLines));
}

TEST(EventsLog, ThrowsNamingTheFileWhenItCannotBeOpened) {
  timing::ManualClock clock;
  try {
    EventsLog log("/nonexistent-dir/events.log", clock);
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/events.log"), std::string::npos);
  }
}

}  // namespace
}  // namespace hilstation::daemon
