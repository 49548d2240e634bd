#include "daemon/cli/doctor_checks.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace hilstation::daemon {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

const CheckResult* find(const std::vector<CheckResult>& checks, const std::string& id) {
  for (const CheckResult& c : checks) {
    if (c.id == id) return &c;
  }
  ADD_FAILURE() << "no check " << id;
  static const CheckResult none;
  return &none;
}

// What try_realtime reports for a user without rights: EPERM for SCHED_FIFO, ENOMEM for mlockall.
RealtimeSetup refused_probe() {
  return RealtimeSetup{.sched_fifo = false,
                       .priority = 80,
                       .sched_fifo_error = "Operation not permitted",
                       .memory_lock_error = "Cannot allocate memory",
                       .timer_slack_1ns = true,
                       .requested_memory_lock = true,
                       .requested_timer_slack = true};
}

const RealtimeLimits kUnprivileged{.rtprio = 0, .memlock_bytes = 8 << 20};
const GroupMembership kNotInHilstation{.group = "hilstation", .exists = true};

TEST(DoctorExitCode, FailsOnlyWhenACheckFailsNotOnAWarning) {
  std::vector<CheckResult> checks{{"a", CheckStatus::Ok, "", ""},
                                  {"b", CheckStatus::Warn, "", "x"},
                                  {"c", CheckStatus::NotApplicable, "", ""}};
  EXPECT_EQ(doctor_exit_code(checks), 0);
  checks.push_back({"d", CheckStatus::Fail, "", "y"});
  EXPECT_EQ(doctor_exit_code(checks), 1);
}

TEST(FormatChecklist, PrintsOneLinePerCheckWithEachFixLineIndentedBelowIt) {
  const std::vector<CheckResult> checks{
      {"sched_fifo", CheckStatus::Fail, "SCHED_FIFO priority 80: refused", "line one\nline two"},
      {"disk", CheckStatus::Ok, "free disk for runs: 9000 MiB", ""},
      {"camera", CheckStatus::NotApplicable, "camera: only a SAFE session uses one", ""}};
  EXPECT_EQ(format_checklist(checks, "a.toml"),
            "FAIL  SCHED_FIFO priority 80: refused\n"
            "      fix: line one\n"
            "      fix: line two\n"
            "ok    free disk for runs: 9000 MiB\n"
            "n/a   camera: only a SAFE session uses one\n"
            "not ready: 1 check FAIL for a.toml\n");
  EXPECT_THAT(format_checklist({checks[1]}, "a.toml"),
              HasSubstr("ready: a.toml can run as configured"));
}

TEST(ChecklistJson, CarriesEveryCheckAndTheVerdict) {
  const auto json = checklist_json({{"disk", CheckStatus::Warn, "free disk", "move runs"}}, "PC");
  EXPECT_EQ(json["subject"], "PC");
  EXPECT_EQ(json["ready"], true);
  ASSERT_EQ(json["checks"].size(), 1U);
  EXPECT_EQ(json["checks"][0]["id"], "disk");
  EXPECT_EQ(json["checks"][0]["status"], "warn");
  EXPECT_EQ(json["checks"][0]["fix"], "move runs");
}

TEST(RealtimeChecks, RefusalFailsAHilSessionAndNamesTheGroupAndTheLimitsFile) {
  const auto checks =
      realtime_checks(SessionNeeds{}, refused_probe(), kUnprivileged, kNotInHilstation);
  const CheckResult* fifo = find(checks, "sched_fifo");
  EXPECT_EQ(fifo->status, CheckStatus::Fail);
  EXPECT_THAT(fifo->detail, HasSubstr("refused (Operation not permitted)"));
  EXPECT_THAT(fifo->detail, HasSubstr("RLIMIT_RTPRIO 0, no CAP_SYS_NICE"));
  EXPECT_THAT(fifo->fix, HasSubstr("sudo usermod -aG hilstation $USER, then log in again"));
  EXPECT_THAT(fifo->fix, HasSubstr("/etc/security/limits.d/hilstation.conf grants the group "
                                   "rtprio 95 and memlock unlimited"));
  const CheckResult* lock = find(checks, "mlockall");
  EXPECT_EQ(lock->status, CheckStatus::Fail);
  EXPECT_THAT(lock->detail, HasSubstr("RLIMIT_MEMLOCK 8192 KiB, no CAP_IPC_LOCK"));
  EXPECT_THAT(lock->fix, HasSubstr("usermod -aG hilstation"));
  EXPECT_EQ(find(checks, "timer_slack")->status, CheckStatus::Ok);
}

