#include "timing/duration_histogram.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hilstation::timing {
namespace {

// edges[k] = kMinTrackedNs * 10^(k / kBinsPerDecade), k = 0 .. kLogBins. Log bin b (1-based)
// covers [edges[b-1], edges[b]). Built once at static-initialisation time (no allocation).
struct Edges {
  std::array<double, DurationHistogram::kLogBins + 1> ns{};
  Edges() noexcept {
    for (int k = 0; k <= DurationHistogram::kLogBins; ++k) {
      ns[static_cast<std::size_t>(k)] =
          static_cast<double>(DurationHistogram::kMinTrackedNs) *
          std::pow(10.0, static_cast<double>(k) / DurationHistogram::kBinsPerDecade);
    }
    // Pin the ends exactly, so that kMaxTrackedNs falls in the overflow bin.
    ns.front() = static_cast<double>(DurationHistogram::kMinTrackedNs);
    ns.back() = static_cast<double>(DurationHistogram::kMaxTrackedNs);
  }
};

const Edges& edges() noexcept {
  static const Edges e;
  return e;
}
// Force construction before main() so that the first record() on the control thread does not run
// the guarded initialiser.
[[maybe_unused]] const Edges& kEdgesInit = edges();

// Nearest rank of percentile p among `count` samples, 1-based.
std::uint64_t nearest_rank(double p, std::uint64_t count) noexcept {
  const auto rank = static_cast<std::uint64_t>(std::ceil(p / 100.0 * static_cast<double>(count)));
  return std::clamp<std::uint64_t>(rank, 1, count);
}

}  // namespace

int DurationHistogram::bin_index(std::int64_t ns) noexcept {
  if (ns < kMinTrackedNs) {
    return 0;
  }
  if (ns >= kMaxTrackedNs) {
    return kBinCount - 1;
  }
  const double v = static_cast<double>(ns);
  const auto& e = edges().ns;
  // Estimate with a logarithm, then correct by one either way for rounding at the edges.
  int k = static_cast<int>(
      std::floor(std::log10(v / static_cast<double>(kMinTrackedNs)) * kBinsPerDecade));
  k = std::clamp(k, 0, kLogBins - 1);
  while (k > 0 && v < e[static_cast<std::size_t>(k)]) {
    --k;
  }
  while (k < kLogBins - 1 && v >= e[static_cast<std::size_t>(k + 1)]) {
    ++k;
  }
  return k + 1;
}

double DurationHistogram::lower_edge_ns(int bin) noexcept {
  if (bin <= 0) {
    return 0.0;
  }
  if (bin >= kBinCount - 1) {
    return static_cast<double>(kMaxTrackedNs);
  }
  return edges().ns[static_cast<std::size_t>(bin - 1)];
}

double DurationHistogram::upper_edge_ns(int bin) noexcept {
  if (bin <= 0) {
    return static_cast<double>(kMinTrackedNs);
  }
  if (bin >= kBinCount - 1) {
    return std::numeric_limits<double>::infinity();
  }
  return edges().ns[static_cast<std::size_t>(bin)];
}

void DurationHistogram::record_ns(std::int64_t ns) noexcept {
  ns = std::max<std::int64_t>(ns, 0);
  auto& bin = bins_[static_cast<std::size_t>(bin_index(ns))];
  store(bin, load(bin) + 1);
  const std::uint64_t n = load(count_);
  store(min_ns_, n == 0 ? ns : std::min(load(min_ns_), ns));
  store(max_ns_, n == 0 ? ns : std::max(load(max_ns_), ns));
  store(sum_ns_, load(sum_ns_) + ns);
  store(count_, n + 1);
}

void DurationHistogram::reset() noexcept {
  for (auto& bin : bins_) store(bin, std::uint64_t{0});
  store(count_, std::uint64_t{0});
  store(min_ns_, std::int64_t{0});
  store(max_ns_, std::int64_t{0});
  store(sum_ns_, std::int64_t{0});
}

std::chrono::nanoseconds DurationHistogram::min() const noexcept {
  return std::chrono::nanoseconds{load(min_ns_)};
}

std::chrono::nanoseconds DurationHistogram::max() const noexcept {
  return std::chrono::nanoseconds{load(max_ns_)};
}

double DurationHistogram::mean_ns() const noexcept {
  const std::uint64_t n = load(count_);
  return n == 0 ? 0.0 : static_cast<double>(load(sum_ns_)) / static_cast<double>(n);
}

DurationHistogram::Copy DurationHistogram::copy() const noexcept {
  // min and max first: record() counts a sample in its bin before it moves them, so a sample
  // being recorded meanwhile is either in the range read or not counted at all.
  Copy c;
  const std::int64_t min_ns = load(min_ns_);
  const std::int64_t max_ns = load(max_ns_);
  c.min_ns = static_cast<double>(min_ns);
  c.max_ns = static_cast<double>(max_ns);
  c.first = bin_index(min_ns);
  c.last = bin_index(max_ns);
  for (int b = c.first; b <= c.last; ++b) {
    const auto i = static_cast<std::size_t>(b);
    c.bins[i] = load(bins_[i]);
    c.count += c.bins[i];
  }
  return c;
}

std::chrono::nanoseconds DurationHistogram::percentile(double p) const noexcept {
  const Copy c = copy();
  if (c.count == 0) {
    return std::chrono::nanoseconds{0};
  }
  const std::uint64_t rank = nearest_rank(std::clamp(p, 0.0, 100.0), c.count);
  std::uint64_t cumulative = 0;
  for (int b = c.first; b <= c.last; ++b) {
    cumulative += c.bins[static_cast<std::size_t>(b)];
    if (cumulative >= rank) {
      const double clamped = std::clamp(upper_edge_ns(b), c.min_ns, c.max_ns);
      return std::chrono::nanoseconds{static_cast<std::int64_t>(std::ceil(clamped))};
    }
  }
  return max();
}

TimingSummary DurationHistogram::summary() const noexcept {
  // One pass over the bins for all four percentiles (summary() may run on the control thread
  // when live statistics are published).
  constexpr std::array<double, 4> kPercentiles{50.0, 90.0, 99.0, 99.9};
  const Copy c = copy();
  std::array<double, 4> out_ns{};
  if (c.count != 0) {
    std::array<std::uint64_t, 4> rank{};
    for (std::size_t i = 0; i < kPercentiles.size(); ++i) {
      rank[i] = nearest_rank(kPercentiles[i], c.count);
    }
    std::size_t next = 0;
    std::uint64_t cumulative = 0;
    for (int b = c.first; b <= c.last && next < rank.size(); ++b) {
      cumulative += c.bins[static_cast<std::size_t>(b)];
      while (next < rank.size() && cumulative >= rank[next]) {
        out_ns[next] = std::ceil(std::clamp(upper_edge_ns(b), c.min_ns, c.max_ns));
        ++next;
      }
    }
  }
  return TimingSummary{
      .count = c.count,
      .min_us = c.min_ns / 1e3,
      .mean_us = mean_ns() / 1e3,
      .p50_us = out_ns[0] / 1e3,
      .p90_us = out_ns[1] / 1e3,
      .p99_us = out_ns[2] / 1e3,
      .p999_us = out_ns[3] / 1e3,
      .max_us = c.max_ns / 1e3,
  };
}

}  // namespace hilstation::timing
