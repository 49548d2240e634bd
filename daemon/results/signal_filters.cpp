#include "daemon/results/signal_filters.hpp"

#include <cmath>
#include <numbers>

namespace hilstation::daemon {
namespace {

struct Biquad {
  double b0, b1, b2, a1, a2;  // y = b0 x + b1 x1 + b2 x2 - a1 y1 - a2 y2
};

// Butterworth low-pass, bilinear transform with the cutoff pre-warped.
Biquad butterworth_low_pass(double sample_rate_Hz, double cutoff_Hz) {
  const double k = std::tan(std::numbers::pi * cutoff_Hz / sample_rate_Hz);
  const double q = std::numbers::sqrt2;  // 1 / Q = sqrt(2)
  const double norm = 1.0 / (1.0 + q * k + k * k);
  const double b0 = k * k * norm;
  return {b0, 2.0 * b0, b0, 2.0 * (k * k - 1.0) * norm, (1.0 - q * k + k * k) * norm};
}

// One pass in place, started as if the input had been at x[first] forever (unit DC gain).
template <class Index>
void run(const Biquad& f, std::vector<double>& x, Index begin, Index end, Index step) {
  const double x0 = x[static_cast<std::size_t>(begin)];
  double x1 = x0, x2 = x0, y1 = x0, y2 = x0;
  for (Index i = begin; i != end; i += step) {
    double& v = x[static_cast<std::size_t>(i)];
    const double y = f.b0 * v + f.b1 * x1 + f.b2 * x2 - f.a1 * y1 - f.a2 * y2;
    x2 = x1;
    x1 = v;
    y2 = y1;
    y1 = y;
    v = y;
  }
}

}  // namespace

std::vector<double> above_cutoff(std::span<const double> x, double sample_rate_Hz,
                                 double cutoff_Hz) {
  if (x.size() < 2 || !(cutoff_Hz > 0.0) || !(cutoff_Hz < 0.5 * sample_rate_Hz)) return {};
  std::vector<double> held(x.begin(), x.end());
  double last = 0.0;
  for (double& v : held) {
    if (std::isfinite(v)) {
      last = v;
    } else {
      v = last;
    }
  }
  std::vector<double> low = held;
  const Biquad f = butterworth_low_pass(sample_rate_Hz, cutoff_Hz);
  const auto n = static_cast<long>(low.size());
  run(f, low, 0L, n, 1L);
  run(f, low, n - 1, -1L, -1L);
  for (std::size_t i = 0; i < held.size(); ++i) held[i] -= low[i];
  return held;
}

}  // namespace hilstation::daemon
