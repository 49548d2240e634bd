#include "daemon/cli/doctor_checks.hpp"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <sstream>

namespace hilstation::daemon {
namespace {

// Installed by the package (issue 15, part 2) for group hilstation.
constexpr std::string_view kLimitsFile = "/etc/security/limits.d/hilstation.conf";
constexpr std::string_view kLimitsGrant = "grants the group rtprio 95 and memlock unlimited";

std::string limit_text(const std::optional<std::uint64_t>& limit, std::uint64_t unit,
                       const char* unit_name) {
  if (!limit) return "unlimited";
  return std::to_string(*limit / unit) + unit_name;
}

// "CAP_SYS_NICE, root" / "no CAP_SYS_NICE": what lets a process past its rlimit.
std::string privilege_text(bool capability, std::string_view name, bool root) {
  std::string text = (capability ? "" : "no ") + std::string(name);
  if (root) text += ", root";
  return text;
}

// How this user gets past the rlimit that refused `capability`'s step: the package's group.
std::string realtime_rights_fix(const GroupMembership& hilstation, const RealtimeLimits& limits,
                                std::string_view capability) {
  if (limits.root) {
    return "root without " + std::string(capability) +
           " (a container drops it): start the container with --cap-add=" +
           std::string(capability.substr(4)) /* without CAP_ */ + ", or run on the host";
  }
  if (!hilstation.exists) {
    return "install the hilstation package: it creates group hilstation, and its " +
           std::string(kLimitsFile) + " " + std::string(kLimitsGrant) +
           "; then sudo usermod -aG hilstation $USER and log in again";
  }
  if (hilstation.active) {
    return "you are in group hilstation but the limits are not raised: check that " +
           std::string(kLimitsFile) +
           " exists (the package installs it) and log in again; a systemd unit sets them with "
           "LimitRTPRIO= and LimitMEMLOCK= instead";
  }
  return join_group_fix(hilstation) + "; the package's " + std::string(kLimitsFile) + " " +
         std::string(kLimitsGrant);
}

std::string octal_mode(unsigned mode) {
  char text[8];
  std::snprintf(text, sizeof text, "%04o", mode & 07777U);
  return text;
}

}  // namespace

std::string_view status_word(CheckStatus status) noexcept {
  switch (status) {
    case CheckStatus::Ok:
      return "ok";
    case CheckStatus::Warn:
      return "warn";
    case CheckStatus::Fail:
      return "FAIL";
    case CheckStatus::NotApplicable:
      break;
  }
  return "n/a";
}

int doctor_exit_code(const std::vector<CheckResult>& checks) noexcept {
  const bool failed = std::any_of(checks.begin(), checks.end(), [](const CheckResult& c) {
    return c.status == CheckStatus::Fail;
  });
  return failed ? 1 : 0;
}

std::string format_checklist(const std::vector<CheckResult>& checks, const std::string& subject) {
  std::ostringstream out;
  for (const CheckResult& c : checks) {
    char word[8];
    std::snprintf(word, sizeof word, "%-5s", std::string(status_word(c.status)).c_str());
    out << word << ' ' << c.detail << '\n';
    std::istringstream fix(c.fix);
    for (std::string line; std::getline(fix, line);) out << "      fix: " << line << '\n';
  }
  const auto failed = std::count_if(checks.begin(), checks.end(), [](const CheckResult& c) {
    return c.status == CheckStatus::Fail;
  });
  if (failed == 0) {
    out << "ready: " << subject << " can run as configured\n";
  } else {
    out << "not ready: " << failed << (failed == 1 ? " check" : " checks") << " FAIL for "
        << subject << '\n';
  }
  return out.str();
}

nlohmann::ordered_json checklist_json(const std::vector<CheckResult>& checks,
                                      const std::string& subject) {
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const CheckResult& c : checks) {
    list.push_back(
        {{"id", c.id}, {"status", status_word(c.status)}, {"detail", c.detail}, {"fix", c.fix}});
  }
  return {{"subject", subject}, {"ready", doctor_exit_code(checks) == 0}, {"checks", list}};
}

std::string join_group_fix(const GroupMembership& group) {
  if (group.listed && !group.active) {
    return "you are in group " + group.group +
           " but this login is not yet: log out and in again (or run `newgrp " + group.group + "`)";
  }
  return "add yourself to group " + group.group + ": sudo usermod -aG " + group.group +
         " $USER, then log in again";
}

