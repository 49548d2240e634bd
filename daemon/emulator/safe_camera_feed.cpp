#include "daemon/emulator/safe_camera_feed.hpp"

#include <utility>

namespace hilstation::daemon {

SafeCameraFeed::SafeCameraFeed(SafeCameraConfig config, timing::Clock& clock, PoseSource& poses)
    : config_(std::move(config)), clock_(clock), poses_(poses) {
  // A bad scene is refused here, not on the server thread.
  renderer_.render(config_.calibration, config_.marker, {}, config_.scene, grey_);
  server_ = std::make_unique<MjpegServer>(
      config_.port, config_.rate_Hz,
      [this](std::uint64_t index, cv::Mat& out) { return frame(index, out); });
}

SafeCameraStats SafeCameraFeed::stats() const noexcept {
  return {.frames_rendered = rendered_, .frames_sent = server_->frames_sent(),
          .frames_dropped = dropped_};
}

CameraFaults SafeCameraFeed::faults_at(timing::TimePoint now) const {
  const auto origin = poses_.fault_origin();
  return origin ? camera_faults_at(config_.faults, timing::to_s(now - *origin)) : CameraFaults{};
}

// Frame `index` of the stream: the pose `latency` ago, fresh noise for each frame.
bool SafeCameraFeed::frame(std::uint64_t index, cv::Mat& out) {
  const timing::TimePoint now = clock_.now();
  const CameraFaults faults = faults_at(now);
  if (faults.dropped) {
    ++dropped_;
    return false;
  }
  const vision::PlanarPose pose = poses_.pose_at(now, now - config_.latency);
  vision::SyntheticScene scene = config_.scene;
  scene.seed = config_.scene.seed + index;
  scene.missing_led = faults.led_off;
  renderer_.render(config_.calibration, config_.marker, pose, scene, out);
  ++rendered_;
  return true;
}

}  // namespace hilstation::daemon
