#include "daemon/session/rwa/rwa_ports.hpp"

#include "daemon/config/rwa_config.hpp"
#include "daemon/session/emulator_process.hpp"
#include "protocol/frame_encoder.hpp"

namespace hilstation::daemon {

InProcessWheelPort::InProcessWheelPort(WheelBoardConfig config, std::uint64_t seed,
                                       timing::TimePoint now)
    : rng_(seed), board_(config, rng_, now), link_(board_, config.board_id, now) {}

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
  return s;
}

drivers::DeactivateResult InProcessWheelPort::safe_stop() {
  command(drivers::WheelCommand::zero(static_cast<int>(board_.wheel_count())), link_.last_now());
  return drivers::DeactivateResult{.acknowledged = link_.report().ack_seq == last_command_seq_,
                                   .waited = std::chrono::milliseconds(0)};
}

std::size_t wheel_cycle_wire_bytes(int wheels) {
  const protocol::WheelVoltage command{.wheel_count = static_cast<std::uint8_t>(wheels)};
  const protocol::WheelSpeed report{.wheel_count = static_cast<std::uint8_t>(wheels)};
  return protocol::encode({.message = command})->size + protocol::encode({.message = report})->size;
}

std::vector<std::string> wheel_emulator_arguments(const RwaConfig& c,
                                                  const std::vector<std::string>& board_faults) {
  const EmulatorOptions& e = c.emulator;
  return EmulatorArguments("rwa", c.board_id, c.baud_Bd, e)
      .add("--wheels", c.wheel_count())
      .add("--profile", controllers::to_string(c.profile))
      .add("--tach-quantum-rad-s", e.tach_quantum_rad_s)
      .add("--tach-noise-rad-s", e.tach_noise_rad_s)
      .add("--tach-delay-ms", e.tach_delay_ms)
      .with_faults(board_faults);
}

}  // namespace hilstation::daemon
