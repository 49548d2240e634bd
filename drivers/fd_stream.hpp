#pragma once
// Internal: the Boost.Asio engine shared by SerialTransport and TtyTransport. It owns one tty
// file descriptor and drives it with a posix::stream_descriptor: one read always pending into a
// fixed buffer, writes drained from a preallocated ring that send() fills from any thread.
//
// Lifetime: the owning transport holds it through a shared_ptr and every pending Asio handler
// holds another, so a transport can be closed and destroyed while the io_context still runs.
// All descriptor operations and all user callbacks run under one (recursive) mutex: close()
// from the owner thread waits for a callback in progress, and no callback runs after close().

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <vector>

#include <spdlog/logger.h>
#include <boost/asio/io_context.hpp>
#include <boost/asio/posix/stream_descriptor.hpp>

#include "drivers/transport.hpp"

namespace hilstation::drivers::detail {

// One preallocated block for the single in-flight "start writing" handler that send() posts,
// so the control thread never reaches the heap. Falls back to operator new if ever contended.
class HandlerSlot {
 public:
  void* allocate(std::size_t bytes);
  void deallocate(void* pointer) noexcept;

 private:
  alignas(std::max_align_t) unsigned char storage_[256];
  std::atomic<bool> in_use_{false};
};

template <class T>
class SlotAllocator {
 public:
  using value_type = T;
  explicit SlotAllocator(HandlerSlot* slot) noexcept : slot_(slot) {}
  template <class U>
  SlotAllocator(const SlotAllocator<U>& other) noexcept : slot_(other.slot_) {}  // NOLINT
  T* allocate(std::size_t n) { return static_cast<T*>(slot_->allocate(n * sizeof(T))); }
  void deallocate(T* pointer, std::size_t) noexcept { slot_->deallocate(pointer); }
  template <class U>
  bool operator==(const SlotAllocator<U>& other) const noexcept {
    return slot_ == other.slot_;
  }
  template <class U>
  bool operator!=(const SlotAllocator<U>& other) const noexcept {
    return slot_ != other.slot_;
  }

 private:
  template <class U>
  friend class SlotAllocator;
  HandlerSlot* slot_;
};

class FdStream : public std::enable_shared_from_this<FdStream> {
 public:
  // Takes ownership of `fd`. `before_close` runs on the fd just before it is closed (release
  // exclusive access). tx_capacity_bytes is rounded up to a power of two.
  static std::shared_ptr<FdStream> create(boost::asio::io_context& io, spdlog::logger& logger,
                                          std::string name, int fd, std::size_t tx_capacity_bytes,
                                          std::function<void(int)> before_close);

  FdStream(const FdStream&) = delete;
  FdStream& operator=(const FdStream&) = delete;
  ~FdStream();

  void start(Transport::ReceiveHandler on_receive, Transport::ErrorHandler on_error);
  SendStatus send(std::span<const std::byte> bytes) noexcept;
  void close();

  [[nodiscard]] bool is_open() const noexcept { return open_.load(std::memory_order_acquire); }
  [[nodiscard]] std::size_t tx_pending_bytes() const noexcept;
  [[nodiscard]] TransportCounters counters() const noexcept;

 private:
  struct Private {};

 public:
  FdStream(Private, boost::asio::io_context& io, spdlog::logger& logger, std::string name, int fd,
           std::size_t tx_capacity_bytes, std::function<void(int)> before_close);

 private:
  struct WriteKick;

  void start_read();
  void on_read(const boost::system::error_code& ec, std::size_t bytes);
  void do_write();
  void on_write(const boost::system::error_code& ec, std::size_t bytes);
  void fail(TransportErrorKind kind, const boost::system::error_code& ec, std::string_view doing);
  void close_locked();

  boost::asio::io_context& io_;
  spdlog::logger& logger_;
  std::string name_;
  boost::asio::posix::stream_descriptor descriptor_;
  std::function<void(int)> before_close_;

  std::recursive_mutex io_mutex_;  // guards descriptor_, closed_, handlers, the write cursor
  bool closed_ = false;
  bool started_ = false;
  Transport::ReceiveHandler on_receive_;
  Transport::ErrorHandler on_error_;
  std::array<std::byte, 4096> rx_buffer_{};

  // Transmit ring: producers (any thread, serialised by producer_mutex_) advance head_, the
  // I/O thread advances tail_. Both count bytes monotonically; index = counter & mask_.
  std::vector<std::byte> tx_ring_;
  std::size_t mask_ = 0;
  std::mutex producer_mutex_;
  std::atomic<std::uint64_t> head_{0};
  std::atomic<std::uint64_t> tail_{0};
  std::atomic<bool> write_scheduled_{false};  // a kick is posted or a write is in flight
  HandlerSlot kick_slot_;

  std::atomic<bool> open_{true};
  std::atomic<std::uint64_t> bytes_tx_{0};
  std::atomic<std::uint64_t> bytes_rx_{0};
  std::atomic<std::uint64_t> send_retries_{0};
  std::atomic<std::uint64_t> send_errors_{0};
};

}  // namespace hilstation::drivers::detail
