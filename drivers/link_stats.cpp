#include "drivers/link_stats.hpp"

#include <algorithm>
#include <cmath>

namespace hilstation::drivers {
namespace {

constexpr auto kRelaxed = std::memory_order_relaxed;

void store_max(std::atomic<std::int64_t>& target, std::int64_t value) noexcept {
  std::int64_t current = target.load(kRelaxed);
  while (value > current && !target.compare_exchange_weak(current, value, kRelaxed)) {
  }
}

void store_min(std::atomic<std::int64_t>& target, std::int64_t value) noexcept {
  std::int64_t current = target.load(kRelaxed);
  while (value < current && !target.compare_exchange_weak(current, value, kRelaxed)) {
  }
}

// Geometric centre of bin i >= 1 in nanoseconds.
double bin_centre_ns(std::size_t index) noexcept {
  const double exponent = (static_cast<double>(index) - 0.5) / RttHistogram::kBinsPerOctave;
  return static_cast<double>(RttHistogram::kFirstBinUpper_ns) * std::exp2(exponent);
}

double ns_to_ms(double ns) noexcept { return ns / 1e6; }

}  // namespace

std::size_t RttHistogram::bin_index(std::int64_t rtt_ns) noexcept {
  if (rtt_ns < kFirstBinUpper_ns) return 0;
  const double octaves = std::log2(static_cast<double>(rtt_ns) / kFirstBinUpper_ns);
  const auto index = static_cast<std::size_t>(octaves * kBinsPerOctave) + 1;
  return std::min(index, kBinCount - 1);
}

void RttHistogram::record(std::chrono::nanoseconds rtt) noexcept {
  const std::int64_t ns = std::max<std::int64_t>(rtt.count(), 0);
  bins_[bin_index(ns)].fetch_add(1, kRelaxed);
  store_min(min_ns_, ns);
  store_max(max_ns_, ns);
  count_.fetch_add(1, kRelaxed);
}

double RttHistogram::percentile_ms(double q) const noexcept {
  std::array<std::uint64_t, kBinCount> bins{};
  std::uint64_t total = 0;
  for (std::size_t i = 0; i < kBinCount; ++i) {
    bins[i] = bins_[i].load(kRelaxed);
    total += bins[i];
  }
  if (total == 0) return 0.0;
  const double min_ns = static_cast<double>(min_ns_.load(kRelaxed));
  const double max_ns = static_cast<double>(max_ns_.load(kRelaxed));
  q = std::clamp(q, 0.0, 1.0);
  // Rank of the sample that the percentile names (nearest-rank method), 1-based.
  const auto rank = std::max<std::uint64_t>(
      1, static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(total))));
  std::uint64_t cumulative = 0;
  for (std::size_t i = 0; i < kBinCount; ++i) {
    cumulative += bins[i];
    if (cumulative >= rank) {
      const double centre = i == 0 ? min_ns : bin_centre_ns(i);
      return ns_to_ms(std::clamp(centre, min_ns, max_ns));
    }
  }
  return ns_to_ms(max_ns);
}

RttSummary RttHistogram::summary() const noexcept {
  RttSummary summary;
  summary.count = count_.load(kRelaxed);
  if (summary.count == 0) return summary;
  summary.p50_ms = percentile_ms(0.50);
  summary.p99_ms = percentile_ms(0.99);
  summary.min_ms = ns_to_ms(static_cast<double>(min_ns_.load(kRelaxed)));
  summary.max_ms = ns_to_ms(static_cast<double>(max_ns_.load(kRelaxed)));
  return summary;
}

SequenceObservation SequenceTracker::observe(std::uint16_t seq) noexcept {
  SequenceObservation observation;
  if (!seen_) {
    seen_ = true;
    last_ = seq;
    return observation;
  }
  const auto step = static_cast<std::uint16_t>(seq - last_);  // modulo 2^16
  if (step == 0) {
    observation.duplicate = true;
  } else if (step <= 0x8000) {
    observation.lost = step - 1u;
  } else {
    observation.reset = true;
  }
  last_ = seq;
  return observation;
}

void LinkStatsRecorder::record_tx_frame(std::size_t wire_bytes) noexcept {
  frames_tx_.fetch_add(1, kRelaxed);
  bytes_tx_.fetch_add(wire_bytes, kRelaxed);
}

void LinkStatsRecorder::record_tx_refused() noexcept { tx_refused_.fetch_add(1, kRelaxed); }

void LinkStatsRecorder::record_rx_bytes(std::size_t bytes) noexcept {
  bytes_rx_.fetch_add(bytes, kRelaxed);
}

SequenceObservation LinkStatsRecorder::record_rx_frame(std::uint8_t board_id,
                                                       std::uint16_t seq) noexcept {
  frames_rx_.fetch_add(1, kRelaxed);
  const SequenceObservation observation = sequences_[board_id].observe(seq);
  if (observation.lost > 0) lost_frames_.fetch_add(observation.lost, kRelaxed);
  if (observation.duplicate) duplicate_frames_.fetch_add(1, kRelaxed);
  if (observation.reset) sequence_resets_.fetch_add(1, kRelaxed);
  return observation;
}

void LinkStatsRecorder::record_decoder(const protocol::DecoderStats& decoder) noexcept {
  crc_errors_.store(decoder.crc_errors, kRelaxed);
  framing_errors_.store(decoder.framing_errors, kRelaxed);
  oversize_frames_.store(decoder.oversize_frames, kRelaxed);
  non_finite_.store(decoder.non_finite, kRelaxed);
  version_mismatches_.store(decoder.version_mismatches, kRelaxed);
  bytes_discarded_.store(decoder.bytes_discarded, kRelaxed);
}

LinkStats LinkStatsRecorder::snapshot() const noexcept {
  LinkStats stats;
  stats.frames_tx = frames_tx_.load(kRelaxed);
  stats.frames_rx = frames_rx_.load(kRelaxed);
  stats.bytes_tx = bytes_tx_.load(kRelaxed);
  stats.bytes_rx = bytes_rx_.load(kRelaxed);
  stats.tx_refused = tx_refused_.load(kRelaxed);
  stats.crc_errors = crc_errors_.load(kRelaxed);
  stats.framing_errors = framing_errors_.load(kRelaxed);
  stats.oversize_frames = oversize_frames_.load(kRelaxed);
  stats.non_finite = non_finite_.load(kRelaxed);
  stats.version_mismatches = version_mismatches_.load(kRelaxed);
  stats.bytes_discarded = bytes_discarded_.load(kRelaxed);
  stats.lost_frames = lost_frames_.load(kRelaxed);
  stats.duplicate_frames = duplicate_frames_.load(kRelaxed);
  stats.sequence_resets = sequence_resets_.load(kRelaxed);
  stats.rtt = rtt_.summary();
  return stats;
}

}  // namespace hilstation::drivers
