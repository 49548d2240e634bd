#pragma once
// The byte-stream seam between board clients and the physical link (F Prime
// ByteStreamDriverModel, callback formation). A transport moves bytes; it knows nothing of frames.
//
// Threading contract, the same for every implementation:
//   * open()/start()/close() and the destructor belong to the owning thread (the session). They
//     may be called while the io_context runs on another thread.
//   * send() may be called from any thread (normally the control thread). It never blocks: it
//     copies into a preallocated transmit buffer and schedules the write on the io_context.
//   * The receive and error handlers run on the I/O thread (whichever thread runs the
//     io_context). After close() returns, neither handler is running or will run again.
//   * Handlers are installed once, before start().

#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>

namespace hilstation::drivers {

// Result of Transport::send (F Prime SEND_OK / SEND_RETRY / SEND_ERROR).
enum class SendStatus : std::uint8_t {
  Ok,     // all bytes queued; they will be written in order
  Retry,  // transmit buffer full right now (link slower than traffic); nothing was queued
  Error,  // transport not open, failed, or the chunk can never fit; nothing was queued
};

[[nodiscard]] std::string_view send_status_text(SendStatus status) noexcept;

// Why a running transport stopped. Reported once, through the error handler, on the I/O thread.
enum class TransportErrorKind : std::uint8_t {
  DeviceGone,  // the device disappeared (USB unplugged, pty peer closed): EOF, EIO, ENXIO, ENODEV
  ReadError,   // any other read failure
  WriteError,  // any other write failure
};

struct TransportError {
  TransportErrorKind kind = TransportErrorKind::ReadError;
  std::error_code code;  // the OS error behind it
  std::string message;   // names the device and the cause, ready for the log and the operator
};

// Why open() failed. Resource acquisition at startup throws (style guide: errors at the edges).
enum class OpenErrorKind : std::uint8_t {
  NotFound,          // ENOENT, ENXIO, ENODEV: no such device
  PermissionDenied,  // EACCES, EPERM
  Busy,              // EBUSY, TIOCEXCL held, or flock held by another process
  UnsupportedBaud,   // the device (or this transport) cannot run at the requested rate
  NotATty,           // the path exists but is not a terminal device
  Unsupported,       // the link kind is not available through this call
  Other,             // anything else the OS reported
};

[[nodiscard]] std::string_view open_error_kind_text(OpenErrorKind kind) noexcept;

class TransportOpenError : public std::runtime_error {
 public:
  TransportOpenError(OpenErrorKind kind, std::string device, const std::string& message)
      : std::runtime_error(message), kind_(kind), device_(std::move(device)) {}
  [[nodiscard]] OpenErrorKind kind() const noexcept { return kind_; }
  [[nodiscard]] const std::string& device() const noexcept { return device_; }

 private:
  OpenErrorKind kind_;
  std::string device_;
};

// Builds the TransportOpenError for a failed system call on `device`, choosing the kind from
// errno and writing a message such as "/dev/ttyUSB0: cannot open serial port: no such device
// (No such file or directory)". `what` says which step failed ("cannot open serial port").
[[nodiscard]] TransportOpenError open_error_from_errno(const std::string& device,
                                                       std::string_view what, int errno_value);

// Byte counters every transport keeps (frame-level statistics live in LinkStats).
struct TransportCounters {
  std::uint64_t bytes_tx = 0;      // bytes the device accepted (written)
  std::uint64_t bytes_rx = 0;      // bytes read from the device
  std::uint64_t send_retries = 0;  // send() calls answered Retry (buffer full)
  std::uint64_t send_errors = 0;   // send() calls answered Error
  bool operator==(const TransportCounters&) const = default;
};

class Transport {
 public:
  using ReceiveHandler = std::function<void(std::span<const std::byte>)>;
  using ErrorHandler = std::function<void(const TransportError&)>;

  Transport() = default;
  virtual ~Transport() = default;
  Transport(const Transport&) = delete;
  Transport& operator=(const Transport&) = delete;
  Transport(Transport&&) = delete;
  Transport& operator=(Transport&&) = delete;

  // Install before start(). The span is valid only during the call.
  virtual void set_receive_handler(ReceiveHandler handler) = 0;
  virtual void set_error_handler(ErrorHandler handler) = 0;

  // Begins asynchronous reads (LinuxUartDriver's start()). Requires an open transport.
  virtual void start() = 0;

  // Queues bytes for transmission. Non-blocking, allocation-free, callable from any thread.
  virtual SendStatus send(std::span<const std::byte> bytes) noexcept = 0;

  // Stops I/O and releases the device. Bytes still queued are dropped: a client that must get a
  // safe frame out waits for tx_pending_bytes() == 0 first. Idempotent.
  virtual void close() = 0;

  [[nodiscard]] virtual bool is_open() const noexcept = 0;
  // Bytes accepted by send() but not yet written to the device.
  [[nodiscard]] virtual std::size_t tx_pending_bytes() const noexcept = 0;
  [[nodiscard]] virtual TransportCounters counters() const noexcept = 0;
  // Human-readable link name for logs, e.g. "serial:/dev/ttyUSB0" or "pty:/dev/pts/7".
  [[nodiscard]] virtual std::string_view name() const noexcept = 0;
};

}  // namespace hilstation::drivers