TEST(RealtimeChecks, RefusalIsNotApplicableWhenTheSessionDoesNotAskForRealTime) {
  const auto no_priority = realtime_checks(SessionNeeds{.realtime_priority = 0}, refused_probe(),
                                           kUnprivileged, kNotInHilstation);
  EXPECT_EQ(doctor_exit_code(no_priority), 0);
  EXPECT_THAT(find(no_priority, "sched_fifo")->detail, HasSubstr("loop.realtime_priority = 0"));
  const auto offline =
      realtime_checks(SessionNeeds{.hil = false}, refused_probe(), kUnprivileged, kNotInHilstation);
  EXPECT_EQ(find(offline, "mlockall")->status, CheckStatus::NotApplicable);
  EXPECT_THAT(find(offline, "mlockall")->detail, HasSubstr("offline study"));
}

TEST(RealtimeChecks, GrantedStepsPassAndReportTheLimitsThatAllowedThem) {
  const RealtimeSetup granted{.sched_fifo = true,
                              .priority = 80,
                              .memory_locked = true,
                              .timer_slack_1ns = true,
                              .requested_memory_lock = true,
                              .requested_timer_slack = true};
  const auto checks = realtime_checks(
      SessionNeeds{}, granted, RealtimeLimits{.rtprio = 95, .memlock_bytes = std::nullopt},
      GroupMembership{.group = "hilstation", .exists = true, .listed = true, .active = true});
  EXPECT_EQ(doctor_exit_code(checks), 0);
  EXPECT_THAT(find(checks, "sched_fifo")->detail, HasSubstr("granted; RLIMIT_RTPRIO 95"));
  EXPECT_THAT(find(checks, "mlockall")->detail, HasSubstr("RLIMIT_MEMLOCK unlimited"));
  for (const CheckResult& c : checks) EXPECT_EQ(c.fix, "") << c.id;
}

TEST(RealtimeChecks, GroupJoinedSinceLoginAsksToLogInAgain) {
  const auto checks = realtime_checks(
      SessionNeeds{}, refused_probe(), kUnprivileged,
      GroupMembership{.group = "hilstation", .exists = true, .listed = true, .active = false});
  EXPECT_THAT(find(checks, "sched_fifo")->fix, HasSubstr("log out and in again"));
  EXPECT_THAT(find(checks, "sched_fifo")->fix, Not(HasSubstr("usermod")));
}

TEST(RealtimeChecks, PriorityAboveTheGrantedLimitAsksToLowerIt) {
  RealtimeSetup probe = refused_probe();
  probe.priority = 99;
  const auto checks = realtime_checks(
      SessionNeeds{.realtime_priority = 99}, probe, RealtimeLimits{.rtprio = 95},
      GroupMembership{.group = "hilstation", .exists = true, .listed = true, .active = true});
  EXPECT_THAT(find(checks, "sched_fifo")->fix,
              HasSubstr("loop.realtime_priority = 99 is above RLIMIT_RTPRIO 95: lower it to 95"));
}

TEST(RealtimeChecks, NoGroupMeansThePackageIsNotInstalled) {
  const auto checks =
      realtime_checks(SessionNeeds{}, refused_probe(), kUnprivileged, GroupMembership{});
  EXPECT_THAT(find(checks, "sched_fifo")->fix, HasSubstr("install the hilstation package"));
}

