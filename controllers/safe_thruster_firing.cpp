#include "controllers/safe_thruster_firing.hpp"

namespace hilstation::controllers {
namespace {

using sim::SafeThruster;
using sim::ValveMask;

ValveMask pair(SafeThruster a, SafeThruster b) noexcept {
  ValveMask mask;
  mask.set(sim::index(a));
  mask.set(sim::index(b));
  return mask;
}

ValveMask axis_valves(ThrustDirection direction, const ValveMask& positive,
                      const ValveMask& negative) noexcept {
  switch (direction) {
    case ThrustDirection::positive:
      return positive;
    case ThrustDirection::negative:
      return negative;
    case ThrustDirection::off:
      break;
  }
  return ValveMask{};
}

const ValveMask kLeft = pair(SafeThruster::Lt, SafeThruster::Lb);    // push +x
const ValveMask kRight = pair(SafeThruster::Rt, SafeThruster::Rb);   // push -x
const ValveMask kBottom = pair(SafeThruster::Bl, SafeThruster::Br);  // push +y
const ValveMask kTop = pair(SafeThruster::Tl, SafeThruster::Tr);     // push -y

}  // namespace

// Thesis §3.3.2.2: thruster firing scheme.
ValveMask fire_thrusters(ThrustDirection x, ThrustDirection y) noexcept {
  return axis_valves(x, kLeft, kRight) | axis_valves(y, kBottom, kTop);
}

ValveMask interlock(const ValveMask& commanded) noexcept {
  ValveMask out = commanded;
  if ((commanded & kLeft).any() && (commanded & kRight).any()) out &= ~(kLeft | kRight);
  if ((commanded & kBottom).any() && (commanded & kTop).any()) out &= ~(kBottom | kTop);
  return out;
}

ValveMask valve_command(const SafeForceCommand& command) noexcept {
  if (!command.valid) return ValveMask{};
  return interlock(fire_thrusters(command.x, command.y));
}

}  // namespace hilstation::controllers
