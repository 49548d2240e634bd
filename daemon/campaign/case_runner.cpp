// The case supervisor: the child in its own process group and dying with the engine, its end
// seen on a pidfd that the engine polls beside the other cases'.

#include "daemon/campaign/case_runner.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <chrono>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

#include <nlohmann/json.hpp>

#include "daemon/campaign/campaign_case.hpp"

namespace hilstation::daemon {

namespace {

using nlohmann::ordered_json;
constexpr std::size_t kStderrKept = 4096;

void write_file(const std::filesystem::path& file, const std::string& text) {
  const std::filesystem::path partial = file.string() + ".partial";
  {
    std::ofstream out(partial);
    out << text;
    if (!out.flush()) throw std::runtime_error("cannot write " + partial.string());
  }
  std::filesystem::rename(partial, file);  // a reader sees the whole file or none
}

std::string tail_of(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  std::string s = text.str();
  if (s.size() > kStderrKept) s = "..." + s.substr(s.size() - kStderrKept);
  return s;
}

std::string signal_name(int sig) {
  const char* abbrev = sigabbrev_np(sig);
  return abbrev != nullptr ? std::string("SIG") + abbrev : "signal " + std::to_string(sig);
}

ordered_json outcome_json(const CaseOutcome& o) {
  return {{"case", o.index},
          {"status", o.status},
          {"exit_code", o.exit_code ? ordered_json(*o.exit_code) : ordered_json(nullptr)},
          {"signal", o.signal ? ordered_json(*o.signal) : ordered_json(nullptr)},
          {"stderr", o.stderr_text},
          {"wall_s", o.wall_s}};
}

// The child's own process group, so that a terminal's Ctrl-C reaches the engine only (it decides
// what the running cases do), and its death with the engine's (a killed campaign leaves no case
// running that a --resume would race); stdin and stdout empty, stderr into the case's stderr.log.
void become_case_child(const std::filesystem::path& dir, pid_t engine) {
  setpgid(0, 0);
  prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (getppid() != engine) _exit(1);  // the engine died before the line above

  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  const int in = open("/dev/null", O_RDONLY);
  const int out = open("/dev/null", O_WRONLY);
  const int err = open((dir / "stderr.log").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  dup2(in, STDIN_FILENO);
  dup2(out, STDOUT_FILENO);
  dup2(err, STDERR_FILENO);
}

// Forks a case's child and runs `body` in it (which never returns).
template <class Body>
pid_t fork_case_child(const std::filesystem::path& dir, const Body& body) {
  const pid_t engine = getpid();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid > 0) return pid;
  become_case_child(dir, engine);
  body();
  _exit(1);
}

pid_t fork_simulate(const SimulateCall& simulate, const std::filesystem::path& dir) {
  return fork_case_child(dir, [&] {
    int code = 1;
    try {
      code = simulate(dir / "case.toml", dir);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "hilstation: %s\n", e.what());  // as main() words it
    }
    std::fflush(nullptr);
    _exit(code);  // not exit(): the parent's atexit handlers and static objects are not ours
  });
}

pid_t exec_simulate(const std::filesystem::path& simulator, const std::filesystem::path& dir) {
  std::vector<std::string> args{simulator.string(), "simulate", (dir / "case.toml").string(),
                                "--out", dir.string(), "--quiet"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  return fork_case_child(dir, [&] {
    execv(argv[0], argv.data());
    std::fprintf(stderr, "hilstation campaign: cannot run %s: %s\n", argv[0], std::strerror(errno));
    std::fflush(nullptr);
    _exit(127);
  });
}

}  // namespace

std::filesystem::path case_directory(const std::filesystem::path& out_dir, int index) {
  return out_dir / "cases" / case_directory_name(index);
}

CaseRun::CaseRun(const CampaignConfig& campaign, int index, const CaseRunOptions& options)
    : index_(index), dir_(case_directory(options.out_dir, index)) {
  std::filesystem::create_directories(dir_);
  std::filesystem::remove(dir_ / "outcome.json");
  std::filesystem::remove(dir_ / "summary.json");
  const CampaignCase c = campaign_case(campaign, index);
  write_file(dir_ / "case.toml", "# " + campaign.name + " case " + std::to_string(index) +
                                     " (hilstation simulate this file to rerun it)\n" +
                                     rwa_config_toml(case_session(campaign, c)));
  start_ = std::chrono::steady_clock::now();
  deadline_ = start_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                           std::chrono::duration<double>(campaign.case_timeout_s));
  pid_ = options.simulator.empty() ? fork_simulate(options.simulate, dir_)
                                   : exec_simulate(options.simulator, dir_);
  // glibc 2.36's <sys/pidfd.h> declares pidfd_open without C linkage for C++: the system call.
  pidfd_ = static_cast<int>(syscall(SYS_pidfd_open, pid_, 0));
  if (pidfd_ < 0) {
    const int error = errno;
    kill(pid_, SIGKILL);
    reap();
    throw std::runtime_error(std::string("pidfd_open: ") + std::strerror(error));
  }
}

CaseRun::~CaseRun() {
  if (pid_ > 0) {
    kill(pid_, SIGKILL);
    (void)reap();
  }
  if (pidfd_ >= 0) close(pidfd_);
}

int CaseRun::reap() {
  int status = 0;
  while (waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
  }
  pid_ = -1;
  return status;
}

CaseOutcome CaseRun::finish(bool timed_out) {
  if (timed_out) kill(pid_, SIGKILL);
  const int status = reap();
  CaseOutcome o;
  o.index = index_;
  o.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  o.stderr_text = tail_of(dir_ / "stderr.log");
  if (timed_out) {
    o.status = "timeout";
  } else if (WIFSIGNALED(status)) {
    o.status = "crashed";
    o.signal = signal_name(WTERMSIG(status));
  } else {
    o.exit_code = WEXITSTATUS(status);
    // 0: ran to its end; 2: ended by a safe stop, which the pass criteria judge.
    const bool summary = std::filesystem::exists(dir_ / "summary.json");
    o.status = summary && (*o.exit_code == 0 || *o.exit_code == 2) ? "ok" : "failed";
  }
  if (o.stderr_text.empty()) std::filesystem::remove(dir_ / "stderr.log");
  write_file(dir_ / "outcome.json", outcome_json(o).dump(2) + "\n");
  return o;
}

std::optional<CaseOutcome> read_case_outcome(const std::filesystem::path& case_dir) {
  std::ifstream in(case_dir / "outcome.json");
  if (!in) return std::nullopt;
  const auto j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return std::nullopt;  // torn by a killed writer: rerun
  CaseOutcome o;
  o.index = j.value("case", -1);
  o.status = j.value("status", "");
  if (j.contains("exit_code") && j["exit_code"].is_number_integer()) o.exit_code = j["exit_code"].get<int>();
  if (j.contains("signal") && j["signal"].is_string()) o.signal = j["signal"].get<std::string>();
  o.stderr_text = j.value("stderr", "");
  o.wall_s = j.value("wall_s", 0.0);
  return o;
}

}  // namespace hilstation::daemon
