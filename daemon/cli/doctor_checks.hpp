#pragma once
// `hilstation doctor`: what a session needs on this PC, one verdict per check. Each verdict is a
// pure function of facts measured on the PC (doctor_command.cpp measures them), so that the tests
// can hand it any PC: a refused SCHED_FIFO, a tty of group dialout, a full disk.
//
// A check the session does not need is n/a (or warn when it is worth fixing anyway); a FAIL means
// the session cannot run as configured, and only a FAIL makes the exit code non-zero.

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "daemon/core/realtime.hpp"

namespace hilstation::daemon {

enum class CheckStatus { Ok, Warn, Fail, NotApplicable };

struct CheckResult {
  std::string id{};  // stable key for scripts: "sched_fifo", "link_device", "disk", ...
  CheckStatus status = CheckStatus::Ok;
  std::string detail{};  // what was checked, with the measured value
  std::string fix{};     // for Fail and Warn: what to do (may hold several lines)
  bool operator==(const CheckResult&) const = default;
};

// "ok", "warn", "FAIL", "n/a".
[[nodiscard]] std::string_view status_word(CheckStatus status) noexcept;
// 0 when no check failed (a warn does not fail), 1 otherwise.
[[nodiscard]] int doctor_exit_code(const std::vector<CheckResult>& checks) noexcept;
// One line per check ("FAIL  detail"), each fix line indented below it, then the verdict line
// naming `subject` (the config file, or "this PC").
[[nodiscard]] std::string format_checklist(const std::vector<CheckResult>& checks,
                                           const std::string& subject);
// {"subject": ..., "ready": bool, "checks": [{"id", "status", "detail", "fix"}]}, in that order.
[[nodiscard]] nlohmann::ordered_json checklist_json(const std::vector<CheckResult>& checks,
                                                    const std::string& subject);

// What a session needs from this PC, from its config; without a config, the default session
// (an RWA session: real time at the default priority, link emulated).
struct SessionNeeds {
  bool hil = true;                          // false: an offline study (`simulate` only)
  int realtime_priority = 80;               // loop.realtime_priority; 0: no real time asked for
  std::string link = "emulate";             // link.device: "emulate" or a link spec
  std::optional<std::string> camera{};      // SAFE camera.source
  std::filesystem::path runs_dir = "runs";  // where its run directories go
  // Files the session loads from the installed share folder: the console page's (a HIL session);
  // issue 10 names the firmware ELF of a config here.
  std::vector<std::string> firmware{};
  std::vector<std::string> console{};
};

// A group as this user holds it: listed in /etc/group, and active in this login (a group
// added with usermod becomes active only at the next login).
struct GroupMembership {
  std::string group{};
  bool exists = false;
  bool listed = false;
  bool active = false;
  bool operator==(const GroupMembership&) const = default;
};

// "add yourself to group G: sudo usermod -aG G $USER, then log in again", or "log in again"
// when /etc/group already lists the user.
[[nodiscard]] std::string join_group_fix(const GroupMembership& group);

// SCHED_FIFO, mlockall and the 1 ns timer slack as the probe found them. Needed (FAIL when
// refused) when the session asks for real time: a HIL session with loop.realtime_priority > 0.
// `hilstation` is this user's membership of the group the package's limits.d file raises.
[[nodiscard]] std::vector<CheckResult> realtime_checks(const SessionNeeds& needs,
                                                       const RealtimeSetup& probe,
                                                       const RealtimeLimits& limits,
                                                       const GroupMembership& hilstation);

// scaling_governor by CPU number; empty when the kernel exposes no cpufreq (VMs): n/a.
[[nodiscard]] CheckResult governor_check(const std::map<int, std::string>& governor_by_cpu);

// A device node (a serial port, a camera) as this user can reach it.
struct DeviceAccess {
  std::filesystem::path path{};
  bool exists = false;
  bool char_device = false;
  bool read_write = false;  // this user may open it for reading and writing
  unsigned mode = 0;        // permission bits, e.g. 0660
  std::string owner{};      // user name of the owner
  GroupMembership group{};  // the owning group and this user's membership
  bool operator==(const DeviceAccess&) const = default;
};

// Why this user cannot open the device, and the fix: the owning group when it grants read and
// write (usermod), else a udev rule that gives the device such a group.
[[nodiscard]] std::string device_access_fix(const DeviceAccess& device);

// The device of `what` ("link.device", "camera"): FAIL (when `needed`, else warn) if it is
// missing (with `missing_fix`), not a character device, or not readable and writable.
[[nodiscard]] CheckResult device_check(std::string id, const std::string& what,
                                       const DeviceAccess& device, bool needed,
                                       const std::string& missing_fix);

// Serial ports as `hilstation ports` lists them, each with this user's access. Warns when one
// cannot be opened or, when the session may use a serial port, when there is none at all.
[[nodiscard]] CheckResult serial_ports_check(const std::vector<DeviceAccess>& ports,
                                             const SessionNeeds& needs);

// Where a stream URL over TCP connects: "http://cam:8080/x" -> {http, cam, 8080}, the port
// defaulting by scheme (http 80, https 443, rtsp 554; tcp has none). Absent when it is not
// SCHEME://HOST..., has no port, or its scheme is not carried over TCP (udp://, rtp://).
struct StreamEndpoint {
  std::string scheme{};
  std::string host{};
  std::uint16_t port = 0;
  bool operator==(const StreamEndpoint&) const = default;
};
[[nodiscard]] std::optional<StreamEndpoint> parse_stream_url(std::string_view url);

// Measured with `du`: the run directory of a 40 s default RWA session (50 Hz) is 1552 KiB,
// 1.16 MB of it telemetry.csv (582 B a row, 29 kB/s), the rest plots and logs; so a session
// writes about 100 MiB an hour at 50 Hz, and in proportion at a higher rate. FAIL below 512 MiB:
// an hour-long session at 250 Hz (or five at 50 Hz) would fill the disk before its end. Warn
// below 4 GiB: about 40 hours of sessions, a week or two in the lab.
inline constexpr std::uint64_t kDiskFailBelowBytes = 512ULL << 20;
inline constexpr std::uint64_t kDiskWarnBelowBytes = 4ULL << 30;
[[nodiscard]] CheckResult disk_check(const std::filesystem::path& runs_dir,
                                     std::uint64_t free_bytes);

// Files a session loads from the installed share folder (firmware ELFs, console files): the
// `needed` names must be among `found` (files in the `searched` folders). With nothing needed
// it is n/a and says what it found.
struct InstalledFiles {
  std::string id{};                               // "firmware", "console"
  std::string what{};                             // "firmware ELFs", "console files"
  std::string purpose{};                          // "board firmware", "the web console"
  std::vector<std::filesystem::path> searched{};  // folders looked in
  std::vector<std::filesystem::path> found{};     // files found there
};
[[nodiscard]] CheckResult installed_files_check(const InstalledFiles& files,
                                                const std::vector<std::string>& needed);

}  // namespace hilstation::daemon
