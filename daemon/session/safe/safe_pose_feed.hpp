#pragma once
// From camera frames to the pose the SAFE law uses (thesis §3.3.1 "vision-based position
// determination"): each frame is tracked (vision::LedTracker) and fed to the alpha-beta pose
// tracker (controllers::SafePoseEstimator) at the camera rate; the control thread takes the
// newest estimate, lock-free, and extrapolates it to its own cycle time. The tracker gets each
// frame's exposure time, to search a window around where the last poses put the LEDs.
//
// A frame without a pose (an LED hidden, a reflection that breaks the match) and every frame the
// capture lost in between only advance the estimator's prediction: it is never corrected with a
// guessed pose; pose_time stays at the last frame that did have one, so the control thread sees
// the pose age grow and stops firing once it is stale.
//
// Threads: on_frame() from one thread at a time (the vision thread in HIL, the control thread in
// simulate); latest(), set_ignoring(), request_snapshots() and snapshot() from any thread.
//
// Snapshots (the console's camera view): once requested, a copy of the newest frame with the
// blobs the tracker saw is kept at most every `every`; nothing is copied until then.

#include <array>
#include <atomic>
#include <cstdint>
#include <mutex>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "controllers/safe/safe_tracking_error.hpp"
#include "drivers/latest_value.hpp"
#include "timing/clock.hpp"
#include "vision/led_tracker.hpp"

namespace hilstation::daemon {

struct PoseEstimate {
  bool valid = false;                 // the estimator has seen at least one pose
  controllers::SafePose pose;         // at frame_time (table frame, theta unwrapped)
  controllers::SafePoseRate rate;
  std::int64_t pose_time_ns = 0;      // exposure time of the newest frame with a pose
  std::int64_t frame_time_ns = 0;     // exposure time of the newest frame (the estimate's time)
  std::array<double, 3> measured{};   // that frame's tracked X, Y, theta; NaN without a pose
  vision::TrackStatus status = vision::TrackStatus::bad_frame;  // that frame's
  std::size_t leds = 0;
  double track_ms = 0.0;
  std::uint64_t frames = 0;           // frames tracked
  std::uint64_t frames_without_pose = 0;
  std::uint64_t tracker_fallbacks = 0;  // the tracker's window failed, the whole frame searched
  std::uint64_t frames_ignored = 0;   // arrived while set_ignoring(true) (host camera:drop)
  std::uint64_t frames_missing = 0;   // camera periods with no frame, between two frames
  std::uint64_t restarts = 0;         // estimator restarted after a gap
};

// A frame as the tracker saw it.
struct CameraSnapshot {
  cv::Mat frame;                            // as captured
  std::vector<cv::Point2d> candidates_px;   // every blob within the area limits
  std::vector<cv::Point2d> leds_px;         // the blobs matched to the marker's LEDs (a pose)
  std::int64_t frame_time_ns = 0;           // exposure
  std::uint64_t frame_number = 0;           // PoseEstimate::frames when it was kept
};

// A pose estimate carried forward to `t` with its rates (constant velocity and spin).
[[nodiscard]] controllers::SafePose extrapolate(const PoseEstimate& e, timing::TimePoint t) noexcept;

class SafePoseFeed {
 public:
  // camera_latency: how much earlier than its arrival a frame was exposed (measured for the
  // camera: the emulator's truth, an LED blink test); the pose is dated to the exposure.
  // restart_after: a pose that follows a gap this long (no pose) restarts the estimator from it,
  // so that the rates are not the jump across the gap.
  SafePoseFeed(vision::LedTracker tracker, controllers::SafePoseEstimator estimator,
               double camera_rate_Hz, std::chrono::nanoseconds camera_latency = {},
               std::chrono::nanoseconds restart_after = std::chrono::milliseconds(250));

  void on_frame(const cv::Mat& frame, timing::TimePoint arrived_at) noexcept;
  // While true, frames are counted and dropped before the tracker (fault injection).
  void set_ignoring(bool ignoring) noexcept { ignoring_.store(ignoring); }

  [[nodiscard]] std::optional<drivers::Versioned<PoseEstimate>> latest() const noexcept {
    return published_.try_get();
  }

  // From now on keep a snapshot at most every `every`.
  void request_snapshots(std::chrono::nanoseconds every) noexcept { snapshot_every_ns_.store(every.count()); }
  // The newest snapshot into `out` (its buffers reused); false while there is none.
  bool snapshot(CameraSnapshot& out) const;

 private:
  vision::LedTracker tracker_;
  controllers::SafePoseEstimator estimator_;
  const controllers::SafePoseEstimator fresh_estimator_;
  std::chrono::nanoseconds frame_period_;
  std::chrono::nanoseconds camera_latency_;
  std::chrono::nanoseconds restart_after_;
  std::atomic<bool> ignoring_{false};
  std::optional<timing::TimePoint> last_frame_;
  PoseEstimate state_;
  drivers::LatestValue<PoseEstimate> published_;
  std::atomic<std::int64_t> snapshot_every_ns_{0};
  mutable std::mutex snapshot_mutex_;
  CameraSnapshot snapshot_;  // guarded by snapshot_mutex_
  void keep_snapshot(const cv::Mat& frame, const vision::TrackResult& result) noexcept;
};

}  // namespace hilstation::daemon
