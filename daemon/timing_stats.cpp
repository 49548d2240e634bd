#include "daemon/timing_stats.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hilstation::daemon {
namespace {

// edges[k] = kMinTrackedNs * 10^(k / kBinsPerDecade), k = 0 .. kLogBins. Log bin b (1-based)
// covers [edges[b-1], edges[b]). Built once at static-initialisation time (no allocation).
struct Edges {
  std::array<double, TimingStats::kLogBins + 1> ns{};
  Edges() noexcept {
    for (int k = 0; k <= TimingStats::kLogBins; ++k) {
      ns[static_cast<std::size_t>(k)] =
          static_cast<double>(TimingStats::kMinTrackedNs) *
          std::pow(10.0, static_cast<double>(k) / TimingStats::kBinsPerDecade);
    }
    // Pin the ends exactly, so that kMaxTrackedNs falls in the overflow bin.
    ns.front() = static_cast<double>(TimingStats::kMinTrackedNs);
    ns.back() = static_cast<double>(TimingStats::kMaxTrackedNs);
  }
};

const Edges& edges() noexcept {
  static const Edges e;
  return e;
}
// Force construction before main() so that the first record() on the control thread does not run
// the guarded initialiser.
[[maybe_unused]] const Edges& kEdgesInit = edges();

}  // namespace

int TimingStats::bin_index(std::int64_t ns) noexcept {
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

double TimingStats::lower_edge_ns(int bin) noexcept {
  if (bin <= 0) {
    return 0.0;
  }
  if (bin >= kBinCount - 1) {
    return static_cast<double>(kMaxTrackedNs);
  }
  return edges().ns[static_cast<std::size_t>(bin - 1)];
}

double TimingStats::upper_edge_ns(int bin) noexcept {
  if (bin <= 0) {
    return static_cast<double>(kMinTrackedNs);
  }
  if (bin >= kBinCount - 1) {
    return std::numeric_limits<double>::infinity();
  }
  return edges().ns[static_cast<std::size_t>(bin)];
}

void TimingStats::record_ns(std::int64_t ns) noexcept {
  ns = std::max<std::int64_t>(ns, 0);
  ++bins_[static_cast<std::size_t>(bin_index(ns))];
  if (count_ == 0) {
    min_ns_ = ns;
    max_ns_ = ns;
  } else {
    min_ns_ = std::min(min_ns_, ns);
    max_ns_ = std::max(max_ns_, ns);
  }
  ++count_;
  sum_ns_ += static_cast<long double>(ns);
}

void TimingStats::reset() noexcept {
  bins_.fill(0);
  count_ = 0;
  min_ns_ = 0;
  max_ns_ = 0;
  sum_ns_ = 0.0L;
}

std::chrono::nanoseconds TimingStats::min() const noexcept {
  return std::chrono::nanoseconds{min_ns_};
}

std::chrono::nanoseconds TimingStats::max() const noexcept {
  return std::chrono::nanoseconds{max_ns_};
}

double TimingStats::mean_ns() const noexcept {
  return count_ == 0 ? 0.0 : static_cast<double>(sum_ns_ / static_cast<long double>(count_));
}

std::chrono::nanoseconds TimingStats::percentile(double p) const noexcept {
  if (count_ == 0) {
    return std::chrono::nanoseconds{0};
  }
  p = std::clamp(p, 0.0, 100.0);
  // Nearest rank: the smallest sample such that at least p % of samples are <= it.
  auto rank = static_cast<std::uint64_t>(std::ceil(p / 100.0 * static_cast<double>(count_)));
  rank = std::clamp<std::uint64_t>(rank, 1, count_);
  std::uint64_t cumulative = 0;
  for (int b = 0; b < kBinCount; ++b) {
    cumulative += bins_[static_cast<std::size_t>(b)];
    if (cumulative >= rank) {
      const double edge = upper_edge_ns(b);
      const double clamped =
          std::clamp(edge, static_cast<double>(min_ns_), static_cast<double>(max_ns_));
      return std::chrono::nanoseconds{static_cast<std::int64_t>(std::ceil(clamped))};
    }
  }
  return max();
}

TimingSummary TimingStats::summary() const noexcept {
  // One pass over the bins for all four percentiles (summary() may run on the control thread
  // when live statistics are published).
  constexpr std::array<double, 4> kPercentiles{50.0, 90.0, 99.0, 99.9};
  std::array<double, 4> out_ns{};
  if (count_ != 0) {
    std::array<std::uint64_t, 4> rank{};
    for (std::size_t i = 0; i < kPercentiles.size(); ++i) {
      rank[i] = std::clamp<std::uint64_t>(
          static_cast<std::uint64_t>(
              std::ceil(kPercentiles[i] / 100.0 * static_cast<double>(count_))),
          1, count_);
    }
    std::size_t next = 0;
    std::uint64_t cumulative = 0;
    for (int b = 0; b < kBinCount && next < rank.size(); ++b) {
      cumulative += bins_[static_cast<std::size_t>(b)];
      while (next < rank.size() && cumulative >= rank[next]) {
        out_ns[next] = std::ceil(std::clamp(upper_edge_ns(b), static_cast<double>(min_ns_),
                                            static_cast<double>(max_ns_)));
        ++next;
      }
    }
  }
  return TimingSummary{
      .count = count_,
      .min_us = static_cast<double>(min_ns_) / 1e3,
      .mean_us = mean_ns() / 1e3,
      .p50_us = out_ns[0] / 1e3,
      .p90_us = out_ns[1] / 1e3,
      .p99_us = out_ns[2] / 1e3,
      .p999_us = out_ns[3] / 1e3,
      .max_us = static_cast<double>(max_ns_) / 1e3,
  };
}

}  // namespace hilstation::daemon
