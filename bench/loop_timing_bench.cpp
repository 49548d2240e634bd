// Control-loop timing on this machine: the real SteadyClock Scheduler at 100 Hz and 1 kHz, with
// try_realtime() (SCHED_FIFO, mlockall, 1 ns timer slack), each cycle doing what a control cycle
// does with data (read a LatestValue, a little arithmetic, push a telemetry record into the SPSC
// queue that a logger thread drains). Prints wake latency, execution time, overruns, slips and
// drift, the control thread's CPU use and the load average at the start of each rate. It reports
// numbers; it never passes or fails (design.md §9).
//
//   loop_timing_bench [--seconds N] [--priority P] [--no-realtime] [--spin-margin-us N]
//                     [--relative-baseline]
//
// --spin-margin-us makes the wait hybrid (LoopTiming::spin_margin: sleep to N µs before each
// deadline, then spin), 0-999 µs so that it stays below the 1 ms period (refused otherwise).
// --relative-baseline also runs a NASA 42-style loop (work, then a relative 10 ms sleep) for the
// same duration, to show the drift that absolute deadlines avoid.

#include <sys/utsname.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <thread>

#include "daemon/core/realtime.hpp"
#include "daemon/core/scheduler.hpp"
#include "daemon/core/spsc_queue.hpp"
#include "drivers/latest_value.hpp"
#include "timing/clock.hpp"

namespace {

using namespace std::chrono_literals;
using hilstation::daemon::CycleResult;
using hilstation::drivers::LatestValue;
using hilstation::daemon::LoopTiming;
using hilstation::daemon::Scheduler;
using hilstation::daemon::SpscQueue;
using hilstation::timing::SteadyClock;
using hilstation::timing::TimePoint;
using hilstation::daemon::TimingSnapshot;
using hilstation::timing::TimingSummary;

struct Options {
  int seconds = 60;
  int priority = 80;
  bool realtime = true;
  bool relative_baseline = false;
  std::chrono::microseconds spin_margin{0};
};

struct WheelSample {  // stands in for the I/O thread's latest wheel speeds
  double wheel_speed_rad_s[4]{};
  std::int64_t t_rx_ns = 0;
};

struct TelemetryRecord {  // stands in for one recorder row
  std::uint64_t cycle = 0;
  std::int64_t t_ns = 0;
  double torque_cmd_Nm[4]{};
};

void print_summary_row(const char* name, const TimingSummary& s) {
  std::printf("  %-14s p50 %9.1f  p99 %9.1f  p99.9 %9.1f  max %9.1f  mean %9.1f  (us)\n", name,
              s.p50_us, s.p99_us, s.p999_us, s.max_us, s.mean_us);
}

std::string load_average() {
  std::ifstream in("/proc/loadavg");
  std::string one, five, fifteen;
  in >> one >> five >> fifteen;
  return one + " " + five + " " + fifteen;
}

std::chrono::nanoseconds thread_cpu_time() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return std::chrono::seconds{ts.tv_sec} + std::chrono::nanoseconds{ts.tv_nsec};
}

void run_scheduler(std::chrono::nanoseconds period, const Options& options,
                   SpscQueue<TelemetryRecord>& queue, const LatestValue<WheelSample>& wheels) {
  const std::string load = load_average();
  const auto cpu_before = thread_cpu_time();
  SteadyClock clock;
  Scheduler scheduler(clock, LoopTiming{.period = period,
                                        .max_duration = std::chrono::seconds{options.seconds},
                                        .spin_margin = options.spin_margin});
  double state = 0.0;
  std::uint64_t stale = 0;
  std::uint64_t last_generation = 0;
  const auto snapshot =
      scheduler.run([&](TimePoint now, std::chrono::nanoseconds dt, std::uint64_t index) {
        const auto sample = wheels.try_get_newer(last_generation);
        if (sample) {
          last_generation = sample->generation;
        } else {
          ++stale;
        }
        TelemetryRecord record{.cycle = index, .t_ns = now.time_since_epoch().count()};
        const double dt_s = std::chrono::duration<double>(dt).count();
        for (int k = 0; k < 4; ++k) {  // a few hundred flops, like a small control law
          for (int i = 0; i < 16; ++i) {
            state = state * 0.999 + std::sin(state + dt_s * (k + i));
          }
          record.torque_cmd_Nm[k] = state;
        }
        queue.try_push(record);
        return CycleResult::Ok;
      });
  const auto cpu = thread_cpu_time() - cpu_before;

  const double rate_Hz = 1e9 / static_cast<double>(period.count());
  std::printf("\n%.0f Hz (period %.3f ms) for %d s, spin margin %lld us, policy %s, stop %s\n",
              rate_Hz, static_cast<double>(period.count()) / 1e6, options.seconds,
              static_cast<long long>(options.spin_margin.count()),
              std::string(hilstation::daemon::to_string(snapshot.overrun_policy)).c_str(),
              std::string(hilstation::daemon::to_string(snapshot.stop_reason)).c_str());
  std::printf("  load average at start %s\n", load.c_str());
  print_summary_row("wake latency", snapshot.wake_latency);
  print_summary_row("execution", snapshot.execution);
  std::printf("  cycles %llu  overruns %llu  slips %llu  max consecutive overruns %llu\n",
              static_cast<unsigned long long>(snapshot.cycles),
              static_cast<unsigned long long>(snapshot.overruns),
              static_cast<unsigned long long>(snapshot.slips),
              static_cast<unsigned long long>(snapshot.max_consecutive_overruns));
  std::printf(
      "  elapsed %.6f s  drift %.3f ms  (telemetry dropped %llu, stale wheel samples %llu)\n",
      snapshot.elapsed_s, snapshot.drift_ms, static_cast<unsigned long long>(queue.dropped()),
      static_cast<unsigned long long>(stale));
  const double cpu_s = hilstation::timing::to_s(cpu);
  std::printf("  control thread CPU %.3f s = %.2f %% of one core\n", cpu_s,
              100.0 * cpu_s / options.seconds);
  std::fflush(stdout);
}

