#pragma once
// Helpers for the drivers tests: a quiet logger, a pty pair, an I/O thread, and waiting on
// conditions with generous deadlines (never sleeps as synchronisation).

#include <fcntl.h>
#include <poll.h>
#include <stdlib.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include <spdlog/logger.h>
#include <spdlog/sinks/null_sink.h>
#include <spdlog/sinks/ostream_sink.h>
#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>

namespace hilstation::drivers::test {

// Generous: a test never fails because the machine was busy, only because it hung.
inline constexpr std::chrono::seconds kDeadline{30};

inline std::shared_ptr<spdlog::logger> make_null_logger() {
  return std::make_shared<spdlog::logger>("drivers-test",
                                          std::make_shared<spdlog::sinks::null_sink_mt>());
}

// A logger whose output the test can read.
struct CapturingLogger {
  std::ostringstream stream;
  std::shared_ptr<spdlog::logger> logger = std::make_shared<spdlog::logger>(
      "drivers-test", std::make_shared<spdlog::sinks::ostream_sink_mt>(stream));
  std::string text() {
    logger->flush();
    return stream.str();
  }
};

inline std::vector<std::byte> bytes_of(std::string_view text) {
  std::vector<std::byte> out;
  for (const char c : text) out.push_back(static_cast<std::byte>(c));
  return out;
}

// A pseudo-terminal: the test holds the master fd, the code under test opens slave_path.
class PtyPair {
 public:
  PtyPair() {
    master_ = ::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
    if (master_ < 0 || ::grantpt(master_) != 0 || ::unlockpt(master_) != 0) {
      throw std::runtime_error("cannot create a pty");
    }
    char name[128];
    if (::ptsname_r(master_, name, sizeof(name)) != 0) throw std::runtime_error("ptsname_r");
    slave_path_ = name;
  }
  PtyPair(const PtyPair&) = delete;
  PtyPair& operator=(const PtyPair&) = delete;
  ~PtyPair() { close_master(); }

  [[nodiscard]] const std::string& slave_path() const { return slave_path_; }
  [[nodiscard]] int master() const { return master_; }
  void close_master() {
    if (master_ >= 0) ::close(master_);
    master_ = -1;
  }

  // Blocking write of everything (the reader must be draining the slave).
  void write_all(std::span<const std::byte> bytes) const {
    std::size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t n = ::write(master_, bytes.data() + done, bytes.size() - done);
      if (n < 0) {
        if (errno == EINTR) continue;
        throw std::runtime_error("write to pty master failed");
      }
      done += static_cast<std::size_t>(n);
    }
  }

  // Reads what the slave side wrote until `count` bytes arrived or the deadline passed.
  std::vector<std::byte> read_exactly(std::size_t count,
                                      std::chrono::milliseconds timeout = kDeadline) const {
    std::vector<std::byte> out;
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (out.size() < count) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) break;
      pollfd pfd{master_, POLLIN, 0};
      if (::poll(&pfd, 1, static_cast<int>(left.count())) <= 0) continue;
      std::byte buffer[4096];
      const ssize_t n = ::read(master_, buffer, std::min(sizeof(buffer), count - out.size()));
      if (n <= 0) break;
      out.insert(out.end(), buffer, buffer + n);
    }
    return out;
  }

 private:
  int master_ = -1;
  std::string slave_path_;
};

// Runs an io_context on its own thread for the lifetime of the object.
class IoThread {
 public:
  explicit IoThread(boost::asio::io_context& io)
      : io_(io), guard_(boost::asio::make_work_guard(io)), thread_([this] { io_.run(); }) {}
  IoThread(const IoThread&) = delete;
  IoThread& operator=(const IoThread&) = delete;
  ~IoThread() { stop(); }
  void stop() {
    guard_.reset();
    io_.stop();
    if (thread_.joinable()) thread_.join();
  }

 private:
  boost::asio::io_context& io_;
  boost::asio::executor_work_guard<boost::asio::io_context::executor_type> guard_;
  std::thread thread_;
};

// Values delivered from another thread, with waiting on a count.
template <class T>
class Collector {
 public:
  void push(T value) {
    {
      std::lock_guard lock(mutex_);
      values_.push_back(std::move(value));
    }
    cv_.notify_all();
  }
  // True when at least `count` values arrived before the deadline.
  bool wait_for_count(std::size_t count, std::chrono::milliseconds timeout = kDeadline) {
    std::unique_lock lock(mutex_);
    return cv_.wait_for(lock, timeout, [&] { return values_.size() >= count; });
  }
  bool wait_until(const std::function<bool(const std::vector<T>&)>& predicate,
                  std::chrono::milliseconds timeout = kDeadline) {
    std::unique_lock lock(mutex_);
    return cv_.wait_for(lock, timeout, [&] { return predicate(values_); });
  }
  std::vector<T> values() const {
    std::lock_guard lock(mutex_);
    return values_;
  }
  std::size_t size() const {
    std::lock_guard lock(mutex_);
    return values_.size();
  }

 private:
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<T> values_;
};

// Runs `io` on the calling thread until `done()` or the deadline. Returns done().
inline bool run_until(boost::asio::io_context& io, const std::function<bool()>& done,
                      std::chrono::milliseconds timeout = kDeadline) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    const auto now = std::chrono::steady_clock::now();
    if (now >= deadline) return false;
    if (io.run_one_for(deadline - now) == 0) {
      if (!io.stopped()) continue;
      io.restart();
      if (io.poll() == 0) return done();  // out of work: nothing can change any more
    }
  }
  return true;
}

}  // namespace hilstation::drivers::test
