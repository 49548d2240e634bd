#pragma once
// A camera on localhost: serves frames as multipart MJPEG over HTTP
// (Content-Type: multipart/x-mixed-replace), which cv::VideoCapture's FFmpeg backend opens as
// http://127.0.0.1:PORT/stream.mjpg, so vision::FrameCapture reads an emulated camera exactly
// as it reads a network camera. One client at a time, frames at a fixed rate to absolute
// deadlines.

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <thread>

#include <opencv2/core.hpp>

namespace hilstation::daemon {

class MjpegServer {
 public:
  // Fills `frame` with frame number `index` (from 1) of the stream and returns true, or returns
  // false to send nothing at this tick (a camera that stalls; the connection stays open).
  // Called on the server thread.
  using FrameSource = std::function<bool(std::uint64_t index, cv::Mat& frame)>;

  // Listens on 127.0.0.1:port (0: any free port); throws std::runtime_error if it cannot.
  MjpegServer(std::uint16_t port, double rate_Hz, FrameSource source, int jpeg_quality = 95);
  ~MjpegServer();
  MjpegServer(const MjpegServer&) = delete;
  MjpegServer& operator=(const MjpegServer&) = delete;

  [[nodiscard]] std::uint16_t port() const noexcept { return port_; }
  [[nodiscard]] std::string url() const;
  [[nodiscard]] std::uint64_t frames_sent() const noexcept { return frames_sent_; }

 private:
  void serve();
  void stream_to(int client);

  int listener_ = -1;
  std::uint16_t port_ = 0;
  double rate_Hz_;
  FrameSource source_;
  int jpeg_quality_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> frames_sent_{0};
  std::thread thread_;
};

}  // namespace hilstation::daemon
