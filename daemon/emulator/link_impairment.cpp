#include "daemon/emulator/link_impairment.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <utility>

namespace hilstation::daemon {

LinkImpairmentConfig radio_link_config(const RadioOptions& radio, double baud_Bd,
                                       std::vector<FaultSpec> faults) {
  return LinkImpairmentConfig{.baud_rate_Bd = baud_Bd,
                              .latency = timing::from_ms(radio.latency_ms),
                              .jitter = timing::from_ms(radio.jitter_ms),
                              .loss_probability = radio.loss,
                              .corrupt_probability = radio.corrupt,
                              .faults = std::move(faults)};
}

bool keeps_frames_whole(const LinkImpairmentConfig& config) noexcept {
  return config.corrupt_probability <= 0.0 &&
         std::none_of(config.faults.begin(), config.faults.end(),
                      [](const FaultSpec& f) { return f.target == FaultTarget::Link; });
}

LinkImpairment::LinkImpairment(LinkImpairmentConfig config, std::mt19937_64& rng)
    : config_(std::move(config)), rng_(rng) {
  // Only the link faults act here; looked up for every byte.
  std::erase_if(config_.faults, [](const FaultSpec& f) { return f.target != FaultTarget::Link; });
  byte_time_ = config_.baud_rate_Bd > 0.0
                   ? std::chrono::nanoseconds{static_cast<std::int64_t>(
                         std::llround(1e9 * config_.bits_per_byte / config_.baud_rate_Bd))}
                   : std::chrono::nanoseconds{0};
}

LinkImpairment::Effective LinkImpairment::effective_at(timing::TimePoint t) const noexcept {
  Effective e{.loss = config_.loss_probability,
              .corrupt = config_.corrupt_probability,
              .latency = config_.latency};
  if (!fault_origin_ || config_.faults.empty()) return e;
  const double t_s = timing::to_s(t - *fault_origin_);
  for (const FaultSpec& f : config_.faults) {
    if (f.target != FaultTarget::Link || !f.active_at(t_s)) continue;
    switch (f.kind) {
      case FaultKind::Loss:  // independent of the base loss: P = 1 - (1 - a)(1 - b)
        e.loss = 1.0 - (1.0 - e.loss) * (1.0 - f.value);
        break;
      case FaultKind::Corrupt:
        e.corrupt = 1.0 - (1.0 - e.corrupt) * (1.0 - f.value);
        break;
      case FaultKind::Latency:
        e.latency +=
            timing::from_ms(f.value);
        break;
      case FaultKind::Drop:
        e.outage = true;
        break;
      default:
        break;
    }
  }
  return e;
}

std::chrono::nanoseconds LinkImpairment::draw_jitter() {
  if (config_.jitter.count() <= 0) return std::chrono::nanoseconds{0};
  return std::chrono::nanoseconds{
      std::uniform_int_distribution<std::int64_t>(0, config_.jitter.count())(rng_)};
}

timing::TimePoint LinkImpairment::in_order(timing::TimePoint at) noexcept {
  if (last_delivery_ && at < *last_delivery_) at = *last_delivery_;  // a radio keeps order
  last_delivery_ = at;
  return at;
}

bool LinkImpairment::draw(double probability) {
  if (probability <= 0.0) return false;
  if (probability >= 1.0) return true;
  return std::uniform_real_distribution<double>(0.0, 1.0)(rng_) < probability;
}

void LinkImpairment::push(std::span<const std::byte> bytes, timing::TimePoint now) {
  // Without a link fault to time, every byte sees the same impairment: looked up once.
  const bool timeless = !fault_origin_ || config_.faults.empty();
  const Effective base = effective_at(now);
  for (const std::byte b : bytes) {
    ++stats_.bytes_in;
    const timing::TimePoint start = line_free_ ? std::max(now, *line_free_) : now;
    const timing::TimePoint done = start + byte_time_;
    line_free_ = done;
    const Effective e = timeless ? base : effective_at(start);
    const bool delimiter = b == std::byte{0};
    if (!in_frame_ && !delimiter) {  // first byte of a frame: its fate and its jitter
      in_frame_ = true;
      ++stats_.frames_in;
      frame_lost_ = draw(e.loss);
      if (frame_lost_) ++stats_.frames_lost;
      frame_delay_ = e.latency + draw_jitter();
    } else if (!in_frame_) {
      frame_delay_ = e.latency;  // a delimiter between frames
    }
    const bool lost = in_frame_ && frame_lost_;
    if (delimiter) in_frame_ = false;
    if (lost) {
      ++stats_.bytes_lost;
      continue;
    }
    if (e.outage) {
      ++stats_.bytes_outage;
      continue;
    }
    if (queued_bytes() >= config_.capacity_bytes) {
      ++stats_.bytes_overflow;
      continue;
    }
    std::byte value = b;
    if (draw(e.corrupt)) {
      const int bit = std::uniform_int_distribution<int>(0, 7)(rng_);
      value ^= static_cast<std::byte>(1u << bit);
      ++stats_.bytes_corrupted;
    }
    queue_.push_back(TimedByte{.at = in_order(done + frame_delay_), .value = value});
  }
}

std::optional<timing::TimePoint> LinkImpairment::push_whole(std::size_t wire_bytes,
                                                            timing::TimePoint now) {
  assert(keeps_frames_whole() && !in_frame_ && wire_bytes >= 3);
  // push()'s steps for [0x00, stuffed bytes, 0x00]: the leading delimiter arrives after its own
  // byte time and the latency; the frame's fate and jitter are drawn at its first stuffed byte;
  // every later byte arrives one byte time after the one before it, so the trailing delimiter
  // arrives after all wire_bytes byte times, the latency and the jitter, and no earlier than the
  // last byte the radio delivered before.
  const timing::TimePoint start = line_free_ ? std::max(now, *line_free_) : now;
  line_free_ = start + static_cast<std::int64_t>(wire_bytes) * byte_time_;
  stats_.bytes_in += wire_bytes;
  ++stats_.frames_in;
  const bool fits = queued_bytes() + wire_bytes <= config_.capacity_bytes;
  const timing::TimePoint leading = start + byte_time_ + config_.latency;
  const bool lost = draw(config_.loss_probability);
  const std::chrono::nanoseconds jitter = draw_jitter();  // for a lost frame too, as push() draws
  if (lost) {
    ++stats_.frames_lost;
    stats_.bytes_lost += wire_bytes - 1;
    if (!fits) {
      ++stats_.bytes_overflow;  // the leading delimiter
      return std::nullopt;
    }
    (void)in_order(leading);
    stats_.bytes_out += 1;  // the leading delimiter, on its own
    return std::nullopt;
  }
  if (!fits) {
    stats_.bytes_overflow += wire_bytes;
    return std::nullopt;
  }
  (void)in_order(leading);
  whole_bytes_queued_ += wire_bytes;
  return in_order(*line_free_ + config_.latency + jitter);
}

void LinkImpairment::delivered_whole(std::size_t wire_bytes) noexcept {
  whole_bytes_queued_ -= wire_bytes;
  stats_.bytes_out += wire_bytes;
}

std::optional<timing::TimePoint> LinkImpairment::next_delivery() const noexcept {
  if (head_ == queue_.size()) return std::nullopt;
  return queue_[head_].at;
}

std::size_t LinkImpairment::pop_due(timing::TimePoint now, std::vector<TimedByte>& out) {
  std::size_t n = 0;
  while (head_ < queue_.size() && queue_[head_].at <= now) {
    out.push_back(queue_[head_++]);
    ++n;
  }
  stats_.bytes_out += n;
  if (head_ == queue_.size()) {
    queue_.clear();
    head_ = 0;
  } else if (head_ >= 4096 && head_ * 2 >= queue_.size()) {
    queue_.erase(queue_.begin(), queue_.begin() + static_cast<std::ptrdiff_t>(head_));
    head_ = 0;
  }
  return n;
}

void LinkImpairment::clear() noexcept {
  queue_.clear();
  head_ = 0;
  whole_bytes_queued_ = 0;
  line_free_.reset();
  last_delivery_.reset();
  in_frame_ = false;
  frame_lost_ = false;
}

}  // namespace hilstation::daemon
