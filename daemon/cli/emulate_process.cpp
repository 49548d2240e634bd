#include "daemon/cli/emulate_process.hpp"

#include <cstdio>
#include <stdexcept>

#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>

namespace hilstation::daemon {
namespace {

std::shared_ptr<spdlog::logger> make_logger(const ProcessOptions& o) {
  spdlog::sink_ptr sink;
  if (o.log_file.empty()) {
    sink = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
  } else {
    sink = std::make_shared<spdlog::sinks::basic_file_sink_mt>(o.log_file, true);
  }
  auto logger = std::make_shared<spdlog::logger>("emulate", sink);
  logger->set_level(spdlog::level::from_str(o.log_level));
  logger->flush_on(spdlog::level::info);
  return logger;
}

void add_radio_options(CLI::App& cmd, ProcessOptions& o) {
  cmd.add_option("--baud", o.baud_Bd, "Radio baud rate [Bd]; a byte takes 10/baud s (0: no pacing)")
      ->check(CLI::Range(0.0, 1e8))
      ->capture_default_str();
  cmd.add_option("--latency-ms", o.board.latency_ms, "One-way radio latency [ms], each direction")
      ->check(CLI::Range(0.0, 1e5))
      ->capture_default_str();
  cmd.add_option("--jitter-ms", o.board.jitter_ms,
                 "Extra one-way latency, uniform in [0, J] per frame [ms]")
      ->check(CLI::Range(0.0, 1e5))
      ->capture_default_str();
  cmd.add_option("--loss", o.board.loss, "Probability that a frame is lost, each direction")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd.add_option("--corrupt", o.board.corrupt, "Probability that a byte gets one bit flipped")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd.add_option("--seed", o.board.seed, "Seed of the noise, loss and corruption generators")
      ->capture_default_str();
}

void add_run_options(CLI::App& cmd, ProcessOptions& o) {
  cmd.add_option("--time-scale", o.time_scale,
                 "Emulated seconds per wall-clock second (>1: faster than real time)")
      ->check(CLI::Range(0.01, 1000.0))
      ->capture_default_str();
  cmd.add_option("--chunk-ms", o.chunk_ms,
                 "Byte deliveries wake the loop at most once per this many ms (bytes reach the "
                 "host at most this late, in chunks; 0: every byte on time)")
      ->check(CLI::Range(0.0, 100.0))
      ->capture_default_str();
  cmd.add_option("--duration-s", o.duration_s,
                 "Exit after this many emulated seconds (0: until the host closes the pty or "
                 "SIGINT/SIGTERM)")
      ->check(CLI::Range(0.0, 1e9))
      ->capture_default_str();
  cmd.add_option("--realtime-priority", o.realtime_priority,
                 "SCHED_FIFO priority of the board loop, as a board's microcontroller that never "
                 "stalls (0: normal scheduling; refused without rights, logged)")
      ->check(CLI::Range(0, 99))
      ->capture_default_str();
  cmd.add_flag("--stay", o.stay, "Keep running when the host closes the pty (wait for the next)");
  cmd.add_option("--log", o.log_file, "Log to this file instead of stderr");
  cmd.add_option("--log-level", o.log_level, "trace, debug, info, warn, error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}))
      ->capture_default_str();
}

}  // namespace

void add_process_options(CLI::App& cmd, ProcessOptions& o, const ProcessOptionHelp& help) {
  add_radio_options(cmd, o);
  cmd.add_option("--watchdog-ms", o.board.watchdog_ms,
                 "Command watchdog: no valid " + help.command_name + " for this long -> " + help.safe_state +
                     " [ms]")
      ->check(CLI::Range(1.0, 1e6))
      ->capture_default_str();
  cmd.add_option("--fault", o.faults,
                 "Board-side fault TARGET:KIND[=VALUE]@START[-END], repeatable: " +
                     help.fault_kinds)
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  cmd.add_option("--fault-clock", o.fault_clock,
                 "Fault times count from: session (first valid " + help.command_name +
                     ") or start (emulator start)")
      ->check(CLI::IsMember({"session", "start"}))
      ->capture_default_str();
  add_run_options(cmd, o);
}

void run_emulator(const ProcessOptions& o, const std::string& name, int& exit_code,
                  const std::function<int(spdlog::logger&)>& emulate) {
  auto logger = make_logger(o);
  const auto report = [&](const char* what) {
    logger->error("emulate {}: {}", name, what);
    if (!o.log_file.empty()) std::fprintf(stderr, "hilstation emulate %s: %s\n", name.c_str(), what);
  };
  try {
    exit_code = emulate(*logger);
  } catch (const std::invalid_argument& e) {
    report(e.what());
    exit_code = 2;
  } catch (const std::exception& e) {
    report(e.what());
    exit_code = 1;
  }
  logger->flush();
}

}  // namespace hilstation::daemon
