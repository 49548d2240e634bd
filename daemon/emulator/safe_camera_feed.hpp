#pragma once
// The overhead camera of `hilstation emulate safe` (issue 4, "Emulator"): frames of the
// platform's LEDs rendered by vision::LedRenderer at the pose the platform had `latency` before
// the frame leaves, served by MjpegServer at a fixed rate so that vision::FrameCapture opens it
// as it would a network camera. The camera:drop fault sends nothing during its window (the
// connection stays open, as a camera that stops delivering); ledN:fail renders the marker
// without LED N. Times on the board's fault clock.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "daemon/core/fault_spec.hpp"
#include "daemon/emulator/mjpeg_server.hpp"
#include "timing/clock.hpp"
#include "vision/led_marker.hpp"
#include "vision/synthetic_camera.hpp"
#include "vision/table_calibration.hpp"

namespace hilstation::daemon {

// Where the platform is, as the camera sees it. Called on the camera's thread: an
// implementation shared with another thread locks inside.
class PoseSource {
 public:
  virtual ~PoseSource() = default;
  // Catches the world up to `now`, then returns the platform's pose at `seen` (<= now).
  virtual vision::PlanarPose pose_at(timing::TimePoint now, timing::TimePoint seen) = 0;
  // Time zero of the fault clock (nullopt until it starts).
  [[nodiscard]] virtual std::optional<timing::TimePoint> fault_origin() const = 0;
};

struct SafeCameraConfig {
  std::uint16_t port = 0;  // 0: any free port
  double rate_Hz = 20.0;
  std::chrono::nanoseconds latency = std::chrono::milliseconds(30);
  vision::TableCalibration calibration = vision::nominal_safe_calibration();
  vision::LedMarker marker = vision::default_led_marker();
  vision::SyntheticScene scene;  // noise, blur, gain, size; the seed of the first frame
  std::vector<FaultSpec> faults;  // camera:drop and ledN:fail are used, the others ignored
};

struct SafeCameraStats {
  std::uint64_t frames_rendered = 0;
  std::uint64_t frames_sent = 0;
  std::uint64_t frames_dropped = 0;  // camera ticks inside a camera:drop window
};

class SafeCameraFeed {
 public:
  // Starts serving; throws std::runtime_error if the port cannot be bound and
  // std::invalid_argument for a rate <= 0 or a scene render_leds refuses. `clock` and `poses`
  // must outlive the feed.
  SafeCameraFeed(SafeCameraConfig config, timing::Clock& clock, PoseSource& poses);

  [[nodiscard]] std::string url() const { return server_->url(); }
  [[nodiscard]] SafeCameraStats stats() const noexcept;

 private:
  bool frame(std::uint64_t index, cv::Mat& out);
  [[nodiscard]] CameraFaults faults_at(timing::TimePoint now) const;

  SafeCameraConfig config_;
  timing::Clock& clock_;
  PoseSource& poses_;
  vision::LedRenderer renderer_;
  cv::Mat grey_;
  std::atomic<std::uint64_t> rendered_{0};
  std::atomic<std::uint64_t> dropped_{0};
  std::unique_ptr<MjpegServer> server_;  // last: its thread uses the members above
};

}  // namespace hilstation::daemon
