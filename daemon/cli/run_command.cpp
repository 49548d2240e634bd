// `hilstation run CONFIG` (HIL session) and `hilstation simulate CONFIG` (the same session
// offline, board emulated in process, manual clock).

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>

#include "daemon/cli/commands.hpp"
#include "daemon/cli/installed_files.hpp"
#include "daemon/config/rwa_config.hpp"
#include "daemon/config/toml_checker.hpp"
#include "daemon/console/console_server.hpp"
#include "daemon/console/udp_feed.hpp"
#include "daemon/session/formation/formation_session.hpp"
#include "daemon/session/rwa/rwa_numerical.hpp"
#include "daemon/session/rwa/rwa_session.hpp"
#include "daemon/session/safe/safe_session.hpp"

namespace hilstation::daemon {

namespace {

struct RunOptions {
  std::string config_path;
  std::string profile;
  std::string law;
  double duration_s = 0.0;
  std::string out_dir;
  std::vector<std::string> faults;
  std::vector<std::string> board_faults;
  std::string scenario;
  std::vector<double> start_m;
  std::vector<double> target_m;
  bool emulate = false;
  std::string firmware;  // --firmware: emulator.firmware
  bool quiet = false;
  // The live console (`run` only; docs/console.md).
  std::string listen = "127.0.0.1:8080";
  bool no_listen = false;
  std::string token_file;
  std::string web_root;
  std::string udp;
};

// --listen, --token-file and --web-root as the server takes them; throws naming what is wrong.
ConsoleOptions console_options(const RunOptions& o, double rate_Hz) {
  ConsoleOptions c;
  const auto colon = o.listen.rfind(':');
  int port = -1;
  if (colon != std::string::npos) {
    try {
      std::size_t used = 0;
      port = std::stoi(o.listen.substr(colon + 1), &used);
      if (used != o.listen.size() - colon - 1) port = -1;
    } catch (const std::exception&) {
      port = -1;
    }
  }
  if (colon == std::string::npos || port < 0 || port > 65535) {
    throw std::invalid_argument("--listen \"" + o.listen + "\": expected ADDR:PORT, e.g. 127.0.0.1:8080 (port 0: any free port)");
  }
  c.address = o.listen.substr(0, colon);
  if (c.address.size() > 2 && c.address.front() == '[' && c.address.back() == ']') {
    c.address = c.address.substr(1, c.address.size() - 2);
  }
  c.port = static_cast<std::uint16_t>(port);
  if (!o.token_file.empty()) {
    std::ifstream in(o.token_file);
    std::string token;
    if (!in || !std::getline(in, token) || token.empty()) {
      throw std::invalid_argument("--token-file " + o.token_file + ": cannot read a token from its first line");
    }
    c.token = token;
  }
  if (!c.token && !is_loopback_address(c.address)) {
    throw std::invalid_argument("--listen " + o.listen + " is not a loopback address: a console "
                                "reachable from other machines needs --token-file FILE");
  }
  if (!o.web_root.empty()) {
    c.web_root = o.web_root;
  } else if (const auto page = console_page_dir()) {
    c.web_root = *page;
  }
  c.rate_Hz = rate_Hz;
  return c;
}

// Runs a HIL session with its console and PlotJuggler feed: a console that cannot start is said
// plainly and the session runs without it.
template <class Session>
int run_live(Session& session, const RunOptions& o, double console_rate_Hz) {
  std::unique_ptr<ConsoleServer> console;
  std::unique_ptr<UdpFeed> udp;
  std::vector<std::unique_ptr<LiveAttachment>> attached;  // after the sinks: detached first
  if (!o.no_listen) {
    console = std::make_unique<ConsoleServer>(session, console_options(o, console_rate_Hz));
    if (const auto problem = console->start()) {
      std::fprintf(stderr, "console: not started (%s); the session runs without it\n", problem->c_str());
      console.reset();
    } else {
      attached.push_back(std::make_unique<LiveAttachment>(session, *console));
      std::fprintf(stderr, "console: %s\n", console->url().c_str());
    }
  }
  if (!o.udp.empty()) {
    udp = std::make_unique<UdpFeed>(o.udp, session.points());
    attached.push_back(std::make_unique<LiveAttachment>(session, *udp));
    std::fprintf(stderr, "plotjuggler: one JSON object per cycle to udp://%s\n", o.udp.c_str());
  }
  return session.run();
}

// session.plant = "numerical": the thesis §4.4 study, offline only, no board.
int run_numerical(const RwaRunRequest& session, SessionMode mode) {
  const std::string file = session.config.source.string();
  if (mode != SessionMode::Simulate) {
    throw std::invalid_argument(file + " is a numerical study (session.plant = \"numerical\"): "
                                "run it with `hilstation simulate`, not `run`");
  }
  if (!session.board_faults.empty()) {
    throw std::invalid_argument(file + ": the numerical plant has no wheel board; use --fault "
                                "instead of --board-fault or [faults] board");
  }
  NumericalRunRequest request;
  request.config = session.config;
  request.faults = session.host_faults;
  request.scenario = session.scenario;
  return run_numerical_session(request);
}

std::vector<std::string> joined(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// session.kind = "safe": the SAFE air-bed acquisition (daemon/session/safe/safe_session.hpp).
int run_safe(const RunOptions& o, SessionMode mode) {
  if (!o.law.empty() || !o.scenario.empty()) {
    throw std::invalid_argument(o.config_path + " is a SAFE session: --law and --scenario are for "
                                "RWA sessions (the configuration is session.configuration)");
  }
  if (!o.firmware.empty()) {
    throw std::invalid_argument(o.config_path +
                                " is a SAFE session: --firmware runs the wheel "
                                "board's firmware, for RWA sessions");
  }
  SafeRunRequest request;
  request.config = load_safe_config(o.config_path);
  SafeConfig& c = request.config;
  if (!o.profile.empty()) {
    c.profile = o.profile == "thesis" ? controllers::GainProfile::thesis : controllers::GainProfile::lab;
  }
  if (o.duration_s > 0) c.duration_s = std::max(o.duration_s, c.tail_window_s);
  if (!o.out_dir.empty()) c.out_dir = o.out_dir;
  if (!o.start_m.empty()) c.start_m = {o.start_m[0], o.start_m[1]};
  if (!o.target_m.empty()) c.target_m = {o.target_m[0], o.target_m[1]};
  request.mode = mode;
  request.start_emulator = o.emulate;
  request.hilstation_binary = self_binary();
  request.host_faults = parse_fault_specs(joined(c.host_faults, o.faults));
  request.board_faults = joined(c.board_faults, o.board_faults);
  (void)parse_fault_specs(request.board_faults);  // refuse a typo before anything starts
  request.progress = !o.quiet;
  if (mode == SessionMode::Simulate) return run_safe_session(request);
  SafeSession session(request);
  return run_live(session, o, c.console_rate_Hz);
}

// session.kind = "formation": the thesis §2.3 / §3.2 studies, offline only.
int run_formation_study(const RunOptions& o, SessionMode mode) {
  if (mode != SessionMode::Simulate) {
    throw std::invalid_argument(o.config_path + " is an offline formation study (session.kind = "
                                "\"formation\"): run it with `hilstation simulate`, not `run`");
  }
  FormationConfig c = load_formation_config(o.config_path);
  if (!o.profile.empty()) {
    c.profile = o.profile == "thesis" ? controllers::GainProfile::thesis
                                      : controllers::GainProfile::lab;
  }
  if (o.duration_s > 0) {  // a shorter run keeps a steady-state window: its second half at most
    c.scenario.duration_orbits = o.duration_s / c.scenario.orbit.period_s();
    c.scenario.steady_state_from_orbits =
        std::min(c.scenario.steady_state_from_orbits, 0.5 * c.scenario.duration_orbits);
  }
  if (!o.out_dir.empty()) c.out_dir = o.out_dir;
  const auto extra = parse_fault_specs(o.faults);
  c.faults.insert(c.faults.end(), extra.begin(), extra.end());
  return run_formation_session(c, !o.quiet);
}

int run(const RunOptions& o, SessionMode mode) {
  const std::string kind = session_kind(o.config_path);
  if (kind == "formation") return run_formation_study(o, mode);
  if (kind == "safe") return run_safe(o, mode);
  RwaRunRequest request;
  request.config = load_rwa_config(o.config_path);
  RwaConfig& c = request.config;
  if (!o.profile.empty()) {
    c.profile = o.profile == "thesis" ? controllers::GainProfile::thesis
                                      : controllers::GainProfile::lab;
  }
  if (!o.law.empty()) c.law = o.law == "pd" ? AttitudeLaw::Pd : AttitudeLaw::SlidingMode;
  if (o.duration_s > 0) c.duration_s = o.duration_s;
  if (!o.out_dir.empty()) c.out_dir = o.out_dir;
  if (!o.firmware.empty()) {
    if (!o.emulate && c.link != "emulate") {
      throw std::invalid_argument("--firmware " + o.firmware +
                                  ": the firmware runs as the "
                                  "emulator's board; add --emulate (or link.device = \"emulate\")");
    }
    std::error_code ec;
    if (!std::filesystem::is_regular_file(o.firmware, ec)) {
      throw std::invalid_argument(
          "--firmware " + o.firmware +
          ": no such file (build it with "
          "./scripts/build-firmware.sh: build/firmware/avr/wheel_board.elf)");
    }
    c.emulator.firmware = std::filesystem::absolute(o.firmware);
  }
  request.mode = mode;
  request.start_emulator = o.emulate;
  request.hilstation_binary = self_binary();
  std::vector<std::string> host = c.host_faults;
  if (!o.scenario.empty()) {
    const auto scenario = thesis_fault_scenario(o.scenario);
    if (!scenario) {
      throw std::invalid_argument("unknown scenario \"" + o.scenario +
                                  "\" (HIL 4.68, 4.69, 4.70; numerical 4.63, 4.65, 4.67)");
    }
    if (scenario->configuration != c.configuration) {
      throw std::invalid_argument("scenario " + o.scenario + " is for the " +
                                  std::string(configuration_name(scenario->configuration)) +
                                  " configuration, " + o.config_path + " is " +
                                  std::string(configuration_name(c.configuration)));
    }
    host.insert(host.end(), scenario->faults.begin(), scenario->faults.end());
    request.scenario = o.scenario;
  }
  host.insert(host.end(), o.faults.begin(), o.faults.end());
  request.host_faults = parse_fault_specs(host);
  request.board_faults = c.board_faults;
  request.board_faults.insert(request.board_faults.end(), o.board_faults.begin(),
                              o.board_faults.end());
  (void)parse_fault_specs(request.board_faults);  // refuse a typo before anything starts
  request.progress = !o.quiet;
  if (c.plant == SessionPlant::Numerical) return run_numerical(request, mode);
  if (mode == SessionMode::Simulate) return run_rwa_session(request);
  RwaSession session(request);
  return run_live(session, o, c.console_rate_Hz);
}

CLI::App* add_session_command(CLI::App& app, int& exit_code, const char* name,
                              const char* description, SessionMode mode) {
  auto o = std::make_shared<RunOptions>();
  auto* cmd = app.add_subcommand(name, description);
  cmd->add_option("config", o->config_path,
                  "Session file, e.g. config/rwa_orthogonal3.toml, or the name of an installed "
                  "one (rwa_orthogonal3)")
      ->required();
  cmd->add_option("--profile", o->profile, "lab (default: what a real testbed runs) or thesis")
      ->check(CLI::IsMember({"lab", "thesis"}));
  cmd->add_option("--law", o->law, "Attitude law (overrides session.law): smc or pd")
      ->check(CLI::IsMember({"smc", "pd"}));
  cmd->add_option("--duration", o->duration_s, "Session length [s] (overrides the file)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--out", o->out_dir, "Run directory (default runs/<config>-<UTC time>)");
  cmd->add_option("--fault", o->faults,
                  "Host-side fault TARGET:KIND[=VALUE]@START[-END], repeatable, e.g. "
                  "wheel1:bias=0.1@10-30");
  cmd->add_option("--board-fault", o->board_faults,
                  "Fault applied inside the (emulated) board, repeatable, e.g. wheel3:short@10");
  cmd->add_option("--scenario", o->scenario,
                  "Thesis fault scenario preset: 4.68 (orthogonal3), 4.69 (standard4), "
                  "4.70 (pyramid4); numerical study 4.63, 4.65, 4.67 (same configurations)");
  const auto point = [](CLI::App& c, const char* flag, std::vector<double>& out, const char* what) {
    c.add_option(flag, out, what)->expected(2)->delimiter(',')->check(CLI::Range(-1.5, 1.5));
  };
  point(*cmd, "--start", o->start_m, "SAFE: start position X,Y on the table [m] (overrides acquisition.start_m)");
  point(*cmd, "--target", o->target_m, "SAFE: target position X,Y on the table [m] (overrides acquisition.target_m)");
  cmd->add_flag("--quiet", o->quiet, "No progress line");
  if (mode == SessionMode::Hil) {
    cmd->add_flag("--emulate", o->emulate,
                  "Start the board emulator (RWA: wheel board; SAFE: valve board, platform and "
                  "camera) and connect to it (same as link.device = \"emulate\")");
    cmd->add_option("--firmware", o->firmware,
                    "RWA with the emulator: run this ATmega2560 ELF (build/firmware/avr/"
                    "wheel_board.elf) in simavr as the wheel board (same as emulator.firmware)");
    cmd->add_option("--listen", o->listen,
                    "The live console's ADDR:PORT (port 0: any free port; docs/console.md)")
        ->capture_default_str();
    cmd->add_flag("--no-listen", o->no_listen, "No live console");
    cmd->add_option("--token-file", o->token_file,
                    "File whose first line is the console's token (required off loopback)");
    cmd->add_option("--web-root", o->web_root,
                    "Folder of the console page (default: web/ of the source tree or the "
                    "installed share folder)");
    cmd->add_option("--udp", o->udp,
                    "HOST:PORT: one JSON object per cycle to PlotJuggler's UDP server");
  }
  cmd->callback([o, mode, &exit_code] {
    o->config_path = resolve_session_file(o->config_path).string();
    exit_code = run(*o, mode);
  });
  return cmd;
}

}  // namespace

void add_run_command(CLI::App& app, int& exit_code) {
  add_session_command(app, exit_code, "run",
                      "Run an HIL session: spacecraft model and control law at a fixed rate, "
                      "wheel board over the serial link (or the emulator with --emulate)",
                      SessionMode::Hil);
}

int simulate_session_file(const std::filesystem::path& config, const std::filesystem::path& out_dir) {
  RunOptions o;
  o.config_path = config.string();
  o.out_dir = out_dir.string();
  o.quiet = true;
  return run(o, SessionMode::Simulate);
}

void add_simulate_command(CLI::App& app, int& exit_code) {
  add_session_command(app, exit_code, "simulate",
                      "Run the same session offline, faster than real time, board emulated in "
                      "process on a simulated clock",
                      SessionMode::Simulate);
}

}  // namespace hilstation::daemon
