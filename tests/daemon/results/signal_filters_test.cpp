#include "daemon/results/signal_filters.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace hilstation::daemon {
namespace {

std::vector<double> sine(double amplitude, double f_Hz, double rate_Hz, int n, double offset = 0.0) {
  std::vector<double> x;
  for (int i = 0; i < n; ++i) x.push_back(offset + amplitude * std::sin(2.0 * M_PI * f_Hz * i / rate_Hz));
  return x;
}

double rms(const std::vector<double>& x, std::size_t from, std::size_t to) {
  double sum = 0.0;
  for (std::size_t i = from; i < to; ++i) sum += x[i] * x[i];
  return std::sqrt(sum / static_cast<double>(to - from));
}

double max_abs(const std::vector<double>& x, std::size_t from, std::size_t to) {
  double m = 0.0;
  for (std::size_t i = from; i < to; ++i) m = std::max(m, std::abs(x[i]));
  return m;
}

TEST(AboveCutoff, KeepsWhatIsWellAboveTheCutoffAndRemovesWhatIsWellBelow) {
  // Zero-phase second-order Butterworth run twice: |H_low|^2 at f / fc = 5 is 1 / (1 + 5^4)^2.
  const auto fast = above_cutoff(sine(1.0, 5.0, 50.0, 2000), 50.0, 1.0);
  EXPECT_NEAR(rms(fast, 200, 1800), 1.0 / std::sqrt(2.0), 0.01);
  const auto slow = above_cutoff(sine(1.0, 0.05, 50.0, 4000), 50.0, 1.0);
  EXPECT_LT(max_abs(slow, 200, 3800), 0.01);
}

TEST(AboveCutoff, AConstantOrAnOffsetLeavesNothingEvenAtTheEnds) {
  const auto flat = above_cutoff(std::vector<double>(500, 3.25), 50.0, 1.0);
  EXPECT_LT(max_abs(flat, 0, flat.size()), 1e-12);
}

TEST(AboveCutoff, RefusesTooFewSamplesAndACutoffAtNyquistAndHoldsNonFiniteSamples) {
  EXPECT_TRUE(above_cutoff(std::vector<double>{1.0}, 50.0, 1.0).empty());
  EXPECT_TRUE(above_cutoff(std::vector<double>(10, 0.0), 50.0, 25.0).empty());
  std::vector<double> x(300, 1.0);
  x[150] = std::nan("");
  const auto out = above_cutoff(x, 50.0, 1.0);
  ASSERT_EQ(out.size(), x.size());
  EXPECT_LT(max_abs(out, 0, out.size()), 1e-9);
}

}  // namespace
}  // namespace hilstation::daemon
