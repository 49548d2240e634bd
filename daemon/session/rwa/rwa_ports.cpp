#include "daemon/session/rwa/rwa_ports.hpp"

#include "daemon/config/rwa_config.hpp"
#include "daemon/session/emulator_process.hpp"
#include "protocol/frame_encoder.hpp"

namespace hilstation::daemon {

InProcessWheelPort::InProcessWheelPort(WheelBoardConfig config, const LinkImpairmentConfig& radio,
                                       std::uint64_t seed, timing::TimePoint now)
    : rng_(emulator_engine(seed, 1)),
      board_(config, rng_, now),
      link_(board_, config.board_id, radio, seed, now) {}

void InProcessWheelPort::command(const drivers::WheelCommand& command,
                                 timing::TimePoint now) noexcept {
  protocol::WheelVoltage message = command.message();
  message.wheel_count = static_cast<std::uint8_t>(board_.wheel_count());
  last_command_seq_ = link_.send(message, now);
}

drivers::LinkStats InProcessWheelPort::link_stats() const noexcept {
  drivers::LinkStats s;
  s.frames_tx = board_.stats().frames_rx;
  s.frames_rx = board_.stats().frames_tx;
  s.lost_frames = link_.frames_lost();
  s.crc_errors = link_.host_decoder_stats().crc_errors;
  s.rtt = link_.round_trip();
  return s;
}

drivers::DeactivateResult InProcessWheelPort::safe_stop() {
  protocol::WheelVoltage zero = drivers::WheelCommand::zero(static_cast<int>(board_.wheel_count())).message();
  return link_.deactivate(zero, link_.last_now(), std::chrono::milliseconds(1000),
                          [](const drivers::WheelReport&) { return true; });
}

std::size_t wheel_cycle_wire_bytes(int wheels) {
  const protocol::WheelVoltage command{.wheel_count = static_cast<std::uint8_t>(wheels)};
  const protocol::WheelSpeed report{.wheel_count = static_cast<std::uint8_t>(wheels)};
  return protocol::encode({.message = command})->size + protocol::encode({.message = report})->size;
}

std::vector<std::string> wheel_emulator_arguments(const RwaConfig& c,
                                                  const std::vector<std::string>& board_faults) {
  const EmulatorOptions& e = c.emulator;
  if (!e.firmware.empty()) {  // the firmware has its own board id, watchdog and tachometer
    return EmulatorArguments("rwa", c.baud_Bd, e)
        .add("--firmware", e.firmware.string())
        .add("--wheels", c.wheel_count())
        .add("--profile", controllers::to_string(c.profile))
        .add("--tach-noise-rad-s", e.tach_noise_rad_s)
        .add("--motor-constant-scale", e.motor_constant_scale)
        .with_faults(board_faults);
  }
  return EmulatorArguments("rwa", c.board_id, c.baud_Bd, e)
      .add("--wheels", c.wheel_count())
      .add("--profile", controllers::to_string(c.profile))
      .add("--tach-quantum-rad-s", e.tach_quantum_rad_s)
      .add("--tach-noise-rad-s", e.tach_noise_rad_s)
      .add("--tach-delay-ms", e.tach_delay_ms)
      .add("--motor-constant-scale", e.motor_constant_scale)
      .with_faults(board_faults);
}

}  // namespace hilstation::daemon
