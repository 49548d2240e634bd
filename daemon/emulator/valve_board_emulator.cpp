#include "daemon/emulator/valve_board_emulator.hpp"

#include <cassert>
#include <utility>
#include <variant>

#include "controllers/safe/safe_thruster_firing.hpp"

namespace hilstation::daemon {
namespace {

std::uint8_t to_byte(const sim::ValveMask& mask) noexcept {
  return static_cast<std::uint8_t>(mask.to_ulong());
}

}  // namespace

ValveBoardEmulator::ValveBoardEmulator(ValveBoardConfig config, timing::TimePoint power_on)
    : BoardCore(core_config_of(config), power_on),
      config_(std::move(config)),
      physics_period_(period_of(config_.physics_rate_Hz)),
      physics_dt_s_(timing::to_s(physics_period_)),
      physics_time_(power_on),
      bank_(config_.timing) {
  assert(config_.physics_rate_Hz > 0.0);
  open_ = bank_.step(sim::ValveMask{}, physics_dt_s_);  // the first step: all closed
}

sim::ValveMask ValveBoardEmulator::commanded() const noexcept {
  return following_commands() ? host_mask_ : sim::ValveMask{};
}

void ValveBoardEmulator::update_faults(timing::TimePoint t) {
  const auto t_s = fault_time_s(t);
  for (std::size_t i = 0; i < faults_.size(); ++i) {
    bool stuck = false;
    bool failed = false;
    if (t_s) {
      for (const FaultSpec& f : config_.faults) {
        if (f.target != FaultTarget::Valve || f.channel != static_cast<int>(i + 1) ||
            !f.active_at(*t_s)) {
          continue;
        }
        stuck = stuck || f.kind == FaultKind::Stuck;
        failed = failed || f.kind == FaultKind::Fail;
      }
    }
    ValveFault& fault = faults_[i];
    if (stuck && !fault.stuck_open) fault.stuck_open = open_[i];  // holds what it had
    if (!stuck) fault.stuck_open.reset();
    fault.failed = failed;
  }
}

sim::ValveMask ValveBoardEmulator::apply_faults(const sim::ValveMask& bank_open) const noexcept {
  sim::ValveMask open = bank_open;
  for (std::size_t i = 0; i < faults_.size(); ++i) {
    if (faults_[i].stuck_open) {
      open[i] = *faults_[i].stuck_open;  // a stuck valve wins over a failed coil
    } else if (faults_[i].failed) {
      open[i] = false;
    }
  }
  return open;
}

void ValveBoardEmulator::step_physics() {
  physics_time_ += physics_period_;
  check_watchdog(physics_time_);
  update_faults(physics_time_);
  open_ = apply_faults(bank_.step(commanded(), physics_dt_s_));
}

void ValveBoardEmulator::advance_to(timing::TimePoint now) {
  while (physics_time_ + physics_period_ <= now) step_physics();
  check_watchdog(now);
  update_faults(now);
}

bool ValveBoardEmulator::fault_present() const noexcept {
  const sim::ValveMask applied = commanded();
  for (std::size_t i = 0; i < faults_.size(); ++i) {
    const ValveFault& f = faults_[i];
    if ((f.stuck_open && *f.stuck_open != applied[i]) || (f.failed && applied[i])) return true;
  }
  return false;
}

protocol::Hello ValveBoardEmulator::hello() const noexcept {
  return protocol::Hello{.board_kind = protocol::BoardKind::ValveBoard,
                         .channel_count = static_cast<std::uint8_t>(sim::kSafeThrusterCount),
                         .firmware_version = config_.firmware_version};
}

void ValveBoardEmulator::forget_command(timing::TimePoint now) {
  host_mask_.reset();
  interlocked_ = false;
  update_faults(now);
}

void ValveBoardEmulator::send_report(timing::TimePoint now, std::vector<protocol::Frame>& out) {
  protocol::ValveReport report{.ack_seq = ack_seq(), .applied_mask = to_byte(open_)};
  if (!following_commands()) report.status |= protocol::valve_flag::kWatchdogClosed;
  if (interlocked_) report.status |= protocol::valve_flag::kInterlock;
  if (fault_present()) report.status |= protocol::valve_flag::kFault;
  send_report_message(report, now, out);
}

// Wheel and board-to-host messages are not for a valve board: received, no action.
void ValveBoardEmulator::on_board_message(const protocol::Frame& frame, timing::TimePoint now,
                                          std::vector<protocol::Frame>& out) {
  if (const auto* command = std::get_if<protocol::ValveCommand>(&frame.message)) {
    on_valve_command(frame, *command, now, out);
  }
}

void ValveBoardEmulator::on_valve_command(const protocol::Frame& frame,
                                          const protocol::ValveCommand& command, timing::TimePoint now,
                                          std::vector<protocol::Frame>& out) {
  const sim::ValveMask requested{command.open_mask};
  if (accept_command(frame, now)) {
    host_mask_ = controllers::interlock(requested);  // spec G11: never both sides of an axis
    interlocked_ = host_mask_ != requested;
    if (interlocked_) ++stats_.commands_interlocked;
  } else {
    host_mask_.reset();
    interlocked_ = false;
  }
  update_faults(now);
  send_report(now, out);
}

ValveBoardConfig valve_board_config(const RadioOptions& options, sim::ValveTiming timing,
                                    std::vector<FaultSpec> faults) {
  ValveBoardConfig c;
  c.timing = timing;
  c.watchdog_timeout = timing::from_ms(options.watchdog_ms);
  c.faults = std::move(faults);
  return c;
}

}  // namespace hilstation::daemon
