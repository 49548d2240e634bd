#include "drivers/serial_transport.hpp"

#include <fcntl.h>
#include <libserialport.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <memory>
#include <string>

namespace hilstation::drivers {
namespace {

struct PortDeleter {
  void operator()(sp_port* port) const noexcept {
    // sp_close fails harmlessly (SP_ERR_ARG) on a port that is not open.
    (void)sp_close(port);
    sp_free_port(port);
  }
};
struct ConfigDeleter {
  void operator()(sp_port_config* config) const noexcept { sp_free_config(config); }
};
using PortPtr = std::unique_ptr<sp_port, PortDeleter>;
using ConfigPtr = std::unique_ptr<sp_port_config, ConfigDeleter>;

std::string last_sp_message() {
  char* message = sp_last_error_message();
  std::string text = message ? message : "unknown error";
  sp_free_error_message(message);
  return text;
}

sp_flowcontrol to_sp(FlowControl flow) {
  switch (flow) {
    case FlowControl::RtsCts:
      return SP_FLOWCONTROL_RTSCTS;
    case FlowControl::XonXoff:
      return SP_FLOWCONTROL_XONXOFF;
    case FlowControl::None:
      break;
  }
  return SP_FLOWCONTROL_NONE;
}

TransportOpenError unsupported_baud(const std::string& device, std::uint32_t baud,
                                    std::string_view why) {
  return TransportOpenError(
      OpenErrorKind::UnsupportedBaud, device,
      device + ": unsupported baud rate " + std::to_string(baud) + " (" + std::string(why) + ")");
}

}  // namespace

SerialTransport::SerialTransport(boost::asio::io_context& io, spdlog::logger& logger,
                                 TransportOptions options)
    : FdTransport(io, logger, options) {}

void SerialTransport::open(const SerialLink& link) {
  const std::string& device = link.device;
  // libserialport's lookup only says "Device not found"; stat first for the precise errno.
  struct stat info {};
  if (::stat(device.c_str(), &info) != 0) {
    throw open_error_from_errno(device, "cannot open serial port", errno);
  }
  if (!S_ISCHR(info.st_mode)) {
    throw TransportOpenError(OpenErrorKind::NotATty, device,
                             device + ": cannot open serial port: not a character device");
  }

  sp_port* raw_port = nullptr;
  if (sp_get_port_by_name(device.c_str(), &raw_port) != SP_OK) {
    throw TransportOpenError(
        OpenErrorKind::NotATty, device,
        device + ": cannot open serial port: libserialport does not know it as a serial port (" +
            last_sp_message() + "); for a pty or another tty use pty:" + device);
  }
  PortPtr port(raw_port);

  if (const sp_return result = sp_open(port.get(), SP_MODE_READ_WRITE); result != SP_OK) {
    if (result == SP_ERR_FAIL) {
      const int error = sp_last_error_code();
      if (error == ENOTTY || error == EINVAL) {
        throw TransportOpenError(
            OpenErrorKind::NotATty, device,
            device + ": cannot open serial port: the device refuses serial-port control (" +
                last_sp_message() + "); for a pty or another terminal use pty:" + device);
      }
      throw open_error_from_errno(device, "cannot open serial port", error);
    }
    throw TransportOpenError(OpenErrorKind::Other, device,
                             device + ": cannot open serial port: " + last_sp_message());
  }

  int fd = -1;
  if (sp_get_port_handle(port.get(), &fd) != SP_OK || fd < 0) {
    throw TransportOpenError(OpenErrorKind::Other, device,
                             device + ": cannot get the port's file descriptor");
  }
  detail::acquire_exclusive(fd, device);

  sp_port_config* raw_config = nullptr;
  if (sp_new_config(&raw_config) != SP_OK) {
    throw TransportOpenError(OpenErrorKind::Other, device, device + ": out of memory");
  }
  ConfigPtr config(raw_config);
  const int baud = static_cast<int>(link.baud_rate_Bd);
  sp_set_config_baudrate(config.get(), baud);
  sp_set_config_bits(config.get(), 8);
  sp_set_config_parity(config.get(), SP_PARITY_NONE);
  sp_set_config_stopbits(config.get(), 1);
  sp_set_config_flowcontrol(config.get(), to_sp(link.flow_control));
  if (const sp_return result = sp_set_config(port.get(), config.get()); result != SP_OK) {
    detail::release_exclusive(fd);
    if (result == SP_ERR_SUPP) throw unsupported_baud(device, link.baud_rate_Bd, last_sp_message());
    if (result == SP_ERR_FAIL && sp_last_error_code() == EINVAL) {
      throw unsupported_baud(device, link.baud_rate_Bd, "refused by the driver");
    }
    throw TransportOpenError(OpenErrorKind::Other, device,
                             device + ": cannot configure serial port: " + last_sp_message());
  }
  int actual_baud = -1;
  if (sp_get_config(port.get(), config.get()) == SP_OK &&
      sp_get_config_baudrate(config.get(), &actual_baud) == SP_OK && actual_baud != baud) {
    detail::release_exclusive(fd);
    throw unsupported_baud(device, link.baud_rate_Bd,
                           "the driver set " + std::to_string(actual_baud) + " instead");
  }
  (void)sp_flush(port.get(), SP_BUF_BOTH);  // stale bytes from before we opened

  // Keep our own descriptor (same open file description, so the lock and the settings stay)
  // and let libserialport release its handle and structure now.
  const int owned = ::fcntl(fd, F_DUPFD_CLOEXEC, 0);
  if (owned < 0) {
    detail::release_exclusive(fd);
    throw open_error_from_errno(device, "cannot duplicate the port handle", errno);
  }
  port.reset();
  adopt(owned, "serial:" + device, &detail::release_exclusive);
  logger_.info("serial:{}: open at {} Bd, 8N1, flow control {}", device, link.baud_rate_Bd,
               flow_control_name(link.flow_control));
}

}  // namespace hilstation::drivers