std::vector<CheckResult> realtime_checks(const SessionNeeds& needs, const RealtimeSetup& probe,
                                         const RealtimeLimits& limits,
                                         const GroupMembership& hilstation) {
  const bool needed = needs.hil && needs.realtime_priority > 0;
  // A needed step that was refused fails; one the session does not ask for is n/a, saying why.
  const auto verdict = [&](std::string id, bool granted, std::string detail, std::string fix) {
    if (granted) return CheckResult{std::move(id), CheckStatus::Ok, std::move(detail), ""};
    if (needed) return CheckResult{std::move(id), CheckStatus::Fail, std::move(detail), fix};
    detail += needs.hil ? " (not asked for: loop.realtime_priority = 0)"
                        : " (not needed: an offline study runs through `simulate`)";
    return CheckResult{std::move(id), CheckStatus::NotApplicable, std::move(detail), ""};
  };
  const auto refused = [](const std::string& error) { return "refused (" + error + ")"; };

  std::string fifo_fix = realtime_rights_fix(hilstation, limits, "CAP_SYS_NICE");
  if (limits.rtprio && *limits.rtprio > 0 && *limits.rtprio < std::uint64_t(probe.priority)) {
    const std::string highest = std::to_string(*limits.rtprio);
    fifo_fix = "loop.realtime_priority = " + std::to_string(probe.priority) +
               " is above RLIMIT_RTPRIO " + highest + ": lower it to " + highest + ", or " +
               fifo_fix;
  }
  return {
      verdict("sched_fifo", probe.sched_fifo,
              "SCHED_FIFO priority " + std::to_string(probe.priority) + ": " +
                  (probe.sched_fifo ? "granted" : refused(probe.sched_fifo_error)) +
                  "; RLIMIT_RTPRIO " + limit_text(limits.rtprio, 1, "") + ", " +
                  privilege_text(limits.cap_sys_nice, "CAP_SYS_NICE", limits.root),
              fifo_fix),
      verdict("mlockall", probe.memory_locked,
              std::string("mlockall: ") +
                  (probe.memory_locked ? "allowed" : refused(probe.memory_lock_error)) +
                  "; RLIMIT_MEMLOCK " + limit_text(limits.memlock_bytes, 1024, " KiB") + ", " +
                  privilege_text(limits.cap_ipc_lock, "CAP_IPC_LOCK", limits.root),
              realtime_rights_fix(hilstation, limits, "CAP_IPC_LOCK")),
      verdict("timer_slack", probe.timer_slack_1ns,
              std::string("timer slack 1 ns: ") +
                  (probe.timer_slack_1ns ? "set" : refused(probe.timer_slack_error)),
              "prctl(PR_SET_TIMERSLACK) needs no privilege: a seccomp filter or a container "
              "runtime blocks it; run the session outside it"),
  };
}

CheckResult governor_check(const std::map<int, std::string>& governor_by_cpu) {
  if (governor_by_cpu.empty()) {
    return {"cpu_governor", CheckStatus::NotApplicable,
            "CPU frequency governor: no cpufreq in /sys/devices/system/cpu (a VM, or fixed "
            "frequency)",
            ""};
  }
  std::map<std::string, int> cpus_by_governor;
  for (const auto& [cpu, governor] : governor_by_cpu) ++cpus_by_governor[governor];
  std::string detail = "CPU frequency governor:";
  for (const auto& [governor, count] : cpus_by_governor) {
    detail += (detail.back() == ':' ? " " : ", ") + governor + " on " + std::to_string(count) +
              " of " + std::to_string(governor_by_cpu.size()) + " CPUs";
  }
  if (cpus_by_governor.size() == 1 && cpus_by_governor.count("performance") == 1) {
    return {"cpu_governor", CheckStatus::Ok, detail, ""};
  }
  return {"cpu_governor", CheckStatus::Warn, detail,
          "a frequency change stretches a control cycle: sudo cpupower frequency-set -g "
          "performance (package linux-cpupower; it lasts until the next boot)"};
}

std::string device_access_fix(const DeviceAccess& device) {
  const std::string where = device.path.string() + " is " + octal_mode(device.mode) + " " +
                            device.owner + ":" + device.group.group;
  if ((device.mode & 0060U) == 0060U) return where + "; " + join_group_fix(device.group);
  return where +
         ", its group may not read and write it: give it a group with a udev rule "
         "(GROUP=\"dialout\", MODE=\"0660\"; the package's example rule does that for the "
         "radio), then add yourself to that group";
}

CheckResult device_check(std::string id, const std::string& what, const DeviceAccess& device,
                         bool needed, const std::string& missing_fix) {
  const CheckStatus problem = needed ? CheckStatus::Fail : CheckStatus::Warn;
  const std::string path = device.path.string();
  if (!device.exists) {
    return {std::move(id), problem, what + ": no such device " + path, missing_fix};
  }
  if (!device.char_device) {
    return {std::move(id), problem, what + ": " + path + " is not a character device",
            "point " + what +
                " at the tty or video device node (`hilstation ports` lists the "
                "serial ports)"};
  }
  if (!device.read_write) {
    return {std::move(id), problem, what + ": " + path + " is not readable and writable by you",
            device_access_fix(device)};
  }
  return {std::move(id), CheckStatus::Ok, what + ": " + path + " readable and writable", ""};
}

