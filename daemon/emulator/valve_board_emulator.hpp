#pragma once
// The SAFE valve board (thesis §3.3.1: the dsPIC30 "Thruster Management" driving eight Clippard
// solenoid valves) as the emulator process and the offline session run it (docs/emulator.md,
// "The valve board"). Built on daemon/emulator/board_core.hpp, which does the id filter, hello,
// heartbeat, arm, watchdog, talking/silent, status and the fault clock.
//
// Physics: a sim::ValveBank (opening/closing delay, minimum on-time, opposing-side interlock)
// stepped at a fixed period 1/physics_rate_Hz on the board's time axis, lazily caught up to
// `now` in whole steps. physics_time() is the start of the current step; valves_open() is the
// state over [physics_time, physics_time + period). A command that arrives inside a step is
// applied at the start of the next one (the firmware samples its command once per step).
//
// Valve rules (on top of the board rules):
//   * ValveCommand while armed: applied (through the interlock, then the bank), feeds the
//     watchdog, answered with ValveReport{ack_seq = its seq, applied_mask = valves open now};
//   * a mask that opens both sides of an axis (L and R, or B and T): that axis closed, the
//     other applied, kInterlock in the answer, counted in commands_interlocked;
//   * ValveCommand while disarmed: not applied (all closed), answered with kWatchdogClosed;
//   * watchdog expiry: all commanded closed (the valves close after their closing delay),
//     kWatchdogClosed in reports, kWatchdogActive in BoardStatus, trip counted;
//   * valveN:stuck: valve N holds the open/closed state it had when the fault began, whatever
//     the coil; valveN:fail: valve N stays closed; kFault (report and BoardStatus) while a
//     faulted valve differs from what the firmware commands;
//   * board:silent: nothing transmitted, the watchdog and the valves go on;
//   * wheel messages are ignored (counted received, no answer).

#include <array>
#include <chrono>
#include <cstdint>
#include <optional>
#include <vector>

#include "daemon/core/fault_spec.hpp"
#include "daemon/emulator/board_core.hpp"
#include "daemon/emulator/radio_options.hpp"
#include "protocol/messages.hpp"
#include "sim/safe/valve_bank.hpp"
#include "timing/clock.hpp"

namespace hilstation::daemon {

struct ValveBoardConfig {
  std::uint8_t board_id = 2;
  sim::ValveTiming timing;
  std::chrono::nanoseconds watchdog_timeout = std::chrono::milliseconds(250);
  double physics_rate_Hz = 1000.0;
  double report_rate_Hz = 0.0;  // 0: answer commands only
  double status_rate_Hz = 1.0;  // BoardStatus rate; 0: never
  std::vector<FaultSpec> faults;  // valve and board faults are used, the others ignored
  FaultClock fault_clock = FaultClock::Session;
  std::array<std::uint8_t, 3> firmware_version{1, 0, 0};
};

// commands_* count ValveCommand frames (a valve mask is always valid: none is refused).
struct ValveBoardStats : BoardStats {
  std::uint64_t commands_interlocked = 0;  // applied with one axis closed by the interlock
  bool operator==(const ValveBoardStats&) const = default;
};

class ValveBoardEmulator final : public BoardCore {
 public:
  // Asserts on a config it cannot run (physics rate <= 0, bad timing); the CLI validates first.
  ValveBoardEmulator(ValveBoardConfig config, timing::TimePoint power_on);

  // receive(), on_frame(), tick(), next_deadline(), host_lost() (all valves commanded closed,
  // disarmed), fault_origin(), armed() and watchdog_active() come from BoardCore; the session
  // start is the first valid ValveCommand.

  // Catches the valves and the watchdog up to `now` in whole physics steps, transmitting
  // nothing (the SAFE bench steps its platform in between).
  void advance_to(timing::TimePoint now) override;

  // Valves open over the current physics step [physics_time, physics_time + period).
  [[nodiscard]] sim::ValveMask valves_open() const noexcept { return open_; }
  // What the firmware applies to the coils: the host's mask after the interlock, all closed
  // while disarmed or after the watchdog (valve faults act below it).
  [[nodiscard]] sim::ValveMask commanded() const noexcept;
  [[nodiscard]] timing::TimePoint physics_time() const noexcept { return physics_time_; }
  [[nodiscard]] std::chrono::nanoseconds physics_period() const noexcept {
    return physics_period_;
  }
  [[nodiscard]] const ValveBoardStats& stats() const noexcept { return stats_; }

 private:
  struct ValveFault {
    std::optional<bool> stuck_open;  // set while valveN:stuck holds the valve
    bool failed = false;             // valveN:fail: stays closed
  };

  [[nodiscard]] protocol::Hello hello() const noexcept override;
  void forget_command(timing::TimePoint now) override;
  void on_board_message(const protocol::Frame& frame, timing::TimePoint now,
                        std::vector<protocol::Frame>& out) override;
  void send_report(timing::TimePoint now, std::vector<protocol::Frame>& out) override;
  [[nodiscard]] bool fault_present() const noexcept override;
  [[nodiscard]] BoardStats& stats_storage() noexcept override { return stats_; }

  void step_physics();
  void update_faults(timing::TimePoint t);
  [[nodiscard]] sim::ValveMask apply_faults(const sim::ValveMask& bank_open) const noexcept;
  void on_valve_command(const protocol::Frame& frame, const protocol::ValveCommand& command,
                        timing::TimePoint now, std::vector<protocol::Frame>& out);

  ValveBoardConfig config_;
  std::chrono::nanoseconds physics_period_;
  double physics_dt_s_;
  timing::TimePoint physics_time_;  // start of the current physics step
  sim::ValveBank bank_;
  sim::ValveMask open_;         // valves open over the current step
  sim::ValveMask host_mask_;    // the host's last applied mask, after the interlock
  bool interlocked_ = false;    // the interlock closed an axis of that mask
  std::array<ValveFault, sim::kSafeThrusterCount> faults_{};
  ValveBoardStats stats_;
};

// The valve board with the watchdog of `options`, the given valve timing and the board-side
// faults. Physics, report and status rates keep ValveBoardConfig's defaults.
ValveBoardConfig valve_board_config(const RadioOptions& options, sim::ValveTiming timing,
                                    std::vector<FaultSpec> faults);

}  // namespace hilstation::daemon
