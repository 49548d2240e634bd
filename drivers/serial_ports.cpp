#include "drivers/serial_ports.hpp"

#include <libserialport.h>

#include <algorithm>
#include <cstdio>
#include <stdexcept>

namespace hilstation::drivers {
namespace {

std::string text_or_empty(const char* text) { return text ? text : ""; }

std::string transport_name(sp_transport transport) {
  switch (transport) {
    case SP_TRANSPORT_USB:
      return "usb";
    case SP_TRANSPORT_BLUETOOTH:
      return "bluetooth";
    case SP_TRANSPORT_NATIVE:
      break;
  }
  return "native";
}

std::string hex4(std::uint16_t value) {
  char buffer[8];
  std::snprintf(buffer, sizeof(buffer), "%04x", static_cast<unsigned>(value));
  return buffer;
}

}  // namespace

std::vector<SerialPortInfo> list_serial_ports() {
  sp_port** list = nullptr;
  if (sp_list_ports(&list) != SP_OK) {
    char* message = sp_last_error_message();
    std::string text = "cannot list serial ports: ";
    text += message ? message : "unknown error";
    sp_free_error_message(message);
    throw std::runtime_error(text);
  }
  std::vector<SerialPortInfo> ports;
  for (sp_port** it = list; *it != nullptr; ++it) {
    sp_port* port = *it;
    SerialPortInfo info;
    info.name = text_or_empty(sp_get_port_name(port));
    info.description = text_or_empty(sp_get_port_description(port));
    const sp_transport transport = sp_get_port_transport(port);
    info.transport = transport_name(transport);
    if (transport == SP_TRANSPORT_USB) {
      int vid = -1;
      int pid = -1;
      if (sp_get_port_usb_vid_pid(port, &vid, &pid) == SP_OK && vid >= 0 && pid >= 0) {
        info.usb_vid = static_cast<std::uint16_t>(vid);
        info.usb_pid = static_cast<std::uint16_t>(pid);
      }
      info.usb_manufacturer = text_or_empty(sp_get_port_usb_manufacturer(port));
      info.usb_product = text_or_empty(sp_get_port_usb_product(port));
      info.usb_serial = text_or_empty(sp_get_port_usb_serial(port));
    }
    ports.push_back(std::move(info));
  }
  sp_free_port_list(list);
  std::sort(ports.begin(), ports.end(),
            [](const SerialPortInfo& a, const SerialPortInfo& b) { return a.name < b.name; });
  return ports;
}

std::string format_port_list(const std::vector<SerialPortInfo>& ports) {
  if (ports.empty()) {
    return "No serial ports found. (An emulator's pty is not listed: use link = "
           "\"pty:/dev/pts/N\".)\n";
  }
  std::size_t name_width = 0;
  for (const SerialPortInfo& port : ports) name_width = std::max(name_width, port.name.size());
  std::string out;
  for (const SerialPortInfo& port : ports) {
    std::string line = port.name;
    line.append(name_width - port.name.size() + 2, ' ');
    std::string transport = port.transport;
    transport.resize(std::max<std::size_t>(transport.size(), 9), ' ');
    line += transport + "  ";
    line += (port.usb_vid && port.usb_pid) ? hex4(*port.usb_vid) + ":" + hex4(*port.usb_pid)
                                           : std::string("-        ");
    line += "  ";
    line += port.description.empty() ? std::string("(no description)") : port.description;
    std::string extra;
    if (!port.usb_manufacturer.empty()) extra = port.usb_manufacturer;
    if (!port.usb_serial.empty()) extra += (extra.empty() ? "SN " : ", SN ") + port.usb_serial;
    if (!extra.empty()) line += " (" + extra + ")";
    out += line + "\n";
  }
  return out;
}

}  // namespace hilstation::drivers
