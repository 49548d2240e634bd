#include "daemon/results/plot_ticks.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace hilstation::daemon {
namespace {

// Heckbert's nice number: 1, 2 or 5 x 10^k, rounded or the next one up.
double nice_number(double x, bool round) {
  const double exponent = std::floor(std::log10(x));
  const double fraction = x / std::pow(10.0, exponent);
  double nice;
  if (round) {
    nice = fraction < 1.5 ? 1.0 : fraction < 3.0 ? 2.0 : fraction < 7.0 ? 5.0 : 10.0;
  } else {
    nice = fraction <= 1.0 ? 1.0 : fraction <= 2.0 ? 2.0 : fraction <= 5.0 ? 5.0 : 10.0;
  }
  return nice * std::pow(10.0, exponent);
}

}  // namespace

std::pair<double, double> sane_range(double lo, double hi) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) {
    return {0.0, 1.0};
  }
  if (lo > hi) {
    std::swap(lo, hi);
  }
  const double mag = std::max(std::abs(lo), std::abs(hi));
  if (hi - lo <= mag * 1e-12 || hi - lo < std::numeric_limits<double>::min() * 1e3) {
    const double half = mag > 0.0 ? mag * 0.1 : 1.0;
    return {lo - half, hi + half};
  }
  return {lo, hi};
}

int decimals_for(double step) {
  return std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
}

std::vector<double> tick_values(double lo, double hi, double step) {
  std::vector<double> values;
  const double first = std::ceil(lo / step - 1e-9);
  const double last = std::floor(hi / step + 1e-9);
  for (double k = first; k <= last && values.size() < 200; k += 1.0) {
    const double v = k * step;
    values.push_back(std::abs(v) < step * 1e-9 ? 0.0 : v);
  }
  return values;
}

AxisTicks nice_ticks(double data_min, double data_max, int target_ticks) {
  const auto [lo, hi] = sane_range(data_min, data_max);
  const int n = std::max(2, target_ticks);
  const double range = nice_number(hi - lo, false);
  const double step = nice_number(range / (n - 1), true);
  AxisTicks t;
  t.step = step;
  t.lo = std::floor(lo / step + 1e-9) * step;
  t.hi = std::ceil(hi / step - 1e-9) * step;
  t.values = tick_values(t.lo, t.hi, step);
  t.decimals = decimals_for(step);
  return t;
}

AxisTicks ticks_within(double lo, double hi, int target_ticks) {
  const auto [l, h] = sane_range(lo, hi);
  const int n = std::max(2, target_ticks);
  const double step = nice_number(nice_number(h - l, false) / (n - 1), true);
  AxisTicks t;
  t.lo = l;
  t.hi = h;
  t.step = step;
  t.values = tick_values(l, h, step);
  t.decimals = decimals_for(step);
  return t;
}

std::string format_tick(double value, const AxisTicks& ticks) {
  char buf[40];
  const double mag = std::max(std::abs(ticks.lo), std::abs(ticks.hi));
  if (mag >= 1e6 || ticks.step < 1e-4) {
    std::snprintf(buf, sizeof buf, "%.3g", value);
  } else {
    std::snprintf(buf, sizeof buf, "%.*f", ticks.decimals, value == 0.0 ? 0.0 : value);
  }
  return buf;
}

}  // namespace hilstation::daemon
