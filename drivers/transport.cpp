#include "drivers/transport.hpp"

#include <cerrno>
#include <cstring>

namespace hilstation::drivers {

std::string_view send_status_text(SendStatus status) noexcept {
  switch (status) {
    case SendStatus::Ok:
      return "ok";
    case SendStatus::Retry:
      return "retry (transmit buffer full)";
    case SendStatus::Error:
      return "error";
  }
  return "unknown";
}

std::string_view open_error_kind_text(OpenErrorKind kind) noexcept {
  switch (kind) {
    case OpenErrorKind::NotFound:
      return "no such device";
    case OpenErrorKind::PermissionDenied:
      return "permission denied";
    case OpenErrorKind::Busy:
      return "port busy";
    case OpenErrorKind::UnsupportedBaud:
      return "unsupported baud rate";
    case OpenErrorKind::NotATty:
      return "not a terminal device";
    case OpenErrorKind::Unsupported:
      return "unsupported link";
    case OpenErrorKind::Other:
      return "error";
  }
  return "error";
}

TransportOpenError open_error_from_errno(const std::string& device, std::string_view what,
                                         int errno_value) {
  OpenErrorKind kind = OpenErrorKind::Other;
  std::string hint;
  switch (errno_value) {
    case ENOENT:
    case ENXIO:
    case ENODEV:
      kind = OpenErrorKind::NotFound;
      hint = "; check the cable and the device name (`hilstation ports` lists serial ports)";
      break;
    case EACCES:
    case EPERM:
      kind = OpenErrorKind::PermissionDenied;
      hint = "; add the user to the group owning the device (usually `dialout`)";
      break;
    case EBUSY:
    case EWOULDBLOCK:
      kind = OpenErrorKind::Busy;
      hint = "; another program (or another hilstation) has it open";
      break;
    case ENOTTY:
      kind = OpenErrorKind::NotATty;
      break;
    default:
      break;
  }
  std::string message = device;
  message += ": ";
  message += what;
  message += ": ";
  message += open_error_kind_text(kind);
  message += " (";
  message += std::strerror(errno_value);
  message += ")";
  message += hint;
  return TransportOpenError(kind, device, message);
}

}  // namespace hilstation::drivers
