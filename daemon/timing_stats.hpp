#pragma once
// Allocation-free duration histogram for per-cycle timing (wake latency, phase execution time).
//
// Bins are log-spaced: kBinsPerDecade bins per factor of ten from kMinTracked (0.1 us) to
// kMaxTracked (10 s), plus one bin below (0 .. 0.1 us, negative values clamp to 0) and one above.
// record() is O(1), noexcept and touches only the preallocated array; all storage lives inside the
// object (no heap), so it can sit in the control thread's scheduler.
//
// Resolution, as stated in reports: a percentile is the upper edge of the bin that holds the
// nearest-rank sample, clamped to the exact [min, max]. So for samples in 0.1 us .. 10 s it is
// never below the true nearest-rank value and at most kRelativeResolution (2.33 %) above it; below
// 0.1 us it is within 0.1 us. min, max and mean are exact.
//
// Not thread-safe: one thread records; read summary() from that thread (or after it stopped), or
// publish the summary through a LatestValue.

#include <array>
#include <chrono>
#include <cstdint>

namespace hilstation::daemon {

// A summary of recorded durations in microseconds, ready for telemetry and the session summary.
struct TimingSummary {
  std::uint64_t count = 0;
  double min_us = 0.0;
  double mean_us = 0.0;
  double p50_us = 0.0;
  double p90_us = 0.0;
  double p99_us = 0.0;
  double p999_us = 0.0;
  double max_us = 0.0;  // exact

  friend bool operator==(const TimingSummary&, const TimingSummary&) = default;
};

class TimingStats {
 public:
  static constexpr int kBinsPerDecade = 100;
  static constexpr int kDecades = 8;  // 1e2 ns .. 1e10 ns
  static constexpr std::int64_t kMinTrackedNs = 100;
  static constexpr std::int64_t kMaxTrackedNs = 10'000'000'000;
  static constexpr int kLogBins = kBinsPerDecade * kDecades;
  static constexpr int kBinCount = kLogBins + 2;  // + underflow [0, min) + overflow [max, inf)
  // Ratio of one bin's upper edge to its lower edge, minus one: 10^(1/100) - 1.
  static constexpr double kRelativeResolution = 0.023292992280754;

  TimingStats() noexcept { reset(); }

  void record(std::chrono::nanoseconds d) noexcept { record_ns(d.count()); }
  void record_ns(std::int64_t ns) noexcept;
  void reset() noexcept;

  [[nodiscard]] std::uint64_t count() const noexcept { return count_; }
  [[nodiscard]] std::chrono::nanoseconds min() const noexcept;
  [[nodiscard]] std::chrono::nanoseconds max() const noexcept;
  [[nodiscard]] double mean_ns() const noexcept;

  // Nearest-rank percentile, p in [0, 100], with the resolution stated above. 0 if empty.
  [[nodiscard]] std::chrono::nanoseconds percentile(double p) const noexcept;

  [[nodiscard]] TimingSummary summary() const noexcept;

  // Bin geometry, for tests and exporters: bin i covers [lower_edge_ns(i), upper_edge_ns(i)).
  [[nodiscard]] static int bin_index(std::int64_t ns) noexcept;
  [[nodiscard]] static double lower_edge_ns(int bin) noexcept;
  [[nodiscard]] static double upper_edge_ns(int bin) noexcept;
  [[nodiscard]] std::uint64_t bin_count(int bin) const noexcept {
    return bins_[static_cast<std::size_t>(bin)];
  }

 private:
  std::array<std::uint64_t, kBinCount> bins_{};
  std::uint64_t count_ = 0;
  std::int64_t min_ns_ = 0;
  std::int64_t max_ns_ = 0;
  long double sum_ns_ = 0.0L;
};

}  // namespace hilstation::daemon
