#include "daemon/session/safe/safe_ports.hpp"

#include <algorithm>
#include <cmath>
#include <variant>

#include <opencv2/imgproc.hpp>

namespace hilstation::daemon {

using namespace std::chrono_literals;

namespace {

std::int64_t to_ns(timing::TimePoint t) { return t.time_since_epoch().count(); }

}  // namespace

LinkValvePort::LinkValvePort(const drivers::LinkConfig& link, std::uint8_t board_id,
                             std::chrono::milliseconds handshake_timeout, spdlog::logger& logger)
    : link_(link, logger), client_(link_.framed(), board_id, logger) {
  try {
    (void)client_.configure(handshake_timeout);
    client_.activate(handshake_timeout);
  } catch (...) {
    link_.shutdown();
    throw;
  }
}

LinkValvePort::~LinkValvePort() {
  if (client_.state() == drivers::BoardState::Active) (void)safe_stop();
  link_.shutdown();
}

bool LinkValvePort::safe_stop() {
  const auto result = client_.deactivate(1000ms);
  link_.drain_tx(200ms);  // the disarm frame leaves before the transport closes
  return result.acknowledged;
}

BenchValvePort::BenchValvePort(SafeBenchConfig bench, BenchCamera camera, timing::TimePoint now)
    : board_id_(bench.board.board_id),
      close_wait_(std::chrono::nanoseconds(std::llround(
          1e9 * (bench.board.timing.close_delay_s + bench.board.timing.min_on_time_s)))),
      bench_(std::move(bench), now),
      camera_(std::move(camera)),
      frame_period_(std::chrono::nanoseconds(std::llround(1e9 / camera_.rate_Hz))),
      next_frame_(now + frame_period_) {
  out_.reserve(16);
  deliver(protocol::Hello{.board_kind = protocol::BoardKind::Host}, now);
  deliver(protocol::Arm{.armed = true}, now);
}

void BenchValvePort::command(std::uint8_t open_mask, timing::TimePoint now) noexcept {
  last_command_seq_ = seq_;
  deliver(protocol::ValveCommand{.open_mask = open_mask}, now);
}

std::optional<drivers::Versioned<drivers::ValveReportSample>> BenchValvePort::latest(
    timing::TimePoint now) noexcept {
  out_.clear();
  bench_.tick(now, out_);
  absorb(now);
  if (generation_ == 0) return std::nullopt;
  return drivers::Versioned<drivers::ValveReportSample>{report_, generation_};
}

drivers::LinkStats BenchValvePort::link_stats() const noexcept {
  drivers::LinkStats s;
  s.frames_tx = bench_.board().stats().frames_rx;
  s.frames_rx = bench_.board().stats().frames_tx;
  return s;
}

bool BenchValvePort::safe_stop() {
  // Close, then look again once every valve has had its minimum on-time and closing delay.
  command(0, last_now_);
  command(0, last_now_ + close_wait_ + 10ms);
  return report_.ack_seq == last_command_seq_ && report_.applied_mask == 0;
}

void BenchValvePort::deliver(protocol::Message message, timing::TimePoint now) {
  out_.clear();
  bench_.tick(now, out_);
  bench_.on_frame(protocol::Frame{.board_id = board_id_, .seq = seq_++,
                                  .message = std::move(message)},
                  now, out_);
  absorb(now);
}

void BenchValvePort::absorb(timing::TimePoint now) {
  last_now_ = now;
  for (const auto& frame : out_) {
    if (const auto* r = std::get_if<protocol::ValveReport>(&frame.message)) {
      report_ = drivers::ValveReportSample{.ack_seq = r->ack_seq,
                                           .applied_mask = r->applied_mask,
                                           .status = r->status,
                                           .t_rx_ns = to_ns(now)};
      ++generation_;
    }
  }
}

void BenchValvePort::capture_until(timing::TimePoint now, SafePoseFeed& feed) {
  for (; next_frame_ <= now; next_frame_ += frame_period_) {
    bench_.advance_to(next_frame_);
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
