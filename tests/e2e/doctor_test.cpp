// `hilstation doctor` as a real process, on this PC: what it says must be what is true here.
//
// Measured on the CI container (root, CapEff 000001fffeffffff, RLIMIT_RTPRIO 0, RLIMIT_MEMLOCK
// 8 MiB, no cpufreq): root holds CAP_SYS_NICE and CAP_IPC_LOCK, so `chrt -f 80` and mlockall are
// granted despite the zero rlimits, and a runnable config exits 0. The same binary run as user
// nobody (setpriv drops every capability) with the rlimits of a Debian login (rtprio 0, memlock
// 8 MiB) is refused both and must say so. The tests compare the doctor's verdict with their own
// measurement (a throwaway SCHED_FIFO thread) rather than assume a particular machine.

#include <arpa/inet.h>
#include <fcntl.h>
#include <grp.h>
#include <netinet/in.h>
#include <pthread.h>
#include <pty.h>
#include <sched.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "support/scratch_dir.hpp"
#include "support/shell_command.hpp"

namespace {

namespace fs = std::filesystem;
using hilstation::test::run_shell;
using hilstation::test::ScratchDir;
using ::testing::HasSubstr;

const std::string kRunnableConfig =
    std::string(HILSTATION_SOURCE_DIR) + "/config/rwa_orthogonal3.toml";

// An unprivileged user as a Debian login has one: no capabilities, no supplementary groups, the
// default rlimits (RLIMIT_RTPRIO 0, RLIMIT_MEMLOCK 8 MiB).
const std::string kAsNobody =
    "prlimit --rtprio=0 --memlock=8388608 setpriv --reuid=65534 --regid=65534 --clear-groups ";

struct Doctor {
  int exit_code = -1;
  std::string text{};
  nlohmann::json json{};

  // The first check with this id (the checklist has one of each).
  const nlohmann::json& check(const std::string& id) const {
    for (const auto& c : json["checks"]) {
      if (c["id"] == id) return c;
    }
    static const nlohmann::json none = {{"status", "missing"}, {"detail", ""}, {"fix", ""}};
    ADD_FAILURE() << "no check " << id << " in " << text;
    return none;
  }
};

// Runs `doctor ARGS --json` from `dir` (the disk check looks at its runs/), prefixed by `as`.
Doctor doctor(const fs::path& dir, const std::string& args, const std::string& as = "") {
  Doctor d;
  d.text = run_shell(
      "cd '" + dir.string() + "' && " + as + HILSTATION_BINARY + " doctor " + args + " --json",
      &d.exit_code);
  d.json = nlohmann::json::parse(d.text, nullptr, false);
  EXPECT_FALSE(d.json.is_discarded()) << d.text;
  return d;
}

// Whether this test process may run a thread at SCHED_FIFO `priority`: the truth the doctor's
// verdict must match.
bool sched_fifo_allowed(int priority) {
  bool allowed = false;
  std::thread([&] {
    sched_param param{};
    param.sched_priority = priority;
    allowed = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param) == 0;
  }).join();
  return allowed;
}

// A scratch directory user nobody may enter and read (mkdtemp makes it 0700).
void open_to_everyone(const ScratchDir& dir) {
  fs::permissions(dir.path(), fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                                  fs::perms::others_read | fs::perms::others_exec);
}

TEST(Doctor, RunnableConfigPassesExactlyWhenThisUserMayRunRealTime) {
  ScratchDir dir("hilstation-doctor");
  const Doctor d = doctor(dir.path(), kRunnableConfig);
  const bool fifo = sched_fifo_allowed(80);
  EXPECT_EQ(d.check("config")["status"], "ok");
  EXPECT_EQ(d.check("sched_fifo")["status"], fifo ? "ok" : "FAIL") << d.text;
  EXPECT_EQ(d.check("link_device")["status"], "n/a");
  EXPECT_THAT(d.check("link_device")["detail"].get<std::string>(), HasSubstr("emulator"));
  EXPECT_EQ(d.check("firmware")["status"], "n/a");
  EXPECT_EQ(d.json["ready"], d.exit_code == 0);
  if (fifo && d.check("mlockall")["status"] == "ok") {
    EXPECT_EQ(d.exit_code, 0) << d.text;  // root in CI: every check passes
  } else {
    EXPECT_EQ(d.exit_code, 1) << d.text;
  }
}

TEST(Doctor, MissingPortFailsAndNamesTheFix) {
  ScratchDir dir("hilstation-doctor");
  const fs::path config =
      dir.write("radio.toml", "[link]\ndevice = \"serial:/dev/ttyHILSTATION9:57600\"\n");
  int exit_code = -1;
  const std::string text = run_shell(
      "cd '" + dir.path().string() + "' && " HILSTATION_BINARY " doctor " + config.string(),
      &exit_code);
  EXPECT_EQ(exit_code, 1) << text;
  EXPECT_THAT(text, HasSubstr("FAIL  link.device: no such device /dev/ttyHILSTATION9\n"
                              "      fix: plug the radio, check `hilstation ports`, or use "
                              "--emulate\n"));
  EXPECT_THAT(text, HasSubstr("not ready: "));
}

TEST(Doctor, MalformedConfigFailsWithTheLoadersFileAndLine) {
  ScratchDir dir("hilstation-doctor");
  const fs::path config = dir.write("bad.toml", "[loop]\nrate_hz = \"fast\"\n[lnk]\n");
  const Doctor d = doctor(dir.path(), config.string());
  EXPECT_EQ(d.exit_code, 1);
  EXPECT_EQ(d.check("config")["status"], "FAIL");
  const std::string fix = d.check("config")["fix"];
  EXPECT_THAT(fix, HasSubstr(config.string() + ":2: loop.rate_hz must be a number"));
  EXPECT_THAT(fix, HasSubstr(config.string() + ":3: unknown table [lnk]"));
  // The PC is still checked, for the default session.
  EXPECT_NE(d.check("sched_fifo")["status"], "missing");
}

