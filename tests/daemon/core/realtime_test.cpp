#include "daemon/core/realtime.hpp"

#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <unistd.h>

#include <fstream>
#include <string>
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

// VmLck of /proc/self/status: the bytes this process has locked.
long locked_kB() {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);) {
    if (line.starts_with("VmLck:")) return std::stol(line.substr(6));
  }
  return -1;
}

// The doctor's probe must leave the process as it found it, whatever the kernel granted: the
// calling thread is not made SCHED_FIFO and mlockall (process-wide) leaves no page locked. A
// library of the test binary locks 16 kB of its own at start, which munlockall may release.
TEST(ProbeRealtime, TriesEveryStepAndLeavesTheProcessAsItWas) {
  const long locked_before_kB = locked_kB();
  const RealtimeSetup probe = probe_realtime(RealtimeOptions{.priority = 1});
  EXPECT_TRUE(probe.requested_memory_lock);
  EXPECT_TRUE(probe.requested_timer_slack);
  EXPECT_EQ(probe.memory_locked, probe.memory_lock_error.empty());
  EXPECT_EQ(sched_getscheduler(0), SCHED_OTHER);
  EXPECT_LE(locked_kB(), locked_before_kB) << probe.summary();
}

TEST(RealtimeLimits, ReportsTheSoftLimitsOfThisProcess) {
  rlimit rtprio{};
  rlimit memlock{};
  ASSERT_EQ(getrlimit(RLIMIT_RTPRIO, &rtprio), 0);
  ASSERT_EQ(getrlimit(RLIMIT_MEMLOCK, &memlock), 0);
  const RealtimeLimits limits = realtime_limits();
  EXPECT_EQ(limits.rtprio.value_or(RLIM_INFINITY), rtprio.rlim_cur);
  EXPECT_EQ(limits.memlock_bytes.value_or(RLIM_INFINITY), memlock.rlim_cur);
  EXPECT_EQ(limits.root, geteuid() == 0);
}

}  // namespace
}  // namespace hilstation::daemon
