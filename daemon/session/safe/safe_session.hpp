#pragma once
// The SAFE air-bed session (thesis §3.3; design.md §3): the overhead camera's frames are tracked
// into the platform's pose, the sliding-mode law of the configuration (Eqs. 3.65-3.67 or
// 3.68-3.73) turns the body-frame errors (Eq. 3.64) into on/off thrust per axis, the firing
// table and the interlock turn that into a valve mask, and the mask goes to the valve board at
// the control rate. `hilstation simulate` runs the same cycle with the board, the platform and
// the camera emulated in process on a manual clock.
//
// Safety: a pose older than camera.pose_timeout_s is never used: all valves are commanded
// closed in that same cycle (LEDs lost, camera stalled, host camera:drop) and control resumes
// with the next fresh pose. No pose for camera.lost_s, no valve report for link.report_timeout_s,
// a dead link, a non-finite value, the platform leaving the table, or SIGINT/SIGTERM end the
// session: all valves closed, acknowledged by the board (or closed by its watchdog).

#include <filesystem>
#include <string>
#include <vector>

#include "daemon/config/safe_config.hpp"
#include "daemon/core/fault_spec.hpp"
#include "daemon/session/session_support.hpp"

namespace hilstation::daemon {

struct SafeRunRequest {
  SafeConfig config;
  SessionMode mode = SessionMode::Hil;
  bool start_emulator = false;              // --emulate: spawn `hilstation emulate safe`
  std::filesystem::path hilstation_binary;  // the executable to spawn the emulator from
  std::vector<FaultSpec> host_faults;       // applied by the daemon
  std::vector<std::string> board_faults;    // handed to the (emulated) board and camera
  bool progress = true;
};

// Host-side faults a SAFE session applies: valveN:fail / valveN:stuck on the mask it sends,
// camera:drop (frames ignored), link:loss / link:drop (commands not sent), board:silent
// (reports ignored). Throws std::runtime_error naming the first one that does not apply.
void validate_safe_host_faults(const std::vector<FaultSpec>& faults);

// Runs one session into config.out_dir and returns the process exit code (as RWA: 0 completed,
// 2 safe stop on a fault, 128 + signal). Throws on startup errors (bad config, no board, no
// camera).
int run_safe_session(const SafeRunRequest& request);

}  // namespace hilstation::daemon
