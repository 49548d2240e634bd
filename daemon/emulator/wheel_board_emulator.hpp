#pragma once
// The reaction-wheel board as the emulator process runs it (design.md §7, docs/emulator.md): a
// state machine fed with wire bytes or decoded frames and the time they arrived, producing the
// frames the board would transmit. No I/O, no clock of its own (every call takes `now`), no
// logging; randomness from an injected, seeded engine. The process loop is emulate_command.cpp.
//
// Physics: every wheel is a sim::WheelBenchStep bench wheel (static bench, Eq. 4.26 solved
// exactly over each step with the voltage held, stiction and the speed limiter as events),
// stepped at a fixed period 1/physics_rate_Hz on the board's own time axis. Steps are taken
// lazily: before any input is handled or output produced, the physics is caught up to `now` in
// whole fixed steps. The result is the same as a loop waking at
// physics_rate_Hz, without the wake-ups. Watchdog expiry and fault edges are resolved at the
// physics step where they fall, however late tick() is called; the steps between them (but
// the tachometer's delayed samples) are taken as one exact step of their total length.
//
// Board rules (docs/emulator.md "Board rules"; the common ones live in daemon/emulator/board_core.hpp):
//   * frames for another board id are ignored; broadcast (255) frames are taken, and so is a
//     Hello addressed to 0 (the host's id: "who is there?", as in the golden vectors);
//   * power-up disarmed; Arm{true} arms and starts the watchdog, Arm{false} disarms (0 V held);
//   * WheelVoltage while armed: applied (after board-side faults; sim applies limits and dead
//     zone), feeds the watchdog, answered with WheelSpeed{ack_seq = its seq};
//   * WheelVoltage while disarmed: not applied (0 V held), not feeding the watchdog, answered
//     with ack_seq = its seq and kWatchdogZeroed on every wheel (0 V instead of the command);
//   * WheelVoltage with a wheel count other than the board's, or a non-finite voltage: refused,
//     not answered, counted in commands_refused;
//   * watchdog: armed and no applied WheelVoltage for watchdog_timeout -> 0 V on every wheel,
//     kWatchdogActive in BoardStatus, kWatchdogZeroed per wheel, trip counted; cleared by the
//     next valid WheelVoltage; Heartbeat does not feed it;
//   * the board transmits nothing until it has received a valid frame addressed to it; then
//     BoardStatus at status_rate_Hz and, if report_rate_Hz > 0, a WheelSpeed whenever none was
//     sent for 1/report_rate_Hz;
//   * board:silent -> nothing is transmitted (the watchdog and the physics go on).

#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <random>
#include <vector>

#include "daemon/core/fault_spec.hpp"
#include "daemon/emulator/board_core.hpp"
#include "daemon/emulator/radio_options.hpp"
#include "protocol/messages.hpp"
#include "sim/attitude/wheel_motor.hpp"
#include "timing/clock.hpp"

namespace hilstation::daemon {

struct WheelBoardConfig {
  std::uint8_t board_id = 1;
  std::vector<sim::WheelMotorParams> wheels =
      std::vector<sim::WheelMotorParams>(3);  // 1..kMaxWheels wheels, wheel 1 first
  std::array<std::uint8_t, 3> firmware_version{1, 0, 0};
  std::chrono::nanoseconds watchdog_timeout = std::chrono::milliseconds(250);
  double physics_rate_Hz = 1000.0;
  double report_rate_Hz = 0.0;             // 0: answer commands only
  double status_rate_Hz = 1.0;             // BoardStatus rate; 0: never
  double tach_quantum_rad_s = 0.1;         // 0: no quantisation
  double tach_noise_rad_s = 0.05;          // Gaussian sigma; 0: no noise
  std::chrono::nanoseconds tach_delay{0};  // measurement to report
  std::vector<FaultSpec> faults;           // wheel and board faults are used, the others ignored
  FaultClock fault_clock = FaultClock::Session;
};

// commands_* count WheelVoltage frames; refused: wrong wheel count or non-finite voltage.
using WheelBoardStats = BoardStats;

// One wheel as the board sees it (for tests and the exit summary).
struct WheelBoardWheel {
  double speed_rad_s = 0.0;    // true rotor speed (not the tachometer reading)
  double voltage_cmd_V = 0.0;  // voltage handed to the motor model (after faults)
  std::uint8_t status = 0;     // protocol::wheel_flag bits as the next report says
  bool operator==(const WheelBoardWheel&) const = default;
};

class WheelBoardEmulator final : public BoardCore {
 public:
  // Asserts on a config it cannot run (no wheels, more than kMaxWheels, rates <= 0); the CLI
  // validates first. `rng` must outlive the board.
  WheelBoardEmulator(WheelBoardConfig config, std::mt19937_64& rng, timing::TimePoint power_on);

