// `hilstation doctor [CONFIG] [--json]`: measures on this PC what a session needs and prints the
// checklist of doctor_checks.hpp. Exit code 0 only when CONFIG can run as configured; without
// CONFIG, the PC is checked for the default session.

#include <grp.h>
#include <pwd.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>

#include "daemon/cli/commands.hpp"
#include "daemon/cli/doctor_checks.hpp"
#include "daemon/cli/installed_files.hpp"
#include "daemon/config/formation_config.hpp"
#include "daemon/config/rwa_config.hpp"
#include "daemon/config/safe_config.hpp"
#include "daemon/config/toml_checker.hpp"
#include "drivers/link_config.hpp"
#include "drivers/serial_ports.hpp"
#include "vision/frame_capture.hpp"

namespace hilstation::daemon {
namespace {

namespace fs = std::filesystem;

// Long enough for a camera or an emulator on the lab network, short enough for a checklist.
constexpr auto kConnectTimeout = std::chrono::seconds(2);

std::string user_name(uid_t uid) {
  const passwd* pw = getpwuid(uid);
  return pw != nullptr ? pw->pw_name : std::to_string(uid);
}

bool process_has_group(gid_t gid) {
  if (getegid() == gid) return true;
  std::vector<gid_t> groups(static_cast<std::size_t>(std::max(getgroups(0, nullptr), 0)));
  const int count = getgroups(static_cast<int>(groups.size()), groups.data());
  groups.resize(static_cast<std::size_t>(std::max(count, 0)));
  return std::find(groups.begin(), groups.end(), gid) != groups.end();
}

GroupMembership membership(const group* g) {
  if (g == nullptr) return {};
  GroupMembership m{.group = g->gr_name, .exists = true};
  const passwd* me = getpwuid(geteuid());
  m.listed = me != nullptr && me->pw_gid == g->gr_gid;
  for (char** member = g->gr_mem; !m.listed && member != nullptr && *member != nullptr; ++member) {
    m.listed = me != nullptr && std::string_view(*member) == me->pw_name;
  }
  m.active = process_has_group(g->gr_gid);
  return m;
}

GroupMembership membership(const std::string& name) {
  GroupMembership m = membership(getgrnam(name.c_str()));
  m.group = name;
  return m;
}

DeviceAccess device_access(const fs::path& path) {
  DeviceAccess device{.path = path};
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return device;
  device.exists = true;
  device.char_device = S_ISCHR(st.st_mode);
  device.read_write = faccessat(AT_FDCWD, path.c_str(), R_OK | W_OK, AT_EACCESS) == 0;
  device.mode = st.st_mode & 07777U;
  device.owner = user_name(st.st_uid);
  device.group = membership(getgrgid(st.st_gid));
  if (!device.group.exists) device.group.group = std::to_string(st.st_gid);
  return device;
}

// Empty when a TCP connection to host:port opens within kConnectTimeout, else why not.
std::string tcp_connect_error(const std::string& host, std::uint16_t port) {
  boost::asio::io_context io;
  boost::asio::ip::tcp::resolver resolver(io);
  boost::system::error_code error;
  const auto endpoints = resolver.resolve(host, std::to_string(port), error);
  if (error) return "cannot resolve " + host + " (" + error.message() + ")";
  boost::asio::ip::tcp::socket socket(io);
  error = boost::asio::error::timed_out;  // stays so when run_for ends before the connect
  boost::asio::async_connect(
      socket, endpoints,
      [&](const boost::system::error_code& result, const auto&) { error = result; });
  io.run_for(kConnectTimeout);
  return error ? error.message() : "";
}

CheckResult tcp_check(std::string id, const std::string& what, const std::string& host,
                      std::uint16_t port, const std::string& fix) {
  const std::string endpoint = host + ":" + std::to_string(port);
  const std::string error = tcp_connect_error(host, port);
  if (error.empty()) {
    return {std::move(id), CheckStatus::Ok, what + ": " + endpoint + " connects", ""};
  }
  return {std::move(id), CheckStatus::Fail, what + ": " + endpoint + ": " + error, fix};
}

struct LoadedConfig {
  SessionNeeds needs;
  std::optional<CheckResult> check;  // absent without CONFIG
};

// What a HIL session's console loads: its page and the Open MCT script (the files' names).
std::vector<std::string> console_page_files() { return {"index.html", "openmct.js"}; }

fs::path runs_dir_of(const fs::path& out_dir) { return out_dir.empty() ? "runs" : out_dir; }

// CONFIG's needs; a config that does not load is a FAIL whose fix lines are the loader's
// FILE:LINE messages (and the PC is then checked for the default session).
LoadedConfig load_config(const std::string& name) {
  try {
    const fs::path path = resolve_session_file(name);  // a path, or an installed file's name
    const std::string kind = session_kind(path);
    SessionNeeds needs;
    std::string what;
    if (kind == "formation") {
      const FormationConfig c = load_formation_config(path);
      needs = {.hil = false, .runs_dir = runs_dir_of(c.out_dir)};
      what = "formation study, offline";
    } else if (kind == "safe") {
      const SafeConfig c = load_safe_config(path);
      needs = {.realtime_priority = c.realtime_priority,
               .link = c.link,
               .camera = c.camera,
               .runs_dir = runs_dir_of(c.out_dir),
               .console = console_page_files()};
      what = "SAFE " + std::string(configuration_name(c.configuration)) + " session";
    } else {
      const RwaConfig c = load_rwa_config(path);
      const bool hil = c.plant == SessionPlant::Hil;
      needs = {.hil = hil,
               .realtime_priority = c.realtime_priority,
               .link = c.link,
               .runs_dir = runs_dir_of(c.out_dir)};
      if (hil) needs.console = console_page_files();
      what = "RWA " + std::string(configuration_name(c.configuration)) +
             (hil ? " session" : " numerical study, offline");
    }
    return {needs,
            CheckResult{"config", CheckStatus::Ok, path.string() + ": loads (" + what + ")"}};
  } catch (const std::exception& e) {
    return {{}, CheckResult{"config", CheckStatus::Fail, name + ": does not load", e.what()}};
  }
}

CheckResult link_check(const SessionNeeds& needs) {
  const std::string what = "link.device \"" + needs.link + "\"";
  if (!needs.hil) {
    return {"link_device", CheckStatus::NotApplicable, what + ": an offline study has no board",
            ""};
  }
  if (needs.link == "emulate") {
    return {"link_device", CheckStatus::NotApplicable, what + ": the emulator makes a pty", ""};
  }
  const auto parsed = drivers::parse_link_spec(needs.link);
  if (!parsed) {
    return {"link_device", CheckStatus::Fail, "link.device: " + parsed.error(),
            "write it as serial:/dev/ttyUSB0:57600, pty:/dev/pts/N, tcp:HOST:PORT or emulate"};
  }
  return std::visit(
      [&](const auto& link) -> CheckResult {
        using Link = std::decay_t<decltype(link)>;
        if constexpr (std::is_same_v<Link, drivers::SerialLink>) {
          return device_check("link_device", "link.device", device_access(link.device), true,
                              "plug the radio, check `hilstation ports`, or use --emulate");
        } else if constexpr (std::is_same_v<Link, drivers::PtyLink>) {
          return device_check("link_device", "link.device", device_access(link.path), true,
                              "start the emulator first (`hilstation emulate rwa` prints its "
                              "pty), or use --emulate");
        } else if constexpr (std::is_same_v<Link, drivers::TcpLink>) {
          return tcp_check("link_device", what, link.host, link.port,
                           "start the remote emulator there, or use --emulate");
        } else {
          return {"link_device", CheckStatus::NotApplicable, what + ": in-process loopback", ""};
        }
      },
      parsed.value());
}

// camera.source as vision::FrameCapture opens it: a V4L2 index or device, a stream URL, a file.
CheckResult camera_check(const SessionNeeds& needs) {
  if (!needs.camera || !needs.hil) {
    return {"camera", CheckStatus::NotApplicable, "camera: only a SAFE session uses one", ""};
  }
  const std::string& source = *needs.camera;
  const std::string what = "camera.source \"" + source + "\"";
  if (source == "emulate") {
    return {"camera", CheckStatus::NotApplicable, what + ": the emulator renders the camera", ""};
  }
  const bool index = vision::is_device_index(source);
  if (index || source.starts_with("/dev/")) {
    const fs::path device = index ? "/dev/video" + source : source;
    return device_check("camera", "camera.source", device_access(device), true,
                        "plug the camera (ls /dev/video*), or set camera.source = \"emulate\"");
  }
  if (source.find("://") != std::string::npos) {
    const auto endpoint = parse_stream_url(source);
    if (!endpoint) {
      return {"camera", CheckStatus::Warn,
              what + ": not probed (no host and port, or not a stream over TCP)",
              "check by hand that it streams (e.g. ffprobe URL)"};
    }
    return tcp_check("camera", what, endpoint->host, endpoint->port,
                     "check the camera's address and that it is streaming");
  }
  std::ifstream file(source);
  if (!file) {
    return {"camera", CheckStatus::Fail, what + ": no such file, or not readable",
            "give camera.source a video file, a device index (\"0\"), a URL, or \"emulate\""};
  }
  return {"camera", CheckStatus::Ok, what + ": a readable file", ""};
}

std::vector<DeviceAccess> serial_ports() {
  std::vector<DeviceAccess> ports;
  for (const auto& port : drivers::list_serial_ports()) ports.push_back(device_access(port.name));
  return ports;
}

std::map<int, std::string> cpu_governors() {
  std::map<int, std::string> governors;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator("/sys/devices/system/cpu", ec)) {
    const std::string name = entry.path().filename().string();
    if (name.size() < 4 || !name.starts_with("cpu") ||
        name.find_first_not_of("0123456789", 3) != std::string::npos) {
      continue;
    }
    std::ifstream file(entry.path() / "cpufreq" / "scaling_governor");
    std::string governor;
    if (file >> governor) governors[std::stoi(name.substr(3))] = governor;
  }
  return governors;
}

// Free bytes for an unprivileged writer on the file system that will hold the absolute `dir`
// (its nearest existing ancestor: the run directory is made when the session starts).
std::uint64_t free_bytes_for(const fs::path& dir) {
  fs::path existing = dir;
  while (!fs::exists(existing) && existing.has_parent_path() &&
         existing != existing.parent_path()) {
    existing = existing.parent_path();
  }
  struct statvfs vfs {};
  if (statvfs(existing.c_str(), &vfs) != 0) return 0;
  return std::uint64_t(vfs.f_bavail) * vfs.f_frsize;
}

// The installed share folder's <id>/ (daemon/cli/installed_files.hpp), or in a build tree
// build/<id>/ beside build/daemon/hilstation, searched for `extension` files (all when empty).
InstalledFiles installed_files(std::string id, std::string what, std::string purpose,
                               const std::string& extension) {
  const auto share = installed_share_dir();
  const fs::path dir = share ? *share / id : self_binary().parent_path().parent_path() / id;
  InstalledFiles files{.id = id,
                       .what = std::move(what),
                       .purpose = std::move(purpose),
                       .searched = {dir.lexically_normal()}};
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (entry.is_regular_file() && (extension.empty() || entry.path().extension() == extension)) {
      files.found.push_back(entry.path());
    }
  }
  return files;
}

