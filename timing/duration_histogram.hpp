#pragma once
// The one duration histogram of the project: per-cycle loop timing (wake latency, phase times in
// daemon/core/scheduler) and the command round-trip time of a board link (drivers/link_stats).
//
// Bins are log-spaced: kBinsPerDecade bins per factor of ten from kMinTrackedNs (0.1 us) to
// kMaxTrackedNs (10 s), plus one bin below (0 .. 0.1 us, negative values clamp to 0) and one above.
// record() is O(1), noexcept and touches only the object's own storage (no heap), so it can sit
// in the control thread's scheduler and in a board client's I/O handler.
//
// Resolution, as stated in reports: a percentile is the upper edge of the bin that holds the
// nearest-rank sample, clamped to the exact [min, max]. So for samples in 0.1 us .. 10 s it is
// never below the true nearest-rank value and at most kRelativeResolution (2.33 %) above it; below
// 0.1 us it is within 0.1 us. min, max and mean are exact; beyond 10 s only max is.
//
// Threads: one thread records (and resets); any thread may read at any time. Counters are relaxed
// atomics written by their single writer with plain load + store (a move on x86-64, no locked
// instruction), so a concurrent summary() is race-free: every counter in it is a value that
// counter really had, though not all from one instant.

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>

namespace hilstation::timing {

// A summary of recorded durations in microseconds, for telemetry and the session summary.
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

class DurationHistogram {
 public:
  static constexpr int kBinsPerDecade = 100;
  static constexpr int kDecades = 8;  // 1e2 ns .. 1e10 ns
  static constexpr std::int64_t kMinTrackedNs = 100;
  static constexpr std::int64_t kMaxTrackedNs = 10'000'000'000;
  static constexpr int kLogBins = kBinsPerDecade * kDecades;
  static constexpr int kBinCount = kLogBins + 2;  // + underflow [0, min) + overflow [max, inf)
  // Ratio of one bin's upper edge to its lower edge, minus one: 10^(1/100) - 1.
  static constexpr double kRelativeResolution = 0.023292992280754;

  DurationHistogram() noexcept { reset(); }
  DurationHistogram(const DurationHistogram&) = delete;
  DurationHistogram& operator=(const DurationHistogram&) = delete;

  // Writer thread.
  void record(std::chrono::nanoseconds d) noexcept { record_ns(d.count()); }
  void record_ns(std::int64_t ns) noexcept;
  void reset() noexcept;

  // Any thread.
  [[nodiscard]] std::uint64_t count() const noexcept { return load(count_); }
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
    return load(bins_[static_cast<std::size_t>(bin)]);
  }

 private:
  template <class T>
  static T load(const std::atomic<T>& a) noexcept {
    return a.load(std::memory_order_relaxed);
  }
  template <class T>
  static void store(std::atomic<T>& a, T v) noexcept {
    a.store(v, std::memory_order_relaxed);
  }
  // The bins (and min, max) of one consistent-enough read, for percentile() and summary(): only
  // the bins from min's to max's are read (the others are empty), bins[first..last].
  struct Copy {
    std::array<std::uint64_t, kBinCount> bins;  // left uninitialised outside first..last
    int first = 0;
    int last = -1;
    std::uint64_t count = 0;
    double min_ns = 0.0;
    double max_ns = 0.0;
  };
  [[nodiscard]] Copy copy() const noexcept;

  std::array<std::atomic<std::uint64_t>, kBinCount> bins_{};
  std::atomic<std::uint64_t> count_{0};
  std::atomic<std::int64_t> min_ns_{0};
  std::atomic<std::int64_t> max_ns_{0};
  std::atomic<std::int64_t> sum_ns_{0};  // 292 years of samples before it overflows
};

}  // namespace hilstation::timing
