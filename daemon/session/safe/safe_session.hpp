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
//
// It runs through the session skeleton (daemon/session/session_runner.hpp); this file holds the
// set-up, the first pose, the safe stop and the summary (safe_session.cpp), and its cycle
// (safe_cycle.cpp):
//   read    host faults, the newest pose (its age, extrapolated to the cycle), the newest report
//   update  the law on a fresh pose (Eqs. 3.64-3.73) and the firing table; else all closed
//   write   host valve faults, the interlock, the checks that end the session, send, telemetry

#include <filesystem>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <spdlog/logger.h>

#include "controllers/safe/safe_gains.hpp"
#include "daemon/config/safe_config.hpp"
#include "daemon/core/fault_spec.hpp"
#include "daemon/session/board_session.hpp"
#include "daemon/session/host_faults.hpp"
#include "daemon/session/safe/safe_ports.hpp"
#include "daemon/session/safe/safe_pose_feed.hpp"
#include "daemon/session/safe/safe_telemetry.hpp"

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
// (reports ignored). Throws std::invalid_argument naming the first one that does not apply.
void validate_safe_host_faults(const std::vector<FaultSpec>& faults);

// Runs one session into config.out_dir and returns the process exit code (as RWA: 0 completed,
// 2 safe stop on a fault, 128 + signal). Throws on startup errors (bad config, no board, no
// camera).
int run_safe_session(const SafeRunRequest& request);

// The 3 m x 2 m glass table, centred on the origin (docs/vision.md): a pose estimate beyond it is
// a tracking failure or a platform about to fall off; either way the session stops. A target
// keeps the platform's radius clear of the edges.
inline constexpr double kTableHalfX_m = 1.5;
inline constexpr double kTableHalfY_m = 1.0;
inline constexpr double kTargetEdgeMargin_m = 0.2;

class SafeSession final : public BoardSession<SafeTelemetryLayout, ValvePort> {
 public:
  // Checks the request and the gains, opens the run directory. Throws naming what is wrong.
  explicit SafeSession(const SafeRunRequest& request);

  // Runs the skeleton, writes summary.json and the plots; the exit code.
  int run();

  // SessionBody
  void open() override;
  bool prepare() override;
  std::string prepare_failure() const override;
  void on_start(timing::TimePoint start,
                const drivers::LatestValue<TimingSnapshot>& loop) override;
  // CyclePhases (safe_cycle.cpp)
  CycleResult read(const CycleTick& tick) noexcept override;
  CycleResult update(const CycleTick& tick) noexcept override;
  CycleResult write(const CycleTick& tick) noexcept override;

 private:
  std::string progress_text(const SafeTelemetry& r) const override;
  void close() override;
  // The console (BoardSession's LiveSession).
  void status_identity(nlohmann::ordered_json& status) const override;
  void status_extra(nlohmann::ordered_json& status, bool opened) const override;
  void check_host_faults_of(std::span<const FaultSpec> faults) const override;
  std::optional<std::string> check_target(const SessionCommand& command) const override;
  void write_summary(const SessionOutcome& outcome, const drivers::LinkStats& link) override;
  [[nodiscard]] bool camera_emulated() const noexcept {
    return simulate() || request_.start_emulator || cfg_.camera == "emulate";
  }
  [[nodiscard]] double camera_latency_ms() const noexcept {
    return cfg_.camera_latency_ms.value_or(camera_emulated() ? cfg_.bench.camera_latency_ms : 0.0);
  }
  void open_bench();
  void open_link_and_camera();
  [[nodiscard]] std::string stop_check(timing::TimePoint now) const noexcept;

  const SafeRunRequest& request_;
  const SafeConfig& cfg_;
  const controllers::SafeControlProfile profile_;

  // Hardware (open()).
  std::unique_ptr<SafePoseFeed> feed_;
  BenchValvePort* bench_ = nullptr;  // port_ in simulate
  std::unique_ptr<CameraThread> camera_;
  std::string camera_name_;

  // Control-thread state.
  Eigen::Vector2d target_I_m_;  // the profile's until a `target` command
  bool operator_stop_ = false;
  std::uint64_t last_report_generation_ = 0;
  timing::TimePoint last_report_at_{};
  std::uint32_t report_flags_ = 0;
  std::uint8_t applied_mask_ = 0;
  std::uint8_t sent_mask_ = 0;
  std::uint8_t stuck_mask_ = 0;  // state of each stuck valve, taken when it stuck
  std::uint8_t stuck_valves_ = 0;
  PoseEstimate last_estimate_;
  vision::CaptureStats camera_stats_;  // taken before the camera thread stops
  std::uint64_t camera_frame_errors_ = 0;

  // Handed from phase to phase within one cycle.
  SafeTelemetry rec_;
  ActiveHostFaults faults_;
  bool pose_fresh_ = false;
  controllers::SafePose pose_{};
};

}  // namespace hilstation::daemon
