#include "daemon/core/realtime.hpp"

#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>
#include <sys/prctl.h>

#include <thread>

namespace hilstation::daemon {
namespace {

// The OS may grant or refuse each step (container, no CAP_SYS_NICE, RLIMIT_MEMLOCK): the test
// only checks that try_realtime() tells the truth and never fails. It runs on a throw-away thread
// with the lowest FIFO priority and no mlockall, so the test process itself is not changed.
TEST(TryRealtime, ReportsWhatTheKernelActuallyGrantedOnTheCallingThread) {
  RealtimeSetup setup;
  int policy_after = -1;
  unsigned long slack_after = 0;
  std::thread([&] {
    setup = try_realtime(RealtimeOptions{.priority = 1, .lock_memory = false});
    sched_param param{};
    pthread_getschedparam(pthread_self(), &policy_after, &param);
    slack_after = static_cast<unsigned long>(prctl(PR_GET_TIMERSLACK, 0, 0, 0, 0));
  }).join();

  EXPECT_EQ(setup.sched_fifo, policy_after == SCHED_FIFO);
  EXPECT_EQ(setup.sched_fifo, setup.sched_fifo_error.empty());
  EXPECT_EQ(setup.timer_slack_1ns, setup.timer_slack_error.empty());
  if (setup.timer_slack_1ns) {
    // 1 ns as asked, or 0: since Linux 6.7 a SCHED_FIFO thread has no timer slack at all.
    EXPECT_LE(slack_after, 1UL);
  }
  EXPECT_FALSE(setup.requested_memory_lock);
  EXPECT_FALSE(setup.memory_locked);
  EXPECT_NE(setup.summary().find("SCHED_FIFO 1: "), std::string::npos) << setup.summary();
  EXPECT_EQ(setup.summary().find("mlockall"), std::string::npos);
}

TEST(TryRealtime, RefusesAnImpossiblePriorityWithAReason) {
  RealtimeSetup setup;
  std::thread([&] {
    setup = try_realtime(
        RealtimeOptions{.priority = 1000, .lock_memory = false, .timer_slack_1ns = false});
  }).join();
  EXPECT_FALSE(setup.sched_fifo);
  EXPECT_FALSE(setup.sched_fifo_error.empty());
  EXPECT_FALSE(setup.fully_realtime());
  EXPECT_NE(setup.summary().find("refused"), std::string::npos) << setup.summary();
}

TEST(TryRealtime, ReportsABadCpuPinInsteadOfFailing) {
  RealtimeSetup setup;
  std::thread([&] {
    setup = try_realtime(RealtimeOptions{
        .priority = 1000, .lock_memory = false, .timer_slack_1ns = false, .cpu = 100000});
  }).join();
  EXPECT_FALSE(setup.cpu_pinned);
  EXPECT_FALSE(setup.cpu_pin_error.empty());
  EXPECT_NE(setup.summary().find("cpu 100000: refused"), std::string::npos) << setup.summary();
}

}  // namespace
}  // namespace hilstation::daemon