// The console page `hilstation run` serves (daemon/cli/installed_files.hpp, console_page_dir):
// its index and the Open MCT script it loads.
InstalledFiles console_files() {
  InstalledFiles files{.id = "console", .what = "console page files", .purpose = "the web console"};
  const auto page = console_page_dir();
  files.searched.push_back(page ? *page : installed_share_dir().value_or("share/hilstation") / "web");
  std::error_code ec;
  for (const fs::path& f : {fs::path("index.html"), fs::path("node_modules/openmct/dist/openmct.js")}) {
    if (fs::is_regular_file(files.searched[0] / f, ec)) files.found.push_back(files.searched[0] / f);
  }
  return files;
}

std::vector<CheckResult> run_checks(const SessionNeeds& needs,
                                    std::optional<CheckResult> config_check) {
  std::vector<CheckResult> checks;
  if (config_check) checks.push_back(std::move(*config_check));
  const int priority =
      needs.realtime_priority > 0 ? needs.realtime_priority : RealtimeOptions{}.priority;
  for (CheckResult& c :
       realtime_checks(needs, probe_realtime(RealtimeOptions{.priority = priority}),
                       realtime_limits(), membership("hilstation"))) {
    checks.push_back(std::move(c));
  }
  checks.push_back(governor_check(cpu_governors()));
  try {
    checks.push_back(serial_ports_check(serial_ports(), needs));
  } catch (const std::exception& e) {
    checks.push_back({"serial_ports", CheckStatus::Warn, std::string("serial ports: ") + e.what(),
                      "check that /sys/class/tty is readable"});
  }
  checks.push_back(link_check(needs));
  checks.push_back(camera_check(needs));
  const fs::path runs_dir = fs::absolute(needs.runs_dir);
  checks.push_back(disk_check(runs_dir, free_bytes_for(runs_dir)));
  checks.push_back(installed_files_check(
      installed_files("firmware", "firmware ELFs", "board firmware", ".elf"), needs.firmware));
  // Without its page the console still serves its API: a warning, not a failure.
  CheckResult console = installed_files_check(console_files(), needs.console);
  if (console.status == CheckStatus::Fail) {
    console.status = CheckStatus::Warn;
    console.fix = "in a source tree: ./scripts/install-web.sh; or install a package built after it "
                  "(the session runs with the console's API only)";
  }
  checks.push_back(std::move(console));
  return checks;
}

