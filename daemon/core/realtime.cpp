#include "daemon/core/realtime.hpp"

#include <linux/capability.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <system_error>
#include <thread>

namespace hilstation::daemon {
namespace {

std::string errno_text(int error) { return std::generic_category().message(error); }

// The soft limit; absent when unlimited.
std::optional<std::uint64_t> soft_limit(int resource) {
  rlimit limit{};
  if (getrlimit(resource, &limit) != 0 || limit.rlim_cur == RLIM_INFINITY) return std::nullopt;
  return limit.rlim_cur;
}

// capget(2) directly: glibc has no wrapper and libcap is not worth a dependency for two bits.
bool has_effective_capability(int capability) {
  __user_cap_header_struct header{.version = _LINUX_CAPABILITY_VERSION_3, .pid = 0};
  __user_cap_data_struct data[_LINUX_CAPABILITY_U32S_3]{};
  if (syscall(SYS_capget, &header, data) != 0) return false;
  return (data[capability / 32].effective & (1U << (capability % 32))) != 0;
}

}  // namespace

bool RealtimeSetup::fully_realtime() const noexcept {
  return sched_fifo && (!requested_memory_lock || memory_locked) &&
         (!requested_timer_slack || timer_slack_1ns) && (!requested_cpu_pin || cpu_pinned);
}

std::string RealtimeSetup::summary() const {
  std::string s = "SCHED_FIFO " + std::to_string(priority) + ": ";
  s += sched_fifo ? "yes" : "refused (" + sched_fifo_error + ")";
  if (requested_memory_lock) {
    s += "; mlockall: ";
    s += memory_locked ? "yes" : "refused (" + memory_lock_error + ")";
  }
  if (requested_timer_slack) {
    s += "; timer slack 1 ns: ";
    s += timer_slack_1ns ? "yes" : "refused (" + timer_slack_error + ")";
  }
  if (requested_cpu_pin) {
    s += "; cpu " + std::to_string(cpu) + ": ";
    s += cpu_pinned ? "pinned" : "refused (" + cpu_pin_error + ")";
  }
  return s;
}

RealtimeSetup try_realtime(const RealtimeOptions& options) {
  RealtimeSetup setup;
  setup.priority = options.priority;
  setup.requested_memory_lock = options.lock_memory;
  setup.requested_timer_slack = options.timer_slack_1ns;
  setup.requested_cpu_pin = options.cpu >= 0;
  setup.cpu = options.cpu;

  // 1. SCHED_FIFO for the calling thread. pthread_setschedparam returns the error number.
  const int min_priority = sched_get_priority_min(SCHED_FIFO);
  const int max_priority = sched_get_priority_max(SCHED_FIFO);
  if (options.priority < min_priority || options.priority > max_priority) {
    setup.sched_fifo_error = "priority " + std::to_string(options.priority) + " outside " +
                             std::to_string(min_priority) + ".." + std::to_string(max_priority);
  } else {
    sched_param param{};
    param.sched_priority = options.priority;
    const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
    if (rc == 0) {
      setup.sched_fifo = true;
    } else {
      setup.sched_fifo_error = errno_text(rc);
    }
  }

  // 2. Lock current and future pages so that the loop never takes a major page fault.
  if (options.lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      setup.memory_locked = true;
    } else {
      setup.memory_lock_error = errno_text(errno);
    }
  }

  // 3. Timer slack: the kernel may defer a SCHED_OTHER thread's timer by up to the slack
  //    (50 us by default); 1 ns asks for exact wakeups.
  if (options.timer_slack_1ns) {
    if (prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL) == 0) {
      setup.timer_slack_1ns = true;
    } else {
      setup.timer_slack_error = errno_text(errno);
    }
  }

  // 4. Optional CPU pin.
  if (options.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    if (options.cpu >= CPU_SETSIZE) {
      setup.cpu_pin_error = "cpu " + std::to_string(options.cpu) + " beyond CPU_SETSIZE";
    } else {
      CPU_SET(static_cast<std::size_t>(options.cpu), &set);
      const int rc = pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
      if (rc == 0) {
        setup.cpu_pinned = true;
      } else {
        setup.cpu_pin_error = errno_text(rc);
      }
    }
  }
  return setup;
}

RealtimeSetup try_realtime(int priority) {
  return try_realtime(RealtimeOptions{.priority = priority});
}

RealtimeLimits realtime_limits() {
  return RealtimeLimits{.rtprio = soft_limit(RLIMIT_RTPRIO),
                        .memlock_bytes = soft_limit(RLIMIT_MEMLOCK),
                        .cap_sys_nice = has_effective_capability(CAP_SYS_NICE),
                        .cap_ipc_lock = has_effective_capability(CAP_IPC_LOCK),
                        .root = geteuid() == 0};
}

RealtimeSetup probe_realtime(const RealtimeOptions& options) {
  RealtimeSetup setup;
  std::thread([&] {
    setup = try_realtime(options);
    if (setup.memory_locked) (void)munlockall();
  }).join();
  return setup;
}

}  // namespace hilstation::daemon