TEST(RealtimeChecks, RootWithoutTheCapabilityIsAContainerThatDroppedIt) {
  const auto checks = realtime_checks(SessionNeeds{}, refused_probe(),
                                      RealtimeLimits{.rtprio = 0, .root = true}, kNotInHilstation);
  EXPECT_THAT(find(checks, "sched_fifo")->detail, HasSubstr("no CAP_SYS_NICE, root"));
  EXPECT_THAT(find(checks, "sched_fifo")->fix, HasSubstr("--cap-add=SYS_NICE"));
  EXPECT_THAT(find(checks, "mlockall")->fix, HasSubstr("--cap-add=IPC_LOCK"));
}

TEST(GovernorCheck, WarnsUnlessEveryCpuRunsPerformanceAndIsNotApplicableWithoutCpufreq) {
  EXPECT_EQ(governor_check({{0, "performance"}, {1, "performance"}}).status, CheckStatus::Ok);
  const CheckResult mixed = governor_check({{0, "performance"}, {1, "powersave"}});
  EXPECT_EQ(mixed.status, CheckStatus::Warn);
  EXPECT_THAT(mixed.detail, HasSubstr("performance on 1 of 2 CPUs, powersave on 1 of 2 CPUs"));
  EXPECT_THAT(mixed.fix, HasSubstr("cpupower frequency-set -g performance"));
  EXPECT_EQ(governor_check({}).status, CheckStatus::NotApplicable);
}

DeviceAccess dialout_tty(bool read_write) {
  return DeviceAccess{.path = "/dev/ttyUSB0",
                      .exists = true,
                      .char_device = true,
                      .read_write = read_write,
                      .mode = 0660,
                      .owner = "root",
                      .group = {.group = "dialout", .exists = true}};
}

TEST(DeviceCheck, MissingDeviceFailsWhenNeededWithTheGivenFix) {
  const CheckResult c = device_check("link_device", "link.device",
                                     DeviceAccess{.path = "/dev/ttyUSB7"}, true, "plug the radio");
  EXPECT_EQ(c.status, CheckStatus::Fail);
  EXPECT_EQ(c.detail, "link.device: no such device /dev/ttyUSB7");
  EXPECT_EQ(c.fix, "plug the radio");
  EXPECT_EQ(device_check("x", "x", DeviceAccess{}, false, "").status, CheckStatus::Warn);
}

TEST(DeviceCheck, TtyOfAGroupThatMayReadAndWriteNamesThatGroupsUsermod) {
  const CheckResult c = device_check("link_device", "link.device", dialout_tty(false), true, "");
  EXPECT_EQ(c.status, CheckStatus::Fail);
  EXPECT_EQ(c.fix,
            "/dev/ttyUSB0 is 0660 root:dialout; add yourself to group dialout: "
            "sudo usermod -aG dialout $USER, then log in again");
  EXPECT_EQ(device_check("link_device", "link.device", dialout_tty(true), true, "").status,
            CheckStatus::Ok);
}

TEST(DeviceCheck, TtyOnlyItsOwnerMayOpenNeedsAUdevRule) {
  DeviceAccess device = dialout_tty(false);
  device.mode = 0600;
  device.group.group = "root";
  EXPECT_THAT(device_access_fix(device), HasSubstr("0600 root:root"));
  EXPECT_THAT(device_access_fix(device), HasSubstr("udev rule"));
  EXPECT_THAT(device_access_fix(device), Not(HasSubstr("usermod -aG root")));
}

TEST(DeviceCheck, RegularFileIsNotATty) {
  DeviceAccess file = dialout_tty(true);
  file.char_device = false;
  EXPECT_THAT(device_check("link_device", "link.device", file, true, "").detail,
              HasSubstr("is not a character device"));
}

