#include <cstdio>
#include <exception>

#include "daemon/cli/commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"hilstation: ground-station daemon for spacecraft hardware-in-the-loop testbeds"};
  app.require_subcommand(1);
  int exit_code = 0;
  hilstation::daemon::add_run_command(app, exit_code);
  hilstation::daemon::add_simulate_command(app, exit_code);
  hilstation::daemon::add_version_command(app, exit_code);
  hilstation::daemon::add_frame_command(app, exit_code);
  hilstation::daemon::add_ports_command(app, exit_code);
  hilstation::daemon::add_doctor_command(app, exit_code);
  hilstation::daemon::add_emulate_command(app, exit_code);
  hilstation::daemon::add_track_command(app, exit_code);
  hilstation::daemon::add_calibrate_command(app, exit_code);
  hilstation::daemon::add_report_command(app, exit_code);
  hilstation::daemon::add_runs_command(app, exit_code);
  hilstation::daemon::add_compare_command(app, exit_code);
  hilstation::daemon::add_config_command(app, exit_code);
  hilstation::daemon::add_campaign_command(app, exit_code);
  hilstation::daemon::add_ctl_command(app, exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hilstation: %s\n", e.what());
    return 1;
  }
  return exit_code;
}