CheckResult serial_ports_check(const std::vector<DeviceAccess>& ports, const SessionNeeds& needs) {
  const bool may_use_serial = needs.link.starts_with("serial:");
  if (ports.empty()) {
    if (!may_use_serial) {
      return {"serial_ports", CheckStatus::NotApplicable,
              "serial ports: none found (not needed: link.device = \"" + needs.link + "\")", ""};
    }
    return {"serial_ports", CheckStatus::Warn, "serial ports: none found",
            "plug the radio's USB adapter and check `hilstation ports` (ptys are never listed)"};
  }
  std::string detail = "serial ports:";
  std::string fix;
  for (const DeviceAccess& port : ports) {
    detail += (detail.back() == ':' ? " " : ", ") + port.path.string() +
              (port.read_write ? " (rw)" : " (no access)");
    if (!port.read_write) fix += (fix.empty() ? "" : "\n") + device_access_fix(port);
  }
  return {"serial_ports", fix.empty() ? CheckStatus::Ok : CheckStatus::Warn, detail, fix};
}

std::optional<StreamEndpoint> parse_stream_url(std::string_view url) {
  const auto scheme_end = url.find("://");
  if (scheme_end == std::string_view::npos || scheme_end == 0) return std::nullopt;
  StreamEndpoint endpoint{.scheme = std::string(url.substr(0, scheme_end))};
  std::string_view authority = url.substr(scheme_end + 3);
  authority = authority.substr(0, authority.find_first_of("/?#"));
  if (const auto at = authority.rfind('@'); at != std::string_view::npos) {
    authority = authority.substr(at + 1);  // user:password@
  }
  std::string_view port_text;
  if (authority.starts_with('[')) {  // [IPv6]:port
    const auto close = authority.find(']');
    if (close == std::string_view::npos) return std::nullopt;
    endpoint.host = std::string(authority.substr(1, close - 1));
    if (authority.substr(close + 1).starts_with(':')) port_text = authority.substr(close + 2);
  } else {
    const auto colon = authority.find(':');
    endpoint.host = std::string(authority.substr(0, colon));
    if (colon != std::string_view::npos) port_text = authority.substr(colon + 1);
  }
  // TCP schemes with their default port (0: none).
  const std::map<std::string, std::uint16_t> tcp_schemes{
      {"http", 80}, {"https", 443}, {"rtsp", 554}, {"tcp", 0}};
  const auto scheme = tcp_schemes.find(endpoint.scheme);
  if (endpoint.host.empty() || scheme == tcp_schemes.end()) return std::nullopt;
  std::uint16_t port = scheme->second;
  if (!port_text.empty()) {
    const char* end = port_text.data() + port_text.size();
    const auto [parsed_to, error] = std::from_chars(port_text.data(), end, port);
    if (error != std::errc{} || parsed_to != end) return std::nullopt;
  }
  if (port == 0) return std::nullopt;
  endpoint.port = port;
  return endpoint;
}

CheckResult disk_check(const std::filesystem::path& runs_dir, std::uint64_t free_bytes) {
  constexpr std::uint64_t kMiB = 1ULL << 20;
  const std::string detail =
      "free disk for " + runs_dir.string() + ": " + std::to_string(free_bytes / kMiB) + " MiB";
  if (free_bytes < kDiskFailBelowBytes) {
    return {"disk", CheckStatus::Fail,
            detail + " (below " + std::to_string(kDiskFailBelowBytes / kMiB) + " MiB)",
            "free space there, or give the session another run directory with --out DIR"};
  }
  if (free_bytes < kDiskWarnBelowBytes) {
    return {"disk", CheckStatus::Warn,
            detail + " (below " + std::to_string(kDiskWarnBelowBytes / kMiB) + " MiB)",
            "move old run directories away before a day of sessions"};
  }
  return {"disk", CheckStatus::Ok, detail, ""};
}

CheckResult installed_files_check(const InstalledFiles& files,
                                  const std::vector<std::string>& needed) {
  std::string searched;
  for (const auto& dir : files.searched) searched += (searched.empty() ? "" : ", ") + dir.string();
  std::string missing;
  for (const std::string& name : needed) {
    const bool found =
        std::any_of(files.found.begin(), files.found.end(),
                    [&](const std::filesystem::path& f) { return f.filename() == name; });
    if (!found) missing += (missing.empty() ? "" : ", ") + name;
  }
  if (!missing.empty()) {
    return {files.id, CheckStatus::Fail,
            files.what + " not found: " + missing + " (searched " + searched + ")",
            "install a hilstation package built with them, or build them into this build tree"};
  }
  const std::string found = std::to_string(files.found.size()) + " found in " + searched;
  if (needed.empty()) {
    return {files.id, CheckStatus::NotApplicable,
            files.what + ": no session in this build uses " + files.purpose + " (" + found + ")",
            ""};
  }
  return {files.id, CheckStatus::Ok, files.what + ": all the session needs (" + found + ")", ""};
}

}  // namespace hilstation::daemon
