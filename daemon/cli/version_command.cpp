#include <spdlog/version.h>

#include <Eigen/Core>
#include <boost/version.hpp>
#include <cstdio>

#include "daemon/cli/commands.hpp"
#include "protocol/messages.hpp"

#ifndef HILSTATION_VERSION
#define HILSTATION_VERSION "unknown"
#endif

namespace hilstation::daemon {

void add_version_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("version", "Print the daemon, protocol and library versions");
  cmd->callback([&exit_code] {
    std::printf("hilstation %s\n", HILSTATION_VERSION);
    std::printf("board protocol version %u\n", protocol::kProtocolVersion);
    std::printf("built with %s, Eigen %d.%d.%d, Boost %d.%d, spdlog %d.%d.%d\n", __VERSION__,
                EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION,
                BOOST_VERSION / 100000, BOOST_VERSION / 100 % 1000, SPDLOG_VER_MAJOR,
                SPDLOG_VER_MINOR, SPDLOG_VER_PATCH);
    exit_code = 0;
  });
}

}  // namespace hilstation::daemon
