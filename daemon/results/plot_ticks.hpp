#pragma once
// Axis limits and tick positions of the figures (daemon/results/plot.hpp): loose labelling
// (Heckbert, Graphics Gems 1990) with steps of 1, 2 or 5 x 10^k.

#include <string>
#include <utility>
#include <vector>

namespace hilstation::daemon {

struct AxisTicks {
  double lo = 0.0;
  double hi = 1.0;
  double step = 0.2;
  std::vector<double> values;  // lo <= v <= hi, multiples of step
  int decimals = 1;            // digits after the point that show every tick exactly
};

// Step = 1, 2 or 5 x 10^k giving about `target_ticks` ticks, limits widened to multiples of the
// step that contain [min, max]. A degenerate or non-finite range is widened first.
[[nodiscard]] AxisTicks nice_ticks(double data_min, double data_max, int target_ticks = 6);
// Ticks for fixed limits: nice step, only the multiples of it inside [lo, hi].
[[nodiscard]] AxisTicks ticks_within(double lo, double hi, int target_ticks = 6);
// The label of one tick: fixed with ticks.decimals digits, or %.3g for very large/small values.
[[nodiscard]] std::string format_tick(double value, const AxisTicks& ticks);

// A degenerate or non-finite range widened to something drawable.
[[nodiscard]] std::pair<double, double> sane_range(double lo, double hi);
// The multiples of `step` in [lo, hi] (at most 200), an exact 0 where one falls.
[[nodiscard]] std::vector<double> tick_values(double lo, double hi, double step);
// Digits after the point that show every multiple of `step` exactly.
[[nodiscard]] int decimals_for(double step);

}  // namespace hilstation::daemon
