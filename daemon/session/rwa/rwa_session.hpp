#pragma once
// The RWA HIL session (thesis §4.3, §4.5; design.md §3): the daemon integrates the spacecraft,
// evaluates the attitude law at a fixed rate, sends float32 voltages to the wheel board and
// feeds the reaction torque differentiated from the tachometer speeds back into the model.
// The same session runs offline (`hilstation simulate`) with the board emulated in process and
// a manual clock: one code path, two clocks (design.md §4).
//
// It runs through the session skeleton (daemon/session/session_runner.hpp); this file holds the
// set-up, the spin-up, the safe stop and the summary (rwa_session.cpp), and its cycle
// (rwa_cycle.cpp):
//   read    newest tachometer report -> smoothed speed and acceleration -> reaction torque
//           (Eq. S-1) -> the simulated spacecraft over one period (Eqs. 4.4, 4.7)
//   update  controllability of the healthy wheels, attitude law (Eqs. 4.29-4.40 or 4.60) and
//           its voltages (Eq. 4.28)
//   write   offset compensation, host faults, the safe command (drivers::WheelCommand), send,
//           telemetry, and the checks that end the session in its safe state.

#include <array>
#include <atomic>
#include <filesystem>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <spdlog/logger.h>

#include "controllers/common/alpha_beta_estimator.hpp"
#include "controllers/rwa/attitude_command.hpp"
#include "controllers/rwa/controllability.hpp"
#include "controllers/rwa/slew_guidance.hpp"
#include "controllers/rwa/wheel_distribution.hpp"
#include "controllers/rwa/wheel_offset_observer.hpp"
#include "daemon/config/rwa_config.hpp"
#include "daemon/core/fault_spec.hpp"
#include "daemon/session/board_session.hpp"
#include "daemon/session/host_faults.hpp"
#include "daemon/session/rwa/rwa_model.hpp"
#include "daemon/session/rwa/rwa_ports.hpp"
#include "daemon/session/rwa/rwa_telemetry.hpp"
#include "sim/attitude/spacecraft.hpp"

namespace hilstation::daemon {

struct RwaRunRequest {
  RwaConfig config;
  SessionMode mode = SessionMode::Hil;
  bool start_emulator = false;              // --emulate: spawn `hilstation emulate rwa`
  std::filesystem::path hilstation_binary;  // the executable to spawn the emulator from
  std::vector<FaultSpec> host_faults;       // applied by the daemon
  std::vector<std::string> board_faults;    // handed to the (emulated) board
  std::string scenario;                     // thesis preset name, for the summary
  bool progress = true;                     // a progress line on stderr
  // The spacecraft model's RK4 step (at most; a whole number of steps fills each period). Unset:
  // kSpacecraftStep_s in simulate, kHilSpacecraftStep_s in HIL. For step-size studies
  // (bench/rwa_step_bench).
  std::optional<double> spacecraft_step_s;
};

// The spacecraft's RK4 step in `simulate`: one step a control period up to 50 Hz. From the
// step-size study in docs/performance.md ("simulate speed"): over 60 s the model alone at 20 ms
// is within 2e-7 deg of 0.5 ms steps (Eqs. 4.4, 4.7, S-1 with the inputs held over the period),
// and in the loop the step changes no more than moving the initial attitude by 1e-12 does.
inline constexpr double kSpacecraftStep_s = 0.02;
// In `run` (HIL) the step stays at 2 ms: with one 20 ms step, the emulated 4.68 session missed
// its bands in 3 runs of 3 (chatter 0.043-0.046 against 0.04, offset estimate peak 0.15 V against
// 0.1 +- 0.03 V; docs/performance.md "RWA HIL sessions against the emulator") and held them at
// 2 ms; the HIL loop has microseconds to spare for the ten steps.
inline constexpr double kHilSpacecraftStep_s = 0.002;

// Runs one session into config.out_dir and returns the process exit code:
// 0 completed, 2 safe stop on a fault (link lost, non-finite value, overspeed, ...),
// 130/143 stopped by SIGINT/SIGTERM. Throws on startup errors (bad config, no board).
int run_rwa_session(const RwaRunRequest& request);

class RwaSession final : public BoardSession<RwaTelemetryLayout, WheelPort> {
 public:
  // Checks the request (host faults, link budget, the spacecraft model), builds the model, the
  // law and the estimators and opens the run directory. Throws naming what is wrong.
  explicit RwaSession(const RwaRunRequest& request);

  // Runs the skeleton, writes summary.json and the plots; the exit code.
  int run();

