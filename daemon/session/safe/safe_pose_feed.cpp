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
}

}  // namespace hilstation::daemon
