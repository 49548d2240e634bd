#include "daemon/emulator/mjpeg_server.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <vector>

#include <opencv2/imgcodecs.hpp>

namespace hilstation::daemon {

namespace {

constexpr int kPollMs = 100;  // how often a waiting thread looks at the stop flag

bool send_all(int socket, const void* data, std::size_t size) {
  const auto* bytes = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t n = ::send(socket, bytes, size, MSG_NOSIGNAL);
    if (n <= 0) return false;
    bytes += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

// Reads and discards the request head; any GET path gets the stream.
bool read_request(int client, const std::atomic<bool>& stop) {
  std::string head;
  char buffer[1024];
  while (head.find("\r\n\r\n") == std::string::npos && head.size() < 16384 && !stop) {
    pollfd p{client, POLLIN, 0};
    if (::poll(&p, 1, kPollMs) <= 0) continue;
    const ssize_t n = ::recv(client, buffer, sizeof buffer, 0);
    if (n <= 0) return false;
    head.append(buffer, static_cast<std::size_t>(n));
  }
  return head.rfind("GET ", 0) == 0;
}

}  // namespace

MjpegServer::MjpegServer(std::uint16_t port, double rate_Hz, FrameSource source, int jpeg_quality)
    : rate_Hz_(rate_Hz), source_(std::move(source)), jpeg_quality_(jpeg_quality) {
  if (!(rate_Hz_ > 0.0)) throw std::invalid_argument("the camera rate must be positive");
  listener_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  const int yes = 1;
  ::setsockopt(listener_, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(port);
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t length = sizeof address;
  if (listener_ < 0 || ::bind(listener_, reinterpret_cast<sockaddr*>(&address), length) != 0 ||
      ::listen(listener_, 1) != 0 ||
      ::getsockname(listener_, reinterpret_cast<sockaddr*>(&address), &length) != 0) {
    const std::string why = std::strerror(errno);
    if (listener_ >= 0) ::close(listener_);
    throw std::runtime_error("cannot listen on 127.0.0.1:" + std::to_string(port) + ": " + why);
  }
  port_ = ntohs(address.sin_port);
  thread_ = std::thread([this] { serve(); });
}

MjpegServer::~MjpegServer() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  ::close(listener_);
}

std::string MjpegServer::url() const {
  return "http://127.0.0.1:" + std::to_string(port_) + "/stream.mjpg";
}

void MjpegServer::serve() {
  while (!stop_) {
    pollfd p{listener_, POLLIN, 0};
    if (::poll(&p, 1, kPollMs) <= 0) continue;
    const int client = ::accept4(listener_, nullptr, nullptr, SOCK_CLOEXEC);
    if (client < 0) continue;
    if (read_request(client, stop_)) stream_to(client);
    ::close(client);
  }
}

void MjpegServer::stream_to(int client) {
  static constexpr char kHead[] =
      "HTTP/1.0 200 OK\r\nCache-Control: no-cache\r\n"
      "Content-Type: multipart/x-mixed-replace; boundary=frame\r\n\r\n";
  if (!send_all(client, kHead, sizeof kHead - 1)) return;
  const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(1.0 / rate_Hz_));
  const std::vector<int> parameters{cv::IMWRITE_JPEG_QUALITY, jpeg_quality_};
  cv::Mat frame;
  std::vector<std::uint8_t> jpeg;
  auto deadline = std::chrono::steady_clock::now();
  for (std::uint64_t index = 1; !stop_; ++index) {
    if (source_(index, frame)) {
      cv::imencode(".jpg", frame, jpeg, parameters);
      const std::string part = "--frame\r\nContent-Type: image/jpeg\r\nContent-Length: " +
                               std::to_string(jpeg.size()) + "\r\n\r\n";
      if (!send_all(client, part.data(), part.size()) ||
          !send_all(client, jpeg.data(), jpeg.size()) || !send_all(client, "\r\n", 2)) {
        return;  // the client went away
      }
      ++frames_sent_;
    }
    deadline += period;
    std::this_thread::sleep_until(deadline);
  }
}

}  // namespace hilstation::daemon