TEST(SerialPortsCheck, NoPortIsOnlyAWarningWhenTheSessionMayUseOne) {
  EXPECT_EQ(serial_ports_check({}, SessionNeeds{}).status, CheckStatus::NotApplicable);
  EXPECT_EQ(serial_ports_check({}, SessionNeeds{.link = "serial:/dev/ttyUSB0:57600"}).status,
            CheckStatus::Warn);
}

TEST(SerialPortsCheck, ListsEveryPortAndWarnsWithTheFixForOneThisUserCannotOpen) {
  DeviceAccess open_port = dialout_tty(true);
  open_port.path = "/dev/ttyS0";
  const CheckResult c = serial_ports_check({open_port, dialout_tty(false)}, SessionNeeds{});
  EXPECT_EQ(c.status, CheckStatus::Warn);
  EXPECT_EQ(c.detail, "serial ports: /dev/ttyS0 (rw), /dev/ttyUSB0 (no access)");
  EXPECT_THAT(c.fix, HasSubstr("sudo usermod -aG dialout $USER"));
}

TEST(ParseStreamUrl, FindsHostAndPortOfATcpStreamWithTheSchemesDefault) {
  EXPECT_EQ(parse_stream_url("http://127.0.0.1:8080/stream.mjpg"),
            (StreamEndpoint{"http", "127.0.0.1", 8080}));
  EXPECT_EQ(parse_stream_url("rtsp://user:pw@camera.lab/live"),
            (StreamEndpoint{"rtsp", "camera.lab", 554}));
  EXPECT_EQ(parse_stream_url("https://[::1]/x"), (StreamEndpoint{"https", "::1", 443}));
  EXPECT_EQ(parse_stream_url("tcp://camera:5000"), (StreamEndpoint{"tcp", "camera", 5000}));
  EXPECT_EQ(parse_stream_url("tcp://camera"), std::nullopt);       // no default port
  EXPECT_EQ(parse_stream_url("udp://camera:5000"), std::nullopt);  // not a TCP connect
  EXPECT_EQ(parse_stream_url("http://camera:99999/"), std::nullopt);
  EXPECT_EQ(parse_stream_url("http:///stream"), std::nullopt);
  EXPECT_EQ(parse_stream_url("video.avi"), std::nullopt);
}

TEST(DiskCheck, FailsBelowTheFloorAndWarnsBelowTheMargin) {
  EXPECT_EQ(disk_check("runs", kDiskFailBelowBytes - 1).status, CheckStatus::Fail);
  EXPECT_THAT(disk_check("runs", 0).fix, HasSubstr("--out DIR"));
  EXPECT_EQ(disk_check("runs", kDiskFailBelowBytes).status, CheckStatus::Warn);
  EXPECT_EQ(disk_check("runs", kDiskWarnBelowBytes).status, CheckStatus::Ok);
}

TEST(InstalledFilesCheck, IsNotApplicableUntilASessionNamesAFileAndThenFailsWithoutIt) {
  const InstalledFiles firmware{.id = "firmware",
                                .what = "firmware ELFs",
                                .purpose = "board firmware",
                                .searched = {"/usr/share/hilstation/firmware"},
                                .found = {"/usr/share/hilstation/firmware/wheel_board.elf"}};
  const CheckResult none = installed_files_check(firmware, {});
  EXPECT_EQ(none.status, CheckStatus::NotApplicable);
  EXPECT_EQ(none.detail,
            "firmware ELFs: no session in this build uses board firmware (1 found in "
            "/usr/share/hilstation/firmware)");
  EXPECT_EQ(installed_files_check(firmware, {"wheel_board.elf"}).status, CheckStatus::Ok);
  const CheckResult missing = installed_files_check(firmware, {"valve_board.elf"});
  EXPECT_EQ(missing.status, CheckStatus::Fail);
  EXPECT_THAT(missing.detail, HasSubstr("not found: valve_board.elf"));
}

}  // namespace
}  // namespace hilstation::daemon