TEST(Doctor, UnprivilegedUserIsRefusedSchedFifoAndToldHowToGetIt) {
  if (geteuid() != 0) GTEST_SKIP() << "needs root to run the doctor as user nobody (setpriv)";
  ScratchDir dir("hilstation-doctor");
  open_to_everyone(dir);
  const Doctor d = doctor(dir.path(), kRunnableConfig, kAsNobody);
  EXPECT_EQ(d.exit_code, 1) << d.text;
  const auto& fifo = d.check("sched_fifo");
  EXPECT_EQ(fifo["status"], "FAIL");
  EXPECT_THAT(fifo["detail"].get<std::string>(), HasSubstr("RLIMIT_RTPRIO 0, no CAP_SYS_NICE"));
  EXPECT_THAT(fifo["fix"].get<std::string>(), HasSubstr("sudo usermod -aG hilstation $USER"));
#if !defined(__SANITIZE_ADDRESS__)
  // AddressSanitizer intercepts mlockall and returns 0 without locking anything, so under ASan
  // the probe cannot be refused; the plain suite holds this.
  EXPECT_EQ(d.check("mlockall")["status"], "FAIL");
#endif
  EXPECT_EQ(d.check("timer_slack")["status"], "ok");  // needs no privilege
}

TEST(Doctor, TtyOfGroupDialoutNamesTheGroupToJoin) {
  if (geteuid() != 0) GTEST_SKIP() << "needs root to chown a pty and to run as user nobody";
  const group* dialout = getgrnam("dialout");
  if (dialout == nullptr) GTEST_SKIP() << "no group dialout on this system";
  int master = -1;
  int slave = -1;
  char name[64] = {};
  ASSERT_EQ(openpty(&master, &slave, name, nullptr, nullptr), 0);
  ASSERT_EQ(chown(name, 0, dialout->gr_gid), 0);
  ASSERT_EQ(chmod(name, 0660), 0);  // what a udev rule gives a USB radio

  ScratchDir dir("hilstation-doctor");
  open_to_everyone(dir);
  const fs::path config = dir.write("pty.toml", "[link]\ndevice = \"pty:" + std::string(name) +
                                                    "\"\n[loop]\nrealtime_priority = 0\n");
  fs::permissions(config, fs::perms::others_read, fs::perm_options::add);
  const Doctor as_root = doctor(dir.path(), config.string());
  const Doctor as_nobody = doctor(dir.path(), config.string(), kAsNobody);
  close(slave);
  close(master);

  EXPECT_EQ(as_root.check("link_device")["status"], "ok") << as_root.text;
  EXPECT_EQ(as_nobody.exit_code, 1);
  EXPECT_EQ(as_nobody.check("link_device")["status"], "FAIL");
  EXPECT_EQ(as_nobody.check("link_device")["fix"],
            std::string(name) +
                " is 0660 root:dialout; add yourself to group dialout: sudo "
                "usermod -aG dialout $USER, then log in again");
  EXPECT_EQ(as_nobody.check("sched_fifo")["status"], "n/a");  // realtime_priority = 0
}

// A TCP listener on 127.0.0.1 (an ephemeral port): what a network camera's stream port looks like
// to a connect.
class Listener {
 public:
  Listener() {
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t length = sizeof address;
    EXPECT_EQ(bind(fd_, reinterpret_cast<sockaddr*>(&address), length), 0);
    EXPECT_EQ(listen(fd_, 4), 0);
    EXPECT_EQ(getsockname(fd_, reinterpret_cast<sockaddr*>(&address), &length), 0);
    port_ = ntohs(address.sin_port);
  }
  ~Listener() { close(fd_); }
  Listener(const Listener&) = delete;
  Listener& operator=(const Listener&) = delete;
  int port() const { return port_; }

 private:
  int fd_ = socket(AF_INET, SOCK_STREAM, 0);
  int port_ = 0;
};

std::string safe_with_camera(const std::string& source) {
  return "[session]\nkind = \"safe\"\n[camera]\nsource = \"" + source + "\"\n";
}

TEST(Doctor, SafeCameraUrlIsProbedWithATcpConnectAndADeviceMustExist) {
  ScratchDir dir("hilstation-doctor");
  int closed_port = 0;
  {
    const Listener camera;
    const std::string url = "http://127.0.0.1:" + std::to_string(camera.port()) + "/stream.mjpg";
    const Doctor up = doctor(dir.path(), dir.write("up.toml", safe_with_camera(url)).string());
    EXPECT_EQ(up.check("camera")["status"], "ok") << up.text;
    EXPECT_THAT(up.check("camera")["detail"].get<std::string>(), HasSubstr("connects"));
    closed_port = camera.port();
  }
  const std::string url = "http://127.0.0.1:" + std::to_string(closed_port) + "/stream.mjpg";
  const Doctor down = doctor(dir.path(), dir.write("down.toml", safe_with_camera(url)).string());
  EXPECT_EQ(down.exit_code, 1);
  EXPECT_EQ(down.check("camera")["status"], "FAIL");
  EXPECT_THAT(down.check("camera")["detail"].get<std::string>(), HasSubstr("refused"));

  const Doctor missing =
      doctor(dir.path(), dir.write("video.toml", safe_with_camera("7")).string());
  EXPECT_EQ(missing.check("camera")["detail"], "camera.source: no such device /dev/video7");
  EXPECT_THAT(missing.check("camera")["fix"].get<std::string>(), HasSubstr("plug the camera"));
}

}  // namespace
