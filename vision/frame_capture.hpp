#pragma once
// The camera thread of the SAFE loop (design.md §3: capture keeps only the newest frame): grabs
// continuously from anything cv::VideoCapture opens (a device index such as "0", a video file, a
// URL) and hands the newest frame, stamped with its capture time, to whoever asks. Frames
// nobody took before the next one arrived are counted as dropped.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

namespace hilstation::vision {

enum class CaptureState {
  running,  // frames arriving
  stalled,  // running, but no frame for longer than the stall limit
  ended,    // a file source reached its end
  error,    // a live source stopped delivering
};

struct CapturedFrame {
  cv::Mat image;
  std::chrono::steady_clock::time_point captured_at;
  std::uint64_t index = 0;  // 1 for the first frame of the source
};

struct CaptureStats {
  CaptureState state = CaptureState::running;
  std::string reason;             // why it stalled, ended or failed; empty while running
  std::uint64_t frames = 0;       // captured so far
  std::uint64_t dropped = 0;      // overwritten before anyone took them
};

// A source of 1 to 3 digits is a V4L2 device index: "0" opens /dev/video0.
[[nodiscard]] bool is_device_index(const std::string& source);

// Opens a device index ("0") through V4L2, anything else (file, URL) through FFmpeg, then
// OpenCV's own MJPEG reader. Never through every backend: the gphoto2 probe scans USB and leaks.
bool open_video_source(cv::VideoCapture& capture, const std::string& source);

class FrameCapture {
 public:
  // Opens the source and starts the thread; throws std::runtime_error when it will not open.
  explicit FrameCapture(const std::string& source,
                        std::chrono::milliseconds stall_after = std::chrono::milliseconds(1000));
  ~FrameCapture();
  FrameCapture(const FrameCapture&) = delete;
  FrameCapture& operator=(const FrameCapture&) = delete;

  // Swaps the newest frame into `out` if one arrived since the last call; otherwise leaves `out`
  // alone and returns false. Holds the lock only for a cv::Mat header swap.
  bool latest(CapturedFrame& out);
  [[nodiscard]] CaptureStats stats() const;
  // stats().state without the lock, for a thread that polls it every cycle.
  [[nodiscard]] CaptureState state() const noexcept;

 private:
  void run();
  [[nodiscard]] std::chrono::nanoseconds quiet_for() const noexcept;  // since the last frame

  std::string source_;
  bool is_file_ = false;
  std::chrono::milliseconds stall_after_;
  cv::VideoCapture capture_;
  mutable std::mutex mutex_;
  CapturedFrame newest_;        // guarded by mutex_
  bool newest_taken_ = true;    // guarded by mutex_
  CaptureStats stats_;          // guarded by mutex_; its state is final_state_ and the stall
  std::atomic<CaptureState> final_state_{CaptureState::running};  // ended or error once set
  std::atomic<std::int64_t> last_frame_ns_{0};  // steady_clock; the opening time at first
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace hilstation::vision
