#include "daemon/session/safe/safe_ports.hpp"

#include <algorithm>
#include <cmath>
#include <variant>

#include <opencv2/imgproc.hpp>

namespace hilstation::daemon {

using namespace std::chrono_literals;

BenchValvePort::BenchValvePort(SafeBenchConfig bench, BenchCamera camera,
                               const LinkImpairmentConfig& radio, std::uint64_t radio_seed,
                               timing::TimePoint now)
    : bench_(bench, now),
      link_(bench_, bench.board.board_id, radio, radio_seed, now),
      camera_(std::move(camera)),
      frame_period_(std::chrono::nanoseconds(std::llround(1e9 / camera_.rate_Hz))),
      next_frame_(now + frame_period_) {}

void BenchValvePort::command(const std::uint8_t& open_mask, timing::TimePoint now) noexcept {
  last_command_seq_ = link_.send(protocol::ValveCommand{.open_mask = open_mask}, now);
}

drivers::LinkStats BenchValvePort::link_stats() const noexcept {
  drivers::LinkStats s;
  s.frames_tx = bench_.board().stats().frames_rx;
  s.frames_rx = bench_.board().stats().frames_tx;
  s.lost_frames = link_.frames_lost();
  s.crc_errors = link_.host_decoder_stats().crc_errors;
  s.rtt = link_.round_trip();
  return s;
}

drivers::DeactivateResult BenchValvePort::safe_stop() {
  return link_.deactivate(protocol::ValveCommand{.open_mask = 0}, link_.last_now(), 1000ms,
                          [](const drivers::ValveReportSample& r) { return r.applied_mask == 0; });
}

void BenchValvePort::capture_until(timing::TimePoint now, SafePoseFeed& feed) {
  for (; next_frame_ <= now; next_frame_ += frame_period_) {
    link_.advance(next_frame_);
    const auto origin = bench_.board().fault_origin();
    const CameraFaults faults =
        origin ? camera_faults_at(camera_.faults, timing::to_s(next_frame_ - *origin)) : CameraFaults{};
    if (faults.dropped) continue;
    const std::optional<sim::SafeState> seen = bench_.state_at(next_frame_ - camera_.latency);
    const sim::SafeState x = seen.value_or(bench_.state());
    ++camera_.scene.seed;  // fresh sensor noise in every frame
    camera_.scene.missing_led = faults.led_off;
    renderer_.render(camera_.calibration, camera_.marker,
                     vision::PlanarPose{x.position_I_m.x(), x.position_I_m.y(), x.theta_rad},
                     camera_.scene, frame_);
    feed.on_frame(frame_, next_frame_);
  }
}

CameraThread::CameraThread(const std::string& source, SafePoseFeed& feed,
                           std::chrono::milliseconds stall_after)
    : capture_(source, stall_after), feed_(feed) {
  thread_ = std::thread([this] {
    vision::CapturedFrame frame;
    cv::Mat grey;
    while (!stop_.load()) {
      if (!capture_.latest(frame)) {
        std::this_thread::sleep_for(2ms);
        continue;
      }
      // The tracker takes 8-bit grey; a stream decodes to BGR. A frame OpenCV cannot convert
      // is counted and skipped: the pose ages and the session holds the valves closed.
      const cv::Mat* image = &frame.image;
      if (frame.image.channels() == 3) {
        try {
          cv::cvtColor(frame.image, grey, cv::COLOR_BGR2GRAY);
        } catch (const cv::Exception&) {
          ++frame_errors_;
          continue;
        }
        image = &grey;
      }
      // steady_clock and the session's SteadyClock are both CLOCK_MONOTONIC.
      feed_.on_frame(*image, timing::TimePoint{std::chrono::duration_cast<std::chrono::nanoseconds>(
                                 frame.captured_at.time_since_epoch())});
    }
  });
}

CameraThread::~CameraThread() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
}

}  // namespace hilstation::daemon
