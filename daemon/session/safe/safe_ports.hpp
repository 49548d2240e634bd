#pragma once
// What the SAFE control cycle needs from the outside world, in its two set-ups:
//   ValvePort   send a valve mask, read the newest valve report, close everything at the end;
//   PoseSource  frames into the session's SafePoseFeed (the camera thread in HIL, the
//               in-process camera of the emulated bench in simulate).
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
#include "daemon/session/board_link.hpp"
#include "daemon/session/safe/safe_pose_feed.hpp"
#include "drivers/link_config.hpp"
#include "drivers/valve_board_client.hpp"
#include "timing/clock.hpp"
#include "vision/frame_capture.hpp"
#include "vision/led_marker.hpp"
#include "vision/synthetic_camera.hpp"
#include "vision/table_calibration.hpp"

namespace hilstation::daemon {

class ValvePort {
 public:
  virtual ~ValvePort() = default;
  virtual void command(std::uint8_t open_mask, timing::TimePoint now) noexcept = 0;
  virtual std::optional<drivers::Versioned<drivers::ValveReportSample>> latest(
      timing::TimePoint now) noexcept = 0;
  [[nodiscard]] virtual drivers::LinkStats link_stats() const noexcept = 0;
  [[nodiscard]] virtual bool failed() const noexcept = 0;
  [[nodiscard]] virtual std::string failure() const = 0;
  // All valves closed; true when the board acknowledged it.
  virtual bool safe_stop() = 0;
};

class LinkValvePort final : public ValvePort {
 public:
  // Hello and arm within handshake_timeout; throws std::runtime_error naming the cause.
  LinkValvePort(const drivers::LinkConfig& link, std::uint8_t board_id,
                std::chrono::milliseconds handshake_timeout, spdlog::logger& logger);
  // An exception between arming and safe_stop() still closes and disarms; then the I/O thread,
  // which calls into client_, stops.
  ~LinkValvePort() override;

  void command(std::uint8_t open_mask, timing::TimePoint) noexcept override {
    (void)client_.command_valves(open_mask);
  }
  std::optional<drivers::Versioned<drivers::ValveReportSample>> latest(timing::TimePoint) noexcept override {
    return client_.latest_report();
  }
  drivers::LinkStats link_stats() const noexcept override { return link_.stats(); }
  bool failed() const noexcept override { return client_.link_failed(); }
  std::string failure() const override { return client_.link_error(); }
  bool safe_stop() override;

 private:
  BoardLink link_;
  drivers::ValveBoardClient client_;
};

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

class BenchValvePort final : public ValvePort {
 public:
  BenchValvePort(SafeBenchConfig bench, BenchCamera camera, timing::TimePoint now);

  void command(std::uint8_t open_mask, timing::TimePoint now) noexcept override;
  std::optional<drivers::Versioned<drivers::ValveReportSample>> latest(timing::TimePoint now) noexcept override;
  drivers::LinkStats link_stats() const noexcept override;
  bool failed() const noexcept override { return false; }
  std::string failure() const override { return {}; }
  bool safe_stop() override;

  // Renders every camera frame due up to `now` (at its exposure, `latency` before it arrives)
  // and hands each to the feed, stamped with its arrival time as a capture thread would.
  void capture_until(timing::TimePoint now, SafePoseFeed& feed);
  [[nodiscard]] const SafeBench& bench() const noexcept { return bench_; }

 private:
  void deliver(protocol::Message message, timing::TimePoint now);
  void absorb(timing::TimePoint now);

  std::uint8_t board_id_;  // before bench_, which takes the config
  std::chrono::nanoseconds close_wait_;  // closing delay + minimum on-time of the valves
  SafeBench bench_;
  BenchCamera camera_;
  std::chrono::nanoseconds frame_period_;
  timing::TimePoint next_frame_;
  vision::LedRenderer renderer_;
  cv::Mat frame_;
  std::vector<protocol::Frame> out_;
  drivers::ValveReportSample report_;
  std::uint64_t generation_ = 0;
  std::uint16_t seq_ = 0;
  std::uint16_t last_command_seq_ = 0;
  timing::TimePoint last_now_{};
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
