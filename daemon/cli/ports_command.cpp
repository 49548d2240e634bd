#include <cstdio>
#include <exception>

#include "daemon/cli/commands.hpp"
#include "drivers/serial_ports.hpp"

namespace hilstation::daemon {

void add_ports_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("ports", "List serial ports (name, description, USB VID:PID)");
  cmd->callback([&exit_code] {
    const auto ports = drivers::list_serial_ports();
    std::fputs(drivers::format_port_list(ports).c_str(), stdout);
    exit_code = 0;
  });
}

}  // namespace hilstation::daemon
