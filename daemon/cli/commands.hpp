#pragma once
// Subcommands of the `hilstation` executable. Each add_* registers one subcommand on the app;
// its callback stores the process exit code in `exit_code`.

#include <CLI/CLI.hpp>

#include <filesystem>

namespace hilstation::daemon {

void add_version_command(CLI::App& app, int& exit_code);
void add_frame_command(CLI::App& app, int& exit_code);
void add_ports_command(CLI::App& app, int& exit_code);
void add_doctor_command(CLI::App& app, int& exit_code);
void add_run_command(CLI::App& app, int& exit_code);
void add_simulate_command(CLI::App& app, int& exit_code);
void add_emulate_command(CLI::App& app, int& exit_code);
void add_emulate_safe_command(CLI::App& emulate, int& exit_code);  // under "emulate"
void add_track_command(CLI::App& app, int& exit_code);
void add_calibrate_command(CLI::App& app, int& exit_code);
void add_report_command(CLI::App& app, int& exit_code);
void add_runs_command(CLI::App& app, int& exit_code);
void add_compare_command(CLI::App& app, int& exit_code);
void add_config_command(CLI::App& app, int& exit_code);
void add_campaign_command(CLI::App& app, int& exit_code);
void add_ctl_command(CLI::App& app, int& exit_code);

// `hilstation simulate CONFIG --out DIR --quiet` as a call: its exit code; throws as the command
// does (a campaign runs its cases through it, daemon/campaign/case_runner.hpp).
int simulate_session_file(const std::filesystem::path& config, const std::filesystem::path& out_dir);

}  // namespace hilstation::daemon
