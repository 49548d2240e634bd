#include "controllers/safe/safe_thruster_firing.hpp"

namespace hilstation::controllers {
namespace {

using sim::SafeSide;
using sim::ValveMask;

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

constexpr ValveMask kLeft = sim::side_valves(SafeSide::L);    // Lt, Lb: push +x
constexpr ValveMask kRight = sim::side_valves(SafeSide::R);   // Rt, Rb: push -x
constexpr ValveMask kBottom = sim::side_valves(SafeSide::B);  // Bl, Br: push +y
constexpr ValveMask kTop = sim::side_valves(SafeSide::T);     // Tl, Tr: push -y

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
