#include "drivers/link_stats.hpp"

namespace hilstation::drivers {
namespace {

constexpr auto kRelaxed = std::memory_order_relaxed;

}  // namespace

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