  // receive(), on_frame(), tick(), next_deadline(), host_lost(), fault_origin(),
  // session_start(), armed() and watchdog_active() come from BoardCore; the session start is
  // the first valid WheelVoltage.

  [[nodiscard]] std::size_t wheel_count() const noexcept { return wheels_.size(); }
  [[nodiscard]] WheelBoardWheel wheel(std::size_t index) const;
  [[nodiscard]] const WheelBoardStats& stats() const noexcept { return stats_; }
  [[nodiscard]] timing::TimePoint physics_time() const noexcept { return physics_time_; }

 private:
  struct Wheel {
    Wheel(const sim::WheelMotorParams& motor, double dt_s) : params(motor), bench(motor, dt_s) {}
    sim::WheelMotorParams params;
    sim::WheelBenchStep bench;  // params with Kt times bench_scale, over one physics period
    double bench_scale = 1.0;
    double speed_rad_s = 0.0;
    double command_V = 0.0;         // the host's last applied command
    double applied_V = 0.0;         // what the motor model got in the last step
    std::optional<double> stuck_V;  // set while a stuck fault holds the voltage
    sim::WheelFailure failure = sim::WheelFailure::Healthy;
    double scale = 1.0;   // torque effectiveness (wheelN:scale)
    double bias_V = 0.0;  // added to the host's command (wheelN:bias)
  };

  void advance_to(timing::TimePoint now) override;
  [[nodiscard]] protocol::Hello hello() const noexcept override;
  void forget_command(timing::TimePoint now) override;
  void on_board_message(const protocol::Frame& frame, timing::TimePoint now,
                        std::vector<protocol::Frame>& out) override;
  void send_report(timing::TimePoint now, std::vector<protocol::Frame>& out) override;
  [[nodiscard]] bool fault_present() const noexcept override;
  [[nodiscard]] BoardStats& stats_storage() noexcept override { return stats_; }

  [[nodiscard]] bool quiescent() const noexcept;
  // Steps from the last physics step towards `now`: one step, or as many as repeat its inputs.
  void step_physics(timing::TimePoint now);
  // The earliest time after the last physics step at which the physics' inputs can change
  // without a frame: the watchdog (next_deadline()) and the wheel faults' edges.
  [[nodiscard]] std::optional<timing::TimePoint> next_input_change() const noexcept;
  void update_faults(timing::TimePoint t);
  [[nodiscard]] double voltage_of(const Wheel& wheel) const noexcept;
  [[nodiscard]] std::uint8_t wheel_status(const Wheel& wheel) const noexcept;
  [[nodiscard]] float tach_reading(std::size_t wheel, timing::TimePoint now);
  void on_wheel_voltage(const protocol::Frame& frame, const protocol::WheelVoltage& command,
                        timing::TimePoint now, std::vector<protocol::Frame>& out);

  WheelBoardConfig config_;
  std::mt19937_64& rng_;
  std::chrono::nanoseconds physics_period_;
  double physics_dt_s_;
  timing::TimePoint physics_time_;  // time of the last completed physics step
  std::uint64_t physics_steps_ = 0;
  bool has_wheel_faults_;
  std::vector<Wheel> wheels_;

  // Tachometer sample history: speed of every wheel after each physics step, ring-indexed by
  // step number, long enough to cover tach_delay.
  std::vector<std::array<double, protocol::kMaxWheels>> history_;

  WheelBoardStats stats_;
};

// Wheels 1..wheel_count: Table 4.1 constants in the given profile, Kt and Kb times
// motor_constant_scale (EmulatorOptions). The C++ board's and the firmware bench's.
std::vector<sim::WheelMotorParams> bench_wheels(int wheel_count, sim::ModelProfile profile,
                                                double motor_constant_scale);

// The board of `wheel_count` wheels (Table 4.1 constants in the given profile) with the
// watchdog and tachometer of `options`, faults on the board side. Physics, report and status
// rates keep WheelBoardConfig's defaults.
WheelBoardConfig wheel_board_config(int wheel_count, sim::ModelProfile profile,
                                    const EmulatorOptions& options, std::vector<FaultSpec> faults);

}  // namespace hilstation::daemon
