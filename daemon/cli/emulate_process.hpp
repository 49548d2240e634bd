#pragma once
// The command-line half of every `hilstation emulate <board>`: the options every board shares
// (radio, watchdog, faults, time scale, log), added to a subcommand, and the run wrapper that maps
// an emulator's exceptions to its exit code. The process loop itself is
// daemon/emulator/board_process_loop.

#include <functional>
#include <string>

#include <CLI/CLI.hpp>
#include <spdlog/logger.h>

#include "daemon/emulator/board_process_loop.hpp"

namespace hilstation::daemon {

// What differs between boards in the help of the shared options.
struct ProcessOptionHelp {
  std::string command_name;  // the frame the watchdog waits for, e.g. "wheel_voltage"
  std::string safe_state;    // what the watchdog does, e.g. "0 V"
  std::string fault_kinds;   // the list after "TARGET:KIND[=VALUE]@START[-END], repeatable: "
};

void add_process_options(CLI::App& cmd, ProcessOptions& o, const ProcessOptionHelp& help);

// Makes the logger of `o` (stderr or --log), runs `emulate` with it and maps its exceptions to
// the exit code: 2 for std::invalid_argument (a bad option or fault spec), 1 for the others (the
// pty or a port could not be created). Errors go to the log, and to stderr when the log is a file.
void run_emulator(const ProcessOptions& o, const std::string& name, int& exit_code,
                  const std::function<int(spdlog::logger&)>& emulate);

}  // namespace hilstation::daemon
