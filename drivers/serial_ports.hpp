#pragma once
// Serial port enumeration through libserialport (for `hilstation ports`). ptys are never listed:
// libserialport only knows ports with a /sys/class/tty device (design.md §6).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace hilstation::drivers {

struct SerialPortInfo {
  std::string name{};         // device path, e.g. /dev/ttyUSB0
  std::string description{};  // libserialport's description, e.g. "CP2102 USB to UART Bridge"
  std::string transport{};    // "native", "usb" or "bluetooth"
  std::optional<std::uint16_t> usb_vid{};  // USB vendor id, when the port is a USB device
  std::optional<std::uint16_t> usb_pid{};  // USB product id
  std::string usb_manufacturer{};          // empty when unknown
  std::string usb_product{};
  std::string usb_serial{};
  bool operator==(const SerialPortInfo&) const = default;
};

// Every serial port the system reports, sorted by name. Throws std::runtime_error when
// enumeration itself fails (not when there are no ports: that is an empty vector).
[[nodiscard]] std::vector<SerialPortInfo> list_serial_ports();

// Text for the console, one port per line:
//   /dev/ttyUSB0  usb  10c4:ea60  CP2102 USB to UART Bridge Controller (Silicon Labs, SN 0001)
// or "No serial ports found." (plus a hint about pty: links) when `ports` is empty.
// Ends with a newline.
[[nodiscard]] std::string format_port_list(const std::vector<SerialPortInfo>& ports);

}  // namespace hilstation::drivers
