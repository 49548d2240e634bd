#include "daemon/session/safe/safe_pose_feed.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hilstation::daemon {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
// Longest gap bridged by prediction steps; a longer one is a stalled camera, and the pose is
// stale long before the estimator could matter.
constexpr std::int64_t kMaxCoastFrames = 200;

std::int64_t ns_of(timing::TimePoint t) noexcept { return t.time_since_epoch().count(); }

}  // namespace

controllers::SafePose extrapolate(const PoseEstimate& e, timing::TimePoint t) noexcept {
  const double age_s = 1e-9 * static_cast<double>(ns_of(t) - e.frame_time_ns);
  return {e.pose.X_m + e.rate.X_dot_m_s * age_s, e.pose.Y_m + e.rate.Y_dot_m_s * age_s,
          e.pose.theta_rad + e.rate.theta_rate_rad_s * age_s};
}

SafePoseFeed::SafePoseFeed(vision::LedTracker tracker, controllers::SafePoseEstimator estimator,
                           double camera_rate_Hz, std::chrono::nanoseconds camera_latency,
                           std::chrono::nanoseconds restart_after)
    : tracker_(std::move(tracker)),
      estimator_(estimator),
      fresh_estimator_(estimator),
      frame_period_(std::chrono::nanoseconds(std::llround(1e9 / camera_rate_Hz))),
      camera_latency_(camera_latency),
      restart_after_(restart_after) {}

void SafePoseFeed::on_frame(const cv::Mat& frame, timing::TimePoint arrived_at) noexcept {
  const timing::TimePoint captured_at = arrived_at - camera_latency_;
  if (ignoring_.load()) {
    ++state_.frames_ignored;
    published_.set(state_);
    return;
  }
  if (last_frame_ && captured_at > *last_frame_) {
    // Frames the camera or the capture lost: the estimator predicts through them.
    const std::int64_t periods = std::llround(static_cast<double>((captured_at - *last_frame_).count()) /
                                              static_cast<double>(frame_period_.count()));
    const std::int64_t missing = std::clamp<std::int64_t>(periods - 1, 0, kMaxCoastFrames);
    for (std::int64_t i = 0; i < missing; ++i) estimator_.update({kNan, kNan, kNan});
    state_.frames_missing += static_cast<std::uint64_t>(missing);
  }
  last_frame_ = captured_at;
  const vision::TrackResult result = tracker_.track(frame, captured_at);
  ++state_.frames;
  if (result.search == vision::TrackSearch::fallback) ++state_.tracker_fallbacks;
  state_.frame_time_ns = ns_of(captured_at);
  state_.status = result.status;
  state_.leds = result.leds;
  state_.track_ms = result.elapsed_ms;
  if (result.ok()) {
    const controllers::SafePose measured{result.pose.x_m, result.pose.y_m, result.pose.theta_rad};
    if (state_.valid && state_.frame_time_ns - state_.pose_time_ns > restart_after_.count()) {
      estimator_ = fresh_estimator_;
      ++state_.restarts;
    }
    estimator_.update(measured);
    state_.measured = {measured.X_m, measured.Y_m, measured.theta_rad};
    state_.pose_time_ns = state_.frame_time_ns;
    state_.valid = true;
  } else {
    estimator_.update({kNan, kNan, kNan});
    state_.measured = {kNan, kNan, kNan};
    ++state_.frames_without_pose;
  }
  if (state_.valid) {
    state_.pose = estimator_.pose();
    state_.rate = estimator_.rate();
  }
  published_.set(state_);
  keep_snapshot(frame, result);
}

void SafePoseFeed::keep_snapshot(const cv::Mat& frame, const vision::TrackResult& result) noexcept {
  const std::int64_t every = snapshot_every_ns_.load(std::memory_order_relaxed);
  if (every == 0) return;
  std::lock_guard lock(snapshot_mutex_);
  if (!snapshot_.frame.empty() && state_.frame_time_ns - snapshot_.frame_time_ns < every) return;
  try {
    frame.copyTo(snapshot_.frame);
    const auto& blobs = tracker_.blobs();
    snapshot_.candidates_px.clear();
    for (const auto& b : blobs) snapshot_.candidates_px.push_back(b.centroid_px);
    snapshot_.leds_px.clear();
    for (std::size_t i = 0; result.ok() && i < result.leds; ++i) {
      if (result.blob_of_led[i] < blobs.size()) snapshot_.leds_px.push_back(blobs[result.blob_of_led[i]].centroid_px);
    }
    snapshot_.frame_time_ns = state_.frame_time_ns;
    snapshot_.frame_number = state_.frames;
  } catch (const std::exception&) {
    snapshot_.frame.release();  // out of memory: no snapshot, the tracking goes on
  }
}

bool SafePoseFeed::snapshot(CameraSnapshot& out) const {
  std::lock_guard lock(snapshot_mutex_);
  if (snapshot_.frame.empty()) return false;
  snapshot_.frame.copyTo(out.frame);
  out.candidates_px = snapshot_.candidates_px;
  out.leds_px = snapshot_.leds_px;
  out.frame_time_ns = snapshot_.frame_time_ns;
  out.frame_number = snapshot_.frame_number;
  return true;
}

}  // namespace hilstation::daemon
