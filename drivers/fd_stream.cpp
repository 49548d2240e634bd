#include "drivers/fd_stream.hpp"

#include <cerrno>
#include <cstring>
#include <new>
#include <utility>

#include <boost/asio/post.hpp>

namespace hilstation::drivers::detail {
namespace {

std::size_t round_up_pow2(std::size_t value) {
  std::size_t result = 1;
  while (result < value) result <<= 1;
  return result;
}

// Errors that mean the device itself is gone rather than one failed transfer.
bool is_device_gone(const boost::system::error_code& ec) {
  if (ec == boost::asio::error::eof) return true;
  if (ec.category() != boost::system::system_category()) return false;
  switch (ec.value()) {
    case EIO:
    case ENXIO:
    case ENODEV:
    case EPIPE:
    case EBADF:
      return true;
    default:
      return false;
  }
}

}  // namespace

void* HandlerSlot::allocate(std::size_t bytes) {
  bool expected = false;
  if (bytes <= sizeof(storage_) &&
      in_use_.compare_exchange_strong(expected, true, std::memory_order_acquire)) {
    return storage_;
  }
  return ::operator new(bytes);
}

void HandlerSlot::deallocate(void* pointer) noexcept {
  if (pointer == static_cast<void*>(storage_)) {
    in_use_.store(false, std::memory_order_release);
  } else {
    ::operator delete(pointer);
  }
}

// The handler send() posts to start the write pipeline; its memory comes from kick_slot_.
struct FdStream::WriteKick {
  std::shared_ptr<FdStream> self;
  using allocator_type = SlotAllocator<char>;
  allocator_type get_allocator() const noexcept { return allocator_type(&self->kick_slot_); }
  void operator()() const { self->do_write(); }
};

std::shared_ptr<FdStream> FdStream::create(boost::asio::io_context& io, spdlog::logger& logger,
                                           std::string name, int fd, std::size_t tx_capacity_bytes,
                                           std::function<void(int)> before_close) {
  return std::make_shared<FdStream>(Private{}, io, logger, std::move(name), fd, tx_capacity_bytes,
                                    std::move(before_close));
}

FdStream::FdStream(Private, boost::asio::io_context& io, spdlog::logger& logger, std::string name,
                   int fd, std::size_t tx_capacity_bytes, std::function<void(int)> before_close)
    : io_(io),
      logger_(logger),
      name_(std::move(name)),
      descriptor_(io, fd),
      before_close_(std::move(before_close)),
      tx_ring_(round_up_pow2(tx_capacity_bytes < 64 ? 64 : tx_capacity_bytes)),
      mask_(tx_ring_.size() - 1) {}

FdStream::~FdStream() {
  std::lock_guard lock(io_mutex_);
  close_locked();
}

void FdStream::start(Transport::ReceiveHandler on_receive, Transport::ErrorHandler on_error) {
  std::lock_guard lock(io_mutex_);
  if (closed_ || started_) return;
  started_ = true;
  on_receive_ = std::move(on_receive);
  on_error_ = std::move(on_error);
  start_read();
}

void FdStream::start_read() {
  descriptor_.async_read_some(
      boost::asio::buffer(rx_buffer_),
      [self = shared_from_this()](const boost::system::error_code& ec, std::size_t bytes) {
        self->on_read(ec, bytes);
      });
}

void FdStream::on_read(const boost::system::error_code& ec, std::size_t bytes) {
  std::lock_guard lock(io_mutex_);
  if (closed_) return;
  if (ec) {
    fail(is_device_gone(ec) ? TransportErrorKind::DeviceGone : TransportErrorKind::ReadError, ec,
         "read");
    return;
  }
  bytes_rx_.fetch_add(bytes, std::memory_order_relaxed);
  if (on_receive_ && bytes > 0) on_receive_(std::span<const std::byte>(rx_buffer_.data(), bytes));
  if (!closed_) start_read();  // the handler may have closed us
}

SendStatus FdStream::send(std::span<const std::byte> bytes) noexcept {
  if (bytes.empty())
    return open_.load(std::memory_order_acquire) ? SendStatus::Ok : SendStatus::Error;
  {
    std::lock_guard lock(producer_mutex_);
    if (!open_.load(std::memory_order_acquire) || bytes.size() > tx_ring_.size()) {
      send_errors_.fetch_add(1, std::memory_order_relaxed);
      return SendStatus::Error;
    }
    const std::uint64_t head = head_.load(std::memory_order_relaxed);
    const std::uint64_t tail = tail_.load(std::memory_order_acquire);
    const std::size_t free_bytes = tx_ring_.size() - static_cast<std::size_t>(head - tail);
    if (bytes.size() > free_bytes) {
      send_retries_.fetch_add(1, std::memory_order_relaxed);
      return SendStatus::Retry;
    }
    const std::size_t index = static_cast<std::size_t>(head) & mask_;
    const std::size_t first = std::min(bytes.size(), tx_ring_.size() - index);
    std::memcpy(tx_ring_.data() + index, bytes.data(), first);
    std::memcpy(tx_ring_.data(), bytes.data() + first, bytes.size() - first);
    head_.store(head + bytes.size(), std::memory_order_release);
  }
  if (!write_scheduled_.exchange(true, std::memory_order_acq_rel)) {
    try {
      boost::asio::post(io_, WriteKick{shared_from_this()});
    } catch (...) {  // allocation failure: leave the bytes queued for the next kick
      write_scheduled_.store(false, std::memory_order_release);
      send_errors_.fetch_add(1, std::memory_order_relaxed);
      return SendStatus::Error;
    }
  }
  return SendStatus::Ok;
}

void FdStream::do_write() {
  std::lock_guard lock(io_mutex_);
  if (closed_) return;
  while (true) {
    const std::uint64_t tail = tail_.load(std::memory_order_relaxed);
    const std::uint64_t head = head_.load(std::memory_order_acquire);
    if (head != tail) {
      const std::size_t index = static_cast<std::size_t>(tail) & mask_;
      const std::size_t length =
          std::min(static_cast<std::size_t>(head - tail), tx_ring_.size() - index);
      descriptor_.async_write_some(
          boost::asio::buffer(tx_ring_.data() + index, length),
          [self = shared_from_this()](const boost::system::error_code& ec, std::size_t bytes) {
            self->on_write(ec, bytes);
          });
      return;
    }
    // Nothing to write: stand down, then re-check for bytes a producer queued while it still
    // saw write_scheduled_ == true (and therefore did not post a kick).
    write_scheduled_.store(false, std::memory_order_release);
    if (head_.load(std::memory_order_acquire) == tail) return;
    if (write_scheduled_.exchange(true, std::memory_order_acq_rel)) return;  // a kick is coming
  }
}

void FdStream::on_write(const boost::system::error_code& ec, std::size_t bytes) {
  std::lock_guard lock(io_mutex_);
  if (closed_) return;
  if (ec && ec != boost::asio::error::would_block) {
    fail(is_device_gone(ec) ? TransportErrorKind::DeviceGone : TransportErrorKind::WriteError, ec,
         "write");
    return;
  }
  bytes_tx_.fetch_add(bytes, std::memory_order_relaxed);
  tail_.store(tail_.load(std::memory_order_relaxed) + bytes, std::memory_order_release);
  do_write();
}

void FdStream::fail(TransportErrorKind kind, const boost::system::error_code& ec,
                    std::string_view doing) {
  TransportError error;
  error.kind = kind;
  error.code = std::error_code(ec.value(), std::system_category());
  if (kind == TransportErrorKind::DeviceGone) {
    error.message = name_ + ": device disappeared while open (" + ec.message() + " on " +
                    std::string(doing) + "); link closed";
  } else {
    error.message =
        name_ + ": " + std::string(doing) + " failed (" + ec.message() + "); link closed";
  }
  logger_.error("{}", error.message);
  close_locked();  // stop reading: a hung-up tty stays readable forever (EOF), never spin on it
  if (on_error_) on_error_(error);
}

void FdStream::close() {
  std::lock_guard lock(io_mutex_);
  close_locked();
}

void FdStream::close_locked() {
  if (closed_) return;
  closed_ = true;
  {
    std::lock_guard lock(producer_mutex_);
    open_.store(false, std::memory_order_release);
  }
  if (descriptor_.is_open()) {
    if (before_close_) before_close_(descriptor_.native_handle());
    boost::system::error_code ignored;
    descriptor_.close(ignored);  // pending operations complete with operation_aborted
  }
}

std::size_t FdStream::tx_pending_bytes() const noexcept {
  return static_cast<std::size_t>(head_.load(std::memory_order_acquire) -
                                  tail_.load(std::memory_order_acquire));
}

TransportCounters FdStream::counters() const noexcept {
  return TransportCounters{.bytes_tx = bytes_tx_.load(std::memory_order_relaxed),
                           .bytes_rx = bytes_rx_.load(std::memory_order_relaxed),
                           .send_retries = send_retries_.load(std::memory_order_relaxed),
                           .send_errors = send_errors_.load(std::memory_order_relaxed)};
}

}  // namespace hilstation::drivers::detail