// NASA 42 REAL mode: do the work, then sleep the period relative to now.
void run_relative_baseline(std::chrono::nanoseconds period, int seconds) {
  SteadyClock clock;
  const TimePoint start = clock.now();
  const auto cycles = static_cast<std::uint64_t>(std::chrono::seconds{seconds} / period);
  double state = 0.0;
  for (std::uint64_t i = 0; i < cycles; ++i) {
    for (int k = 0; k < 64; ++k) {
      state = state * 0.999 + std::sin(state + k);
    }
    const timespec ts{.tv_sec = 0, .tv_nsec = static_cast<long>(period.count())};
    clock_nanosleep(CLOCK_MONOTONIC, 0, &ts, nullptr);
  }
  const auto elapsed = clock.now() - start;
  const auto nominal = period * static_cast<std::int64_t>(cycles);
  std::printf(
      "\nrelative-sleep baseline (42 REAL style) %.0f Hz, %llu cycles: elapsed %.3f s, "
      "drift %.1f ms (%+.2f %%)%s\n",
      1e9 / static_cast<double>(period.count()), static_cast<unsigned long long>(cycles),
      hilstation::timing::to_s(elapsed), hilstation::timing::to_ms(elapsed - nominal),
      100.0 * static_cast<double>((elapsed - nominal).count()) /
          static_cast<double>(nominal.count()),
      state == 12345.0 ? " " : "");
}

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      return colon == std::string::npos ? line : line.substr(colon + 2);
    }
  }
  return "unknown";
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--seconds" && i + 1 < argc) {
      o.seconds = std::max(1, std::atoi(argv[++i]));
    } else if (arg == "--priority" && i + 1 < argc) {
      o.priority = std::atoi(argv[++i]);
    } else if (arg == "--no-realtime") {
      o.realtime = false;
    } else if (arg == "--relative-baseline") {
      o.relative_baseline = true;
    } else if (arg == "--spin-margin-us" && i + 1 < argc) {
      const int margin_us = std::atoi(argv[++i]);
      if (margin_us < 0 || margin_us > 999) {
        std::fprintf(stderr, "--spin-margin-us %d: must be 0-999 (below the 1 ms period)\n",
                     margin_us);
        std::exit(2);
      }
      o.spin_margin = std::chrono::microseconds{margin_us};
    } else {
      std::fprintf(stderr,
                   "usage: %s [--seconds N] [--priority P] [--no-realtime] [--spin-margin-us N] "
                   "[--relative-baseline]\n",
                   argv[0]);
      std::exit(arg == "--help" || arg == "-h" ? 0 : 2);
    }
  }
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  const Options options = parse(argc, argv);

  utsname uts{};
  uname(&uts);
  std::printf("loop_timing_bench: %ld CPUs, kernel %s, CPU %s\n", sysconf(_SC_NPROCESSORS_ONLN),
              uts.release, cpu_model().c_str());

  // The logger and the producer of wheel samples start before try_realtime(), so that they stay
  // SCHED_OTHER (threads inherit the creating thread's policy).
  SpscQueue<TelemetryRecord> queue(4096);
  LatestValue<WheelSample> wheels;
  std::atomic<bool> done{false};
  std::thread logger([&] {
    TelemetryRecord record;
    std::uint64_t drained = 0;
    while (!done.load(std::memory_order_relaxed)) {
      while (queue.try_pop(record)) {
        ++drained;
      }
      std::this_thread::sleep_for(5ms);
    }
    while (queue.try_pop(record)) {
      ++drained;
    }
    std::printf("\nlogger drained %llu telemetry records\n",
                static_cast<unsigned long long>(drained));
  });
  std::thread io([&] {  // a 100 Hz "serial" producer
    SteadyClock clock;
    TimePoint next = clock.now();
    double speed = 0.0;
    while (!done.load(std::memory_order_relaxed)) {
      speed += 0.01;
      wheels.set(WheelSample{.wheel_speed_rad_s = {speed, speed, speed, speed},
                             .t_rx_ns = clock.now().time_since_epoch().count()});
      next += 10ms;
      clock.sleep_until(next);
    }
  });

  bool fifo = false;
  if (options.realtime) {
    const auto rt = hilstation::daemon::try_realtime(options.priority);
    fifo = rt.sched_fifo;
    std::printf("realtime: %s\n", rt.summary().c_str());
  } else {
    std::printf("realtime: not requested (--no-realtime)\n");
  }
  std::printf("sched_fifo: %s\n", fifo ? "yes" : "no");
  std::fflush(stdout);

  run_scheduler(10ms, options, queue, wheels);
  run_scheduler(1ms, options, queue, wheels);
  if (options.relative_baseline) {
    run_relative_baseline(10ms, options.seconds);
  }

  done.store(true);
  io.join();
  logger.join();
  return 0;
}
