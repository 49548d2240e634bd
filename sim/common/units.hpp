#pragma once
// Angle units at the edges (config files, telemetry in degrees, console): everything inside is
// radians (style.md "Units and frames in names").

#include <numbers>

namespace hilstation::sim {

inline constexpr double kRadToDeg = 180.0 / std::numbers::pi;
inline constexpr double kDegToRad = std::numbers::pi / 180.0;

}  // namespace hilstation::sim