struct DoctorOptions {
  std::string config;
  bool json = false;
};

int doctor(const DoctorOptions& o) {
  LoadedConfig loaded;  // without CONFIG: the default session's needs, no config check
  loaded.needs.console = console_page_files();
  if (!o.config.empty()) loaded = load_config(o.config);
  const std::vector<CheckResult> checks = run_checks(loaded.needs, std::move(loaded.check));
  const std::string subject = o.config.empty() ? "this PC (the default session)" : o.config;
  if (o.json) {
    std::puts(checklist_json(checks, subject).dump(2).c_str());
  } else {
    std::printf("hilstation doctor: %s, as user %s\n", subject.c_str(),
                user_name(geteuid()).c_str());
    std::fputs(format_checklist(checks, subject).c_str(), stdout);
  }
  return doctor_exit_code(checks);
}

}  // namespace

void add_doctor_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<DoctorOptions>();
  auto* cmd = app.add_subcommand(
      "doctor",
      "Check what a session needs on this PC (real time, CPU governor, serial port, camera, "
      "disk, firmware) and print the fix for each failure; exit code 0 when CONFIG can run as "
      "configured");
  cmd->add_option("config", o->config,
                  "Session file to check for (default: the PC in general, for the default "
                  "session)");
  cmd->add_flag("--json", o->json, "Print the checklist as JSON");
  cmd->callback([o, &exit_code] { exit_code = doctor(*o); });
}

}  // namespace hilstation::daemon
