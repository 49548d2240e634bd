#pragma once
// What the SAFE control cycle needs from the outside world, in its two set-ups:
//   ValvePort   send a valve mask, read the newest valve report, close everything at the end
//               (the board port every session has, daemon/session/board_port.hpp);
//   frames      into the session's SafePoseFeed: the camera thread in HIL, the in-process
//               camera of the emulated bench in simulate.
// HIL: LinkValvePort (the valve board behind a link) + CameraThread (vision::FrameCapture on
// any cv::VideoCapture source). Simulate: BenchValvePort owns the SafeBench (valve board +
// platform physics) and renders the camera frames of it itself.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/core.hpp>
#include <spdlog/logger.h>

#include "daemon/core/fault_spec.hpp"
#include "daemon/emulator/safe_bench.hpp"
#include "daemon/session/board_port.hpp"
#include "daemon/session/in_process_board.hpp"
#include "daemon/session/safe/safe_pose_feed.hpp"
#include "drivers/link_config.hpp"
#include "drivers/valve_board_client.hpp"
#include "timing/clock.hpp"
#include "vision/frame_capture.hpp"
#include "vision/led_marker.hpp"
#include "vision/synthetic_camera.hpp"
#include "vision/table_calibration.hpp"

namespace hilstation::daemon {

using ValvePort = BoardPort<drivers::ValveBoardClient::Command, drivers::ValveReportSample>;
using LinkValvePort = LinkBoardPort<drivers::ValveBoardClient>;

// The in-process camera of the emulated bench: what `hilstation emulate safe` serves, rendered
// straight into the feed.
struct BenchCamera {
  vision::TableCalibration calibration;
  vision::LedMarker marker;
  vision::SyntheticScene scene;
  double rate_Hz = 20.0;
  std::chrono::nanoseconds latency{0};
  std::vector<FaultSpec> faults;  // camera:drop, ledN:fail, on the valve board's fault clock
};

// The emulated bench driven from the control thread: the same valve board, platform, radio
// (daemon/session/in_process_board.hpp) and camera as `hilstation emulate safe`.
class BenchValvePort final : public ValvePort {
 public:
  // The radio's streams come from `radio_seed`, as the emulator's --seed does.
  BenchValvePort(SafeBenchConfig bench, BenchCamera camera, const LinkImpairmentConfig& radio,
                 std::uint64_t radio_seed, timing::TimePoint now);

  void command(const std::uint8_t& open_mask, timing::TimePoint now) noexcept override;
  std::optional<drivers::Versioned<drivers::ValveReportSample>> latest(
      timing::TimePoint now) noexcept override {
    return link_.latest(now);
  }
  std::uint16_t last_command_seq() const noexcept override { return last_command_seq_; }
  drivers::LinkStats link_stats() const noexcept override;
  bool failed() const noexcept override { return false; }
  std::string failure() const override { return {}; }
  // Every valve closed until a report acknowledges it with every valve closed (1 s at most,
  // the closing delay and minimum on-time included), then disarmed, on simulated time.
  drivers::DeactivateResult safe_stop() override;

  // Renders every camera frame due up to `now` (at its exposure, `latency` before it arrives)
  // and hands each to the feed, stamped with its arrival time as a capture thread would.
  void capture_until(timing::TimePoint now, SafePoseFeed& feed);
  [[nodiscard]] const SafeBench& bench() const noexcept { return bench_; }

 private:
  SafeBench bench_;
  InProcessBoard<SafeBench, protocol::ValveReport, drivers::ValveReportSample> link_;
  BenchCamera camera_;
  std::chrono::nanoseconds frame_period_;
  timing::TimePoint next_frame_;
  vision::LedRenderer renderer_;
  cv::Mat frame_;
  std::uint16_t last_command_seq_ = 0;
};

// HIL: grabs from the camera source on its own thread (vision::FrameCapture keeps the newest
// frame) and tracks every new frame into the feed on this one.
class CameraThread {
 public:
  CameraThread(const std::string& source, SafePoseFeed& feed, std::chrono::milliseconds stall_after);
  ~CameraThread();
  CameraThread(const CameraThread&) = delete;
  CameraThread& operator=(const CameraThread&) = delete;
  [[nodiscard]] vision::CaptureStats stats() const { return capture_.stats(); }
  // Lock-free, for the control cycle (stats() takes the capture's lock).
  [[nodiscard]] vision::CaptureState state() const noexcept { return capture_.state(); }
  [[nodiscard]] std::uint64_t frame_errors() const noexcept { return frame_errors_.load(); }

 private:
  vision::FrameCapture capture_;
  SafePoseFeed& feed_;
  std::atomic<std::uint64_t> frame_errors_{0};  // frames OpenCV could not convert
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace hilstation::daemon
