#pragma once
// The wheel board as its real firmware: the ATmega2560 build (build/firmware/avr/wheel_board.elf)
// in simavr (SimulatedAvr), its outputs driving the same bench wheels as WheelBoardEmulator's
// (sim::WheelBenchStep, Eq. 4.26 solved exactly over each 1 ms step with the voltage held), its
// ADC reading their tachometers (docs/firmware.md, "Firmware in the loop"). Every board rule
// (hello, arm, the command watchdog, reports, status) is the firmware's; this class only wires
// the pins. No I/O, no clock of its own: every call takes `now`, and the MCU runs 16 cycles a
// microsecond of the time between power_on and `now`.
//
// The wiring (firmware/ports/avr/avr_port.c, the board's constants in wheel_board_main.c):
//   * wheel i's armature voltage is duty x supply_V, negative when its direction pin (PA0..PA3)
//     is high; the duty is (OCR + 1) / 800 of the Timer1/Timer3 fast PWM (OC1A, OC1B, OC3A,
//     OC3B) while the compare output is connected, 0 while it is disconnected. The motor sees the
//     PWM's mean over each 1 ms step (its 20 kHz is far above the armature's corner).
//   * wheel i's tachometer is ADC i: 2.5 V at standstill, 0 V and 5 V at -/+ tach_full_scale_rad_s,
//     set in whole mV at every physics step (plus tach_noise_rad_s of Gaussian noise); the 10-bit
//     ADC's quantum is then full scale / 512 = 1.02 rad/s a count.
//   * the wheel count is strapped on PA4/PA5.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <random>
#include <span>
#include <vector>

#include "daemon/emulator/simulated_avr.hpp"
#include "protocol/messages.hpp"
#include "sim/attitude/wheel_motor.hpp"
#include "timing/clock.hpp"

namespace hilstation::daemon {

struct FirmwareWheelBoardConfig {
  std::filesystem::path elf;
  std::vector<sim::WheelMotorParams> wheels = std::vector<sim::WheelMotorParams>(3);  // 1..4
  double baud_Bd = 57600.0;              // the line's rate: host bytes enter USART0 at it
  double supply_V = 5.0;                 // the H-bridges' supply (wheel_board_main.c supply_V)
  double tach_full_scale_rad_s = 523.6;  // FW_AVR_TACH_FULL_SCALE_RAD_S of avr_port.c
  double tach_noise_rad_s = 0.0;         // Gaussian sigma on the tachometer voltage
};

// One wheel as the bench sees it.
struct FirmwareWheel {
  double speed_rad_s = 0.0;  // true rotor speed
  double voltage_V = 0.0;    // the PWM's mean voltage the motor got in the last step
  double duty = 0.0;         // 0..1 of the supply
  bool reverse = false;      // direction pin
  bool operator==(const FirmwareWheel&) const = default;
};

class FirmwareWheelBoard {
 public:
  // Throws std::invalid_argument for an ELF the ATmega2560 cannot run (SimulatedAvr) or a
  // firmware whose USART0 rate is more than 3 % off the line's (read from UBRR0 after 2 ms).
  FirmwareWheelBoard(FirmwareWheelBoardConfig config, std::mt19937_64& rng,
                     timing::TimePoint power_on);

  // Host bytes that arrived at `at` (the last of them; the others a byte time apart before it):
  // the MCU runs to `at`, then USART0 receives them at their times, the late ones at once.
  void receive(std::span<const std::byte> bytes, timing::TimePoint at,
               std::vector<protocol::Frame>& out);
  // Runs the MCU and the wheels to `now`; the frames the firmware finished sending go to `out`.
  void tick(timing::TimePoint now, std::vector<protocol::Frame>& out);
  // The next physics step: the MCU must run on even without input (its own ticks, reports,
  // watchdog).
  [[nodiscard]] timing::TimePoint next_deadline() const noexcept;

  [[nodiscard]] std::size_t wheel_count() const noexcept { return wheels_.size(); }
  [[nodiscard]] FirmwareWheel wheel(std::size_t index) const;
  [[nodiscard]] const SimulatedAvr& mcu() const noexcept { return mcu_; }
  [[nodiscard]] std::uint64_t frames_tx() const noexcept { return frames_tx_; }
  // Simulated time since power-on.
  [[nodiscard]] std::chrono::nanoseconds simulated() const noexcept;

 private:
  struct Wheel {
    Wheel(const sim::WheelMotorParams& motor, double dt_s) : bench(motor, dt_s) {}
    sim::WheelBenchStep bench;
    double speed_rad_s = 0.0;
    double voltage_V = 0.0;  // held over the current step
  };

  [[nodiscard]] std::uint64_t cycle_of(timing::TimePoint t) const noexcept;
  void run_to(std::uint64_t cycle);
  void step_physics();
  void read_drives();
  void write_tachometers();

  FirmwareWheelBoardConfig config_;
  std::mt19937_64& rng_;
  timing::TimePoint power_on_;
  SimulatedAvr mcu_;
  std::vector<Wheel> wheels_;
  std::uint64_t physics_steps_ = 0;
  std::uint64_t frames_tx_ = 0;
  std::vector<std::uint8_t> bytes_;
};

}  // namespace hilstation::daemon
