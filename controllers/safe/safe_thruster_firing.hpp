#pragma once
// Thesis §3.3.2.2, thruster firing scheme (spec §10.6): the sign of each body-axis force opens
// one pair of valves; inside the dead band both pairs of that axis stay closed.
//   f_x > 0: Lt, Lb    f_x < 0: Rt, Rb    f_y > 0: Bl, Br    f_y < 0: Tl, Tr
// The interlock (spec G11) is the last stage before the valve board: a mask that would open an
// L-side and an R-side valve together (or B and T) has that whole axis closed, so opposing
// thrusters are never open at once, whatever the caller built.

#include "controllers/safe/safe_sliding_mode.hpp"
#include "sim/safe/valve_bank.hpp"

namespace hilstation::controllers {

// §10.6 firing table.
sim::ValveMask fire_thrusters(ThrustDirection x, ThrustDirection y) noexcept;

// Closes every axis whose opposing sides are both commanded open.
sim::ValveMask interlock(const sim::ValveMask& commanded) noexcept;

// The firing table, then the interlock, for a law's command (invalid -> all closed).
sim::ValveMask valve_command(const SafeForceCommand& command) noexcept;

}  // namespace hilstation::controllers
