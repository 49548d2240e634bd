#include "sim/safe/valve_bank.hpp"

#include <cassert>
#include <cmath>

namespace hilstation::sim {
namespace {

// Ages are sums of dt steps: compare with a tolerance far below any step.
constexpr double kTimeTolerance_s = 1e-9;

bool non_negative_finite(double value) noexcept { return std::isfinite(value) && value >= 0.0; }

}  // namespace

ValveTimingStatus check_timing(const ValveTiming& timing) noexcept {
  const bool ok = non_negative_finite(timing.open_delay_s) &&
                  non_negative_finite(timing.close_delay_s) &&
                  non_negative_finite(timing.min_on_time_s);
  return ok ? ValveTimingStatus::Ok : ValveTimingStatus::NegativeOrNotFinite;
}

ValveBank::ValveBank(const ValveTiming& timing) : timing_(timing) {
  assert(check_timing(timing) == ValveTimingStatus::Ok);
}

// Spec §14 G10: a coil on stays on for the minimum on-time, then follows the command off.
void ValveBank::release_or_hold(Valve& valve, bool commanded) const noexcept {
  if (!commanded && valve.coil && valve.coil_age_s + kTimeTolerance_s >= timing_.min_on_time_s) {
    valve.coil = false;
    valve.coil_age_s = 0.0;
  }
}

// The valve follows its coil after the opening or closing delay.
void ValveBank::settle(Valve& valve) const noexcept {
  const double delay_s = valve.coil ? timing_.open_delay_s : timing_.close_delay_s;
  if (valve.open != valve.coil && valve.coil_age_s + kTimeTolerance_s >= delay_s) {
    valve.open = valve.coil;
  }
}

// Spec G11 interlock: nothing on the opposing side open, energised or asked for in this step
// (`busy`: the valves open, energised or commanded after this step's releases).
bool ValveBank::may_energise(std::size_t valve, const ValveMask& busy) noexcept {
  return (side_valves(opposing_side(side_of(valve))) & busy).none();
}

ValveMask ValveBank::step(const ValveMask& commanded, double dt_s) noexcept {
  // Releases first, so that a side closing in this step frees its axis in the same step.
  for (std::size_t i = 0; i < kSafeThrusterCount; ++i) {
    release_or_hold(valves_[i], commanded[i]);
    settle(valves_[i]);
  }
  const ValveMask busy = valves_open() | coils_energised() | commanded;
  ValveMask energise;
  for (std::size_t i = 0; i < kSafeThrusterCount; ++i) {
    energise[i] = commanded[i] && !valves_[i].coil && may_energise(i, busy);
  }
  ValveMask open;
  for (std::size_t i = 0; i < kSafeThrusterCount; ++i) {
    Valve& valve = valves_[i];
    if (energise[i]) {
      valve.coil = true;
      valve.coil_age_s = 0.0;
      settle(valve);
    }
    open[i] = valve.open;
    valve.coil_age_s += dt_s;
  }
  return open;
}

ValveMask ValveBank::coils_energised() const noexcept {
  ValveMask coils;
  for (std::size_t i = 0; i < kSafeThrusterCount; ++i) coils[i] = valves_[i].coil;
  return coils;
}

ValveMask ValveBank::valves_open() const noexcept {
  ValveMask open;
  for (std::size_t i = 0; i < kSafeThrusterCount; ++i) open[i] = valves_[i].open;
  return open;
}

}  // namespace hilstation::sim
