#pragma once
// The RWA HIL session (thesis §4.3, §4.5; design.md §3): the daemon integrates the spacecraft,
// evaluates the attitude law at a fixed rate, sends float32 voltages to the wheel board and
// feeds the reaction torque differentiated from the tachometer speeds back into the model.
// The same session runs offline (`hilstation simulate`) with the board emulated in process and
// a manual clock: one code path, two clocks (design.md §4).

#include <filesystem>
#include <string>
#include <vector>

#include "daemon/config/rwa_config.hpp"
#include "daemon/core/fault_spec.hpp"
#include "daemon/session/session_support.hpp"

namespace hilstation::daemon {


struct RwaRunRequest {
  RwaConfig config;
  SessionMode mode = SessionMode::Hil;
  bool start_emulator = false;            // --emulate: spawn `hilstation emulate rwa`
  std::filesystem::path hilstation_binary;  // the executable to spawn the emulator from
  std::vector<FaultSpec> host_faults;     // applied by the daemon
  std::vector<std::string> board_faults;  // handed to the (emulated) board
  std::string scenario;                   // thesis preset name, for the summary
  bool progress = true;                   // a progress line on stderr
};

// Runs one session into config.out_dir and returns the process exit code:
// 0 completed, 2 safe stop on a fault (link lost, non-finite value, overspeed, ...),
// 130/143 stopped by SIGINT/SIGTERM. Throws on startup errors (bad config, no board).
int run_rwa_session(const RwaRunRequest& request);

}  // namespace hilstation::daemon
