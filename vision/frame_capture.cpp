#include "vision/frame_capture.hpp"

#include <algorithm>
#include <filesystem>
#include <stdexcept>

namespace hilstation::vision {

namespace {

std::int64_t steady_ns(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count();
}

}  // namespace

bool is_device_index(const std::string& source) {
  return !source.empty() && source.size() <= 3 &&
         std::all_of(source.begin(), source.end(), [](char c) { return c >= '0' && c <= '9'; });
}

bool open_video_source(cv::VideoCapture& capture, const std::string& source) {
  if (is_device_index(source)) return capture.open(std::stoi(source), cv::CAP_V4L2);
  return capture.open(source, cv::CAP_FFMPEG) || capture.open(source, cv::CAP_OPENCV_MJPEG);
}

FrameCapture::FrameCapture(const std::string& source, std::chrono::milliseconds stall_after)
    : source_(source), stall_after_(stall_after) {
  is_file_ = std::filesystem::is_regular_file(source);
  if (!open_video_source(capture_, source)) {
    throw std::runtime_error("cannot open camera source \"" + source + "\"" +
                             (is_file_ ? ": OpenCV has no decoder for this file"
                                       : ": no such device, file or stream"));
  }
  last_frame_ns_ = steady_ns(std::chrono::steady_clock::now());
  thread_ = std::thread([this] { run(); });
}

FrameCapture::~FrameCapture() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

void FrameCapture::run() {
  CapturedFrame back;
  while (!stop_) {
    // Never decode into a buffer that a consumer may still be looking at.
    if (!back.image.empty() && back.image.u != nullptr && back.image.u->refcount > 1) {
      back.image.release();
    }
    if (!capture_.read(back.image) || back.image.empty()) {
      const std::lock_guard lock(mutex_);
      final_state_ = is_file_ ? CaptureState::ended : CaptureState::error;
      stats_.reason = is_file_ ? "end of " + source_ + " after " + std::to_string(stats_.frames) +
                                     " frame(s)"
                               : "the camera stopped delivering frames after " +
                                     std::to_string(stats_.frames) + " frame(s)";
      return;
    }
    back.captured_at = std::chrono::steady_clock::now();
    const std::lock_guard lock(mutex_);
    back.index = ++stats_.frames;
    last_frame_ns_ = steady_ns(back.captured_at);
    if (!newest_taken_) ++stats_.dropped;
    std::swap(back, newest_);
    newest_taken_ = false;
  }
}

bool FrameCapture::latest(CapturedFrame& out) {
  const std::lock_guard lock(mutex_);
  if (newest_taken_) return false;
  std::swap(out, newest_);
  newest_taken_ = true;
  return true;
}

std::chrono::nanoseconds FrameCapture::quiet_for() const noexcept {
  return std::chrono::nanoseconds(steady_ns(std::chrono::steady_clock::now()) -
                                  last_frame_ns_.load());
}

CaptureState FrameCapture::state() const noexcept {
  const CaptureState final_state = final_state_.load();
  if (final_state != CaptureState::running) return final_state;
  return quiet_for() > stall_after_ ? CaptureState::stalled : CaptureState::running;
}

CaptureStats FrameCapture::stats() const {
  const std::lock_guard lock(mutex_);
  CaptureStats now = stats_;
  now.state = state();
  if (now.state == CaptureState::stalled) {
    now.reason = "no frame for " +
                 std::to_string(std::chrono::duration_cast<std::chrono::milliseconds>(quiet_for()).count()) +
                 " ms";
  }
  return now;
}

}  // namespace hilstation::vision