  // SessionBody
  void open() override;
  bool prepare() override;
  std::string prepare_failure() const override;
  // CyclePhases (rwa_cycle.cpp)
  CycleResult read(const CycleTick& tick) noexcept override;
  CycleResult update(const CycleTick& tick) noexcept override;
  CycleResult write(const CycleTick& tick) noexcept override;

 private:
  std::string progress_text(const RwaTelemetry& r) const override;
  void write_summary(const SessionOutcome& outcome, const drivers::LinkStats& link) override;
  // The console (BoardSession's LiveSession).
  void status_identity(nlohmann::ordered_json& status) const override;
  void status_extra(nlohmann::ordered_json& status, bool opened) const override;
  void check_host_faults_of(std::span<const FaultSpec> faults) const override;
  std::optional<std::string> check_target(const SessionCommand& command) const override;
  // A `target` or `stop` command, at the start of a cycle (control thread).
  void apply_command(const SessionCommand& command) noexcept;
  void read_report(const std::optional<drivers::Versioned<drivers::WheelReport>>& report) noexcept;
  void check_controllability() noexcept;
  // events.log when a wheel's speed falls so low that the voltage holding it lies inside the
  // driver's dead zone (Table 4.1: the wheel then gets torque only in pulses, zero included),
  // nears its speed limit (the limiter takes the torque), or leaves either: the momentum a long
  // session gathers drifts the wheels there.
  void check_wheel_speeds() noexcept;
  [[nodiscard]] CycleResult check_safety(bool finite) noexcept;

  // Set-up (constructor).
  const RwaRunRequest& request_;
  const RwaConfig& cfg_;
  const int n_;
  const controllers::WheelDistribution A_;
  const sim::SpacecraftParams params_;
  const sim::SpacecraftModel model_;
  const std::vector<sim::WheelMotorParams> motors_;
  const controllers::WheelVector bias_rad_s_;
  AttitudeLawVariant law_;
  const double voltage_limit_V_;
  const double offset_observer_Hz_;
  std::vector<controllers::WheelOffsetObserver> offset_observers_;
  std::vector<controllers::AlphaBetaEstimator> estimators_;  // tachometer speed -> rate
  const int substeps_;
  const controllers::SlewLimits slew_limits_;
  bool spin_up_reached_ = true;

  // Control-thread state.
  sim::SpacecraftState x_;
  std::optional<controllers::EigenaxisSlew> guidance_;  // to target_q_, from guidance_start_s_
  sim::Quaternion target_q_ = sim::quat_identity();     // L until a `target` command
  double guidance_start_s_ = 0.0;
  bool operator_stop_ = false;
  std::atomic<int> controllability_rank_{3};  // for the console's status
  Eigen::Vector3d omega_dot_prev_ = Eigen::Vector3d::Zero();
  std::array<double, sim::kMaxWheels> held_V_{};  // a stuck wheel's command
  std::array<double, sim::kMaxWheels> last_V_{};
  std::array<bool, sim::kMaxWheels> was_stuck_{};
  std::array<bool, sim::kMaxWheels> board_reports_failed_{};  // from the newest fresh report
  std::array<bool, sim::kMaxWheels> offset_reported_{};
  enum class SpeedZone : std::uint8_t { Unknown, Clear, DeadZone, NearLimit };
  std::array<SpeedZone, sim::kMaxWheels> speed_zone_{};  // Unknown until clear of both once
  std::array<double, sim::kMaxWheels> clear_since_s_{};  // when the speed last left a zone's band
  std::array<double, sim::kMaxWheels> offset_max_abs_V_{};
  std::uint64_t last_generation_ = 0;
  // The cycle each recent command went out in, by sequence number: a report's ack_seq then says
  // how many periods separate its sample from the previous report's (the speed estimators'
  // span), whichever cycle the radio delivered it in.
  struct SentCommand {
    std::uint16_t seq = 0;
    std::uint64_t cycle = 0;
    bool valid = false;
  };
  std::array<SentCommand, 16> sent_commands_{};
  std::optional<std::uint64_t> last_sample_cycle_;  // of the previous report's command
  double last_report_s_ = 0.0;
  controllers::WheelMask believed_healthy_;
  controllers::ControllabilityReport controllability_;
  controllers::ControllabilityReport worst_controllability_;
  double worst_controllability_t_s_ = 0.0;

  // Handed from phase to phase within one cycle.
  RwaTelemetry rec_;
  ActiveHostFaults faults_;
  controllers::AttitudeError error_;
  controllers::AttitudeCommand command_;
};

}  // namespace hilstation::daemon
