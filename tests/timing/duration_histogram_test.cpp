#include "timing/duration_histogram.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

namespace hilstation::timing {
namespace {

using namespace std::chrono_literals;

// The exact nearest-rank percentile of `values`, for comparison with the histogram.
std::int64_t exact_percentile(std::vector<std::int64_t> values, double p) {
  std::sort(values.begin(), values.end());
  auto rank = static_cast<std::size_t>(std::ceil(p / 100.0 * static_cast<double>(values.size())));
  rank = std::clamp<std::size_t>(rank, 1, values.size());
  return values[rank - 1];
}

TEST(DurationHistogram, EmptyReportsZeros) {
  const DurationHistogram stats;
  EXPECT_EQ(stats.count(), 0U);
  EXPECT_EQ(stats.percentile(99.0), 0ns);
  EXPECT_EQ(stats.summary(), TimingSummary{});
}

TEST(DurationHistogram, MinMaxMeanAreExact) {
  DurationHistogram stats;
  stats.record(3us);
  stats.record(1us);
  stats.record(1234567ns);
  EXPECT_EQ(stats.count(), 3U);
  EXPECT_EQ(stats.min(), 1us);
  EXPECT_EQ(stats.max(), 1234567ns);
  EXPECT_DOUBLE_EQ(stats.mean_ns(), (3000.0 + 1000.0 + 1234567.0) / 3.0);
}

TEST(DurationHistogram, ZeroAndNegativeDurationsReportZero) {
  DurationHistogram stats;
  for (int i = 0; i < 100; ++i) {
    stats.record(0ns);
  }
  stats.record(-5ns);  // clamps to 0
  const auto s = stats.summary();
  EXPECT_EQ(s.count, 101U);
  EXPECT_EQ(s.p50_us, 0.0);
  EXPECT_EQ(s.p99_us, 0.0);
  EXPECT_EQ(s.max_us, 0.0);
}

TEST(DurationHistogram, BinsAreContiguousAndLogSpaced) {
  EXPECT_EQ(DurationHistogram::bin_index(0), 0);
  EXPECT_EQ(DurationHistogram::bin_index(99), 0);
  EXPECT_EQ(DurationHistogram::bin_index(100), 1);
  EXPECT_EQ(DurationHistogram::bin_index(DurationHistogram::kMaxTrackedNs - 1), DurationHistogram::kBinCount - 2);
  EXPECT_EQ(DurationHistogram::bin_index(DurationHistogram::kMaxTrackedNs), DurationHistogram::kBinCount - 1);
  for (int b = 1; b < DurationHistogram::kBinCount - 1; ++b) {
    const double lo = DurationHistogram::lower_edge_ns(b);
    const double hi = DurationHistogram::upper_edge_ns(b);
    ASSERT_LT(lo, hi);
    ASSERT_NEAR(hi / lo - 1.0, DurationHistogram::kRelativeResolution, 1e-9) << "bin " << b;
    ASSERT_DOUBLE_EQ(DurationHistogram::upper_edge_ns(b), DurationHistogram::lower_edge_ns(b + 1));
  }
  // Every integer duration lands in the bin whose edges enclose it (sampled across the range).
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> log_ns(2.0, 10.0);
  for (int i = 0; i < 100000; ++i) {
    const auto ns = static_cast<std::int64_t>(std::pow(10.0, log_ns(rng)));
    const int b = DurationHistogram::bin_index(ns);
    ASSERT_LE(DurationHistogram::lower_edge_ns(b), static_cast<double>(ns)) << ns;
    ASSERT_LT(static_cast<double>(ns), DurationHistogram::upper_edge_ns(b)) << ns;
  }
}

TEST(DurationHistogram, PercentilesOfKnownDataAreWithinBinResolution) {
  DurationHistogram stats;
  std::vector<std::int64_t> values;
  for (std::int64_t us = 1; us <= 1000; ++us) {  // 1 us .. 1 ms uniformly
    values.push_back(us * 1000);
    stats.record_ns(us * 1000);
  }
  for (const double p : {1.0, 10.0, 50.0, 90.0, 99.0, 99.9, 100.0}) {
    const auto exact = static_cast<double>(exact_percentile(values, p));
    const auto got = static_cast<double>(stats.percentile(p).count());
    EXPECT_GE(got, exact) << "p" << p;  // never optimistic
    EXPECT_LE(got, std::ceil(exact * (1.0 + DurationHistogram::kRelativeResolution)) + 1.0) << "p" << p;
  }
  EXPECT_EQ(stats.percentile(100.0), 1ms);  // clamped to the exact max
  const auto s = stats.summary();
  EXPECT_EQ(s.count, 1000U);
  EXPECT_DOUBLE_EQ(s.max_us, 1000.0);
  EXPECT_DOUBLE_EQ(s.min_us, 1.0);
  EXPECT_DOUBLE_EQ(s.mean_us, 500.5);
  EXPECT_DOUBLE_EQ(s.p50_us, static_cast<double>(stats.percentile(50.0).count()) / 1e3);
  EXPECT_DOUBLE_EQ(s.p99_us, static_cast<double>(stats.percentile(99.0).count()) / 1e3);
  EXPECT_DOUBLE_EQ(s.p999_us, static_cast<double>(stats.percentile(99.9).count()) / 1e3);
}

TEST(DurationHistogram, PercentilesOfSkewedRandomDataAreWithinBinResolution) {
  // Latency-like: mostly ~50 us, a tail to tens of ms.
  std::mt19937_64 rng(42);
  std::lognormal_distribution<double> dist(std::log(50'000.0), 0.8);
  DurationHistogram stats;
  std::vector<std::int64_t> values;
  for (int i = 0; i < 200000; ++i) {
    const auto ns = static_cast<std::int64_t>(dist(rng));
    values.push_back(ns);
    stats.record_ns(ns);
  }
  for (const double p : {50.0, 90.0, 99.0, 99.9}) {
    const auto exact = static_cast<double>(exact_percentile(values, p));
    const auto got = static_cast<double>(stats.percentile(p).count());
    EXPECT_GE(got, exact) << "p" << p;
    EXPECT_LE(got, std::ceil(exact * (1.0 + DurationHistogram::kRelativeResolution)) + 1.0) << "p" << p;
  }
  EXPECT_EQ(stats.max().count(), *std::max_element(values.begin(), values.end()));
}

TEST(DurationHistogram, ResetForgetsEverything) {
  DurationHistogram stats;
  stats.record(5ms);
  stats.reset();
  EXPECT_EQ(stats.count(), 0U);
  EXPECT_EQ(stats.summary(), TimingSummary{});
}

TEST(DurationHistogram, LivesWithoutTheHeap) {
  // The bins are a member array: the object is self-contained and has a fixed size.
  static_assert(sizeof(DurationHistogram) >= DurationHistogram::kBinCount * sizeof(std::uint64_t));
  static_assert(std::is_nothrow_default_constructible_v<DurationHistogram>);
  SUCCEED();
}

// The link statistics keep the command round-trip time in the same histogram (drivers/link_stats).
TEST(DurationHistogramOfRoundTrips, PercentilesOfAUniformSpreadAreWithinBinResolution) {
  DurationHistogram histogram;
  for (int ms = 1; ms <= 1000; ++ms) histogram.record(std::chrono::milliseconds(ms));
  const TimingSummary summary = histogram.summary();
  EXPECT_EQ(summary.count, 1000u);
  EXPECT_NEAR(summary.p50_us / 1e3, 500.0, 500.0 * 0.045);
  EXPECT_NEAR(summary.p99_us / 1e3, 990.0, 990.0 * 0.045);
  EXPECT_DOUBLE_EQ(summary.max_us / 1e3, 1000.0);
  EXPECT_DOUBLE_EQ(summary.min_us / 1e3, 1.0);
}

TEST(DurationHistogramOfRoundTrips, OneSlowOutlierShowsInMaxAndNotInP50) {
  DurationHistogram histogram;
  for (int i = 0; i < 999; ++i) histogram.record(4ms);
  histogram.record(250ms);
  const TimingSummary summary = histogram.summary();
  EXPECT_NEAR(summary.p50_us / 1e3, 4.0, 4.0 * 0.045);
  EXPECT_NEAR(summary.p99_us / 1e3, 4.0, 4.0 * 0.045);
  EXPECT_DOUBLE_EQ(summary.max_us / 1e3, 250.0);
  EXPECT_EQ(histogram.percentile(100.0), 250ms);
}

TEST(DurationHistogramOfRoundTrips, ValuesOutsideTheRangeLandInTheEndBinsAndKeepExactExtremes) {
  DurationHistogram histogram;
  histogram.record(200ns);
  histogram.record(std::chrono::hours(2));
  histogram.record(-5ns);  // a clock glitch counts as zero, never as a negative bin
  const TimingSummary summary = histogram.summary();
  EXPECT_EQ(summary.count, 3u);
  EXPECT_DOUBLE_EQ(summary.min_us, 0.0);
  EXPECT_DOUBLE_EQ(summary.max_us / 1e3, 2.0 * 3600.0 * 1000.0);
  EXPECT_EQ(DurationHistogram::bin_index(0), 0);
  EXPECT_EQ(DurationHistogram::bin_index(std::int64_t{1} << 62), DurationHistogram::kBinCount - 1);
}

TEST(DurationHistogramOfRoundTrips, BinIndexIsMonotonic) {
  int previous = 0;
  for (std::int64_t ns = 1; ns < 1'000'000'000'000; ns = ns * 11 / 10 + 1) {
    const int index = DurationHistogram::bin_index(ns);
    EXPECT_GE(index, previous);
    previous = index;
  }
}

}  // namespace
}  // namespace hilstation::timing
