#pragma once
// The wheel board as the RWA session's control cycle sees it (daemon/session/board_port.hpp):
// behind a link (HIL: a board, or `hilstation emulate rwa` on a pty) or emulated in process on
// the session's manual clock (`hilstation simulate`).

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "daemon/emulator/wheel_board_emulator.hpp"
#include "daemon/session/board_port.hpp"
#include "daemon/session/in_process_board.hpp"
#include "drivers/wheel_board_client.hpp"
#include "drivers/wheel_command.hpp"

namespace hilstation::daemon {

struct RwaConfig;

using WheelPort = BoardPort<drivers::WheelCommand, drivers::WheelReport>;
using LinkWheelPort = LinkBoardPort<drivers::WheelBoardClient>;

// The emulator's wheel board driven from the control thread: the same board rules, wheel physics
// and radio as `hilstation emulate rwa` (daemon/session/in_process_board.hpp).
class InProcessWheelPort final : public WheelPort {
 public:
  // `seed` drives the tachometer noise and the radio, as the emulator's --seed does.
  InProcessWheelPort(WheelBoardConfig config, const LinkImpairmentConfig& radio, std::uint64_t seed,
                     timing::TimePoint now);

  void command(const drivers::WheelCommand& command, timing::TimePoint now) noexcept override;
  std::optional<drivers::Versioned<drivers::WheelReport>> latest(
      timing::TimePoint now) noexcept override {
    return link_.latest(now);
  }
  std::uint16_t last_command_seq() const noexcept override { return last_command_seq_; }
  drivers::LinkStats link_stats() const noexcept override;
  bool failed() const noexcept override { return false; }
  std::string failure() const override { return {}; }
  // 0 V until a report acknowledges it (1 s at most), then disarmed, on simulated time.
  drivers::DeactivateResult safe_stop() override;

 private:
  std::mt19937_64 rng_;
  WheelBoardEmulator board_;
  InProcessBoard<WheelBoardEmulator, protocol::WheelSpeed, drivers::WheelReport> link_;
  std::uint16_t last_command_seq_ = 0;
};

// Wire bytes of one voltage command and one speed report for `wheels` wheels (the link budget).
[[nodiscard]] std::size_t wheel_cycle_wire_bytes(int wheels);

// `hilstation emulate rwa ...` for the session file's wheels, radio and tachometer.
[[nodiscard]] std::vector<std::string> wheel_emulator_arguments(
    const RwaConfig& config, const std::vector<std::string>& board_faults);

}  // namespace hilstation::daemon
