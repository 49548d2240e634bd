#include "daemon/campaign/slurm_engine.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <fmt/format.h>

#include "daemon/campaign/campaign_progress.hpp"
#include "daemon/campaign/case_runner.hpp"

extern char** environ;

namespace hilstation::daemon {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

constexpr auto kPollPeriod = 2s;
// A Slurm command that takes longer than this is stuck (slurmctld answers within its
// MessageTimeout, 10 s by default, and clients retry a few times).
constexpr auto kToolTimeout = 60s;
// Queue time the follower allows on top of every task using its whole time limit in turn.
constexpr auto kQueueGrace = 5min;

std::string shell_quote(const std::string& text) {
  std::string quoted = "'";
  for (const char c : text) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

bool has_whitespace(const std::string& text) {
  return std::any_of(text.begin(), text.end(),
                     [](unsigned char c) { return std::isspace(c) != 0; });
}

std::string range_text(const CaseRange& range) {
  return range.first == range.last ? std::to_string(range.first)
                                   : fmt::format("{}-{}", range.first, range.last);
}

struct ToolResult {
  int exit_code = -1;  // -1: killed by a signal or by the timeout
  std::string out;
  std::string err;
  bool timed_out = false;
};

// Runs a Slurm client command without a shell, stdin from /dev/null, and collects both outputs.
ToolResult run_tool(const std::vector<std::string>& argv) {
  int out_pipe[2];
  int err_pipe[2];
  if (pipe2(out_pipe, O_CLOEXEC) != 0)
    throw std::runtime_error("pipe: " + std::string(std::strerror(errno)));
  if (pipe2(err_pipe, O_CLOEXEC) != 0) {
    close(out_pipe[0]);
    close(out_pipe[1]);
    throw std::runtime_error("pipe: " + std::string(std::strerror(errno)));
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, out_pipe[1], STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, err_pipe[1], STDERR_FILENO);
  std::vector<char*> args;
  for (const auto& arg : argv) args.push_back(const_cast<char*>(arg.c_str()));
  args.push_back(nullptr);
  pid_t pid = -1;
  const int spawned = posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(out_pipe[1]);
  close(err_pipe[1]);
  if (spawned != 0) {
    close(out_pipe[0]);
    close(err_pipe[0]);
    throw std::runtime_error(fmt::format("cannot run {}: {}", argv[0], std::strerror(spawned)));
  }

  ToolResult result;
  pollfd fds[2] = {{out_pipe[0], POLLIN, 0}, {err_pipe[0], POLLIN, 0}};
  std::string* sinks[2] = {&result.out, &result.err};
  const auto deadline = Clock::now() + kToolTimeout;
  int open_fds = 2;
  while (open_fds > 0) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
    if (left <= 0ms) {
      kill(pid, SIGKILL);
      result.timed_out = true;
      break;
    }
    // A stop signal interrupts poll (EINTR); the caller decides after the tool has ended.
    if (poll(fds, 2, static_cast<int>(left.count())) < 0) continue;
    for (int i = 0; i < 2; ++i) {
      if (fds[i].fd < 0 || fds[i].revents == 0) continue;
      char buffer[4096];
      const ssize_t n = read(fds[i].fd, buffer, sizeof buffer);
      if (n > 0) {
        sinks[i]->append(buffer, static_cast<std::size_t>(n));
      } else if (n == 0 || errno != EINTR) {
        close(fds[i].fd);
        fds[i].fd = -1;
        --open_fds;
      }
    }
  }
  for (const auto& fd : fds) {
    if (fd.fd >= 0) close(fd.fd);
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

std::string trimmed(std::string text) {
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back())) != 0)
    text.pop_back();
  return text;
}

// What a failed Slurm command said, for an error message.
std::string tool_failure(const std::vector<std::string>& argv, const ToolResult& result) {
  std::string command;
  for (const auto& arg : argv) command += (command.empty() ? "" : " ") + arg;
  if (result.timed_out) {
    return fmt::format("{} did not answer within {} s", command, kToolTimeout.count());
  }
  const std::string said = trimmed(result.err.empty() ? result.out : result.err);
  return fmt::format("{} failed (exit {}){}{}", command, result.exit_code, said.empty() ? "" : ": ",
                     said);
}

void require_slurm_commands() {
  std::vector<std::string> missing;
  for (const char* tool : {"sbatch", "squeue", "scontrol", "scancel"}) {
    bool found = false;
    const char* path = std::getenv("PATH");
    std::istringstream dirs(path != nullptr ? path : "");
    for (std::string dir; !found && std::getline(dirs, dir, ':');) {
      found = !dir.empty() && access((fs::path(dir) / tool).c_str(), X_OK) == 0;
    }
    if (!found) missing.emplace_back(tool);
  }
  if (missing.empty()) return;
  std::string list;
  for (const auto& tool : missing) list += (list.empty() ? "" : ", ") + tool;
  throw std::runtime_error(
      "--engine slurm needs the Slurm client commands on PATH, and " + list +
      (missing.size() == 1 ? " is" : " are") +
      " not there (on a cluster: load Slurm's module; on Debian: apt install slurm-client)");
}

// The cluster's MaxArraySize (array indices must stay below it), from scontrol show config.
int max_array_size() {
  const std::vector<std::string> argv = {"scontrol", "show", "config"};
  const ToolResult result = run_tool(argv);
  if (result.exit_code != 0) {
    throw std::runtime_error(tool_failure(argv, result) +
                             " (is slurmctld up, and SLURM_CONF right?)");
  }
  std::istringstream lines(result.out);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("MaxArraySize", 0) != 0) continue;
    const auto equals = line.find('=');
    if (equals == std::string::npos) break;
    int value = 0;
    const std::string number = line.substr(line.find_first_not_of(' ', equals + 1));
    if (std::from_chars(number.data(), number.data() + number.size(), value).ec == std::errc())
      return value;
  }
  return 1001;  // Slurm's default, when this version does not print it
}

// cases_per_task as configured, or raised so that the array fits the cluster's MaxArraySize.
int chunk_for_cluster(const SlurmCampaign& run, int max_tasks) {
  const int cases = static_cast<int>(run.cases.size());
  return std::max(run.campaign->slurm.cases_per_task, (cases + max_tasks - 1) / max_tasks);
}

std::string chunk_text(const std::vector<CaseRange>& chunk) {
  std::string text;
  for (const auto& range : chunk) text += (text.empty() ? "" : " ") + range_text(range);
  return text;
}

std::string format_duration(std::chrono::seconds duration) {
  const long s = static_cast<long>(duration.count());
  return s >= 3600 ? fmt::format("{}:{:02d}:{:02d}", s / 3600, s / 60 % 60, s % 60)
                   : fmt::format("{}:{:02d}", s / 60, s % 60);
}

// The cases' outcome.json files, read once each as they appear.
class OutcomeCounter {
 public:
  OutcomeCounter(const fs::path& out_dir, const std::vector<int>& cases)
      : out_dir_(out_dir), pending_(cases) {}

  void update() {
    std::vector<int> still;
    for (const int index : pending_) {
      const auto status = read_status(index);
      if (!status) {
        still.push_back(index);
      } else if (*status != "ok") {
        ++failed_;
      }
    }
    done_ += pending_.size() - still.size();
    pending_ = std::move(still);
  }

  std::size_t done() const { return done_; }
  std::size_t failed() const { return failed_; }
  const std::vector<int>& missing() const { return pending_; }

 private:
  // Empty while the case has not run (its outcome.json is written last, atomically).
  std::optional<std::string> read_status(int index) const {
    const auto outcome = read_case_outcome(case_directory(out_dir_, index));
    if (!outcome) return std::nullopt;
    return outcome->status;
  }

  fs::path out_dir_;
  std::vector<int> pending_;
  std::size_t done_ = 0;
  std::size_t failed_ = 0;
};

// The array's tasks as squeue lists them (one line per task with -r).
struct QueueState {
  bool listed = false;  // false: the job has left the queue (ended, or purged after MinJobAge)
  int running = 0;
  int pending = 0;
  std::string pending_reason;  // why the first pending task waits (Resources, Priority, ...)
};

std::optional<QueueState> queue_state(const std::string& job_id, std::string& error) {
  const std::vector<std::string> argv = {"squeue", "-h", "-r", "-j", job_id, "-o", "%T|%r"};
  const ToolResult result = run_tool(argv);
  QueueState state;
  if (result.exit_code != 0) {
    // slurmctld forgets an ended job after MinJobAge; squeue then calls its id invalid.
    if (result.err.find("Invalid job id") != std::string::npos) return state;
    error = tool_failure(argv, result);
    return std::nullopt;
  }
  std::istringstream lines(result.out);
  for (std::string line; std::getline(lines, line);) {
    const auto bar = line.find('|');
    const std::string job_state = line.substr(0, bar);
    if (job_state.empty()) continue;
    state.listed = true;
    if (job_state == "PENDING") {
      if (state.pending++ == 0 && bar != std::string::npos)
        state.pending_reason = line.substr(bar + 1);
    } else {
      ++state.running;  // RUNNING, COMPLETING, CONFIGURING, SUSPENDED: not over yet
    }
  }
  return state;
}

// How each ended task ended, by array index, while slurmctld still holds the job record.
std::map<int, std::string> task_endings(const std::string& job_id) {
  std::map<int, std::string> endings;
  const ToolResult result = run_tool({"scontrol", "-o", "show", "job", job_id});
  if (result.exit_code != 0) return endings;
  std::istringstream lines(result.out);
  for (std::string line; std::getline(lines, line);) {
    std::map<std::string, std::string> fields;
    std::istringstream tokens(line);
    for (std::string token; tokens >> token;) {
      const auto equals = token.find('=');
      if (equals != std::string::npos) fields[token.substr(0, equals)] = token.substr(equals + 1);
    }
    int task = -1;
    const std::string& id = fields["ArrayTaskId"];
    if (std::from_chars(id.data(), id.data() + id.size(), task).ec != std::errc()) continue;
    std::string ending = fields["JobState"];
    if (!fields["ExitCode"].empty()) ending += " (exit " + fields["ExitCode"] + ")";
    if (!fields["Reason"].empty() && fields["Reason"] != "None") ending += ", " + fields["Reason"];
    endings[task] = ending;
  }
  return endings;
}

// squeue's reasons for a pending job that waiting does not cure: the job asks for what its
// partition, account or QOS does not allow.
bool never_starts(const std::string& reason) {
  for (const char* hopeless :
       {"PartitionTimeLimit", "BadConstraints", "InvalidAccount", "InvalidQOS"}) {
    if (reason == hopeless) return true;
  }
  return false;
}

// What the queue holds, for the progress line: "3 tasks running, 5 pending (Priority)".
std::string queue_note(const QueueState& queue) {
  std::string note = fmt::format("{} tasks running, {} pending", queue.running, queue.pending);
  if (queue.running == 0 && queue.pending > 0 && !queue.pending_reason.empty() &&
      queue.pending_reason != "None") {
    note += " (" + queue.pending_reason + ")";
  }
  return note;
}

// Waits one poll period, or less when a stop is requested.
bool sleep_unless_stopped(const std::atomic<bool>& stop) {
  const auto until = Clock::now() + kPollPeriod;
  while (Clock::now() < until) {
    if (stop) return false;
    std::this_thread::sleep_for(100ms);
  }
  return !stop;
}

std::string submit(const fs::path& script) {
  const std::vector<std::string> argv = {"sbatch", "--parsable", script.string()};
  const ToolResult result = run_tool(argv);
  if (result.exit_code != 0)
    throw std::runtime_error("Slurm refused the job: " + tool_failure(argv, result));
  // --parsable prints "JOBID" or "JOBID;CLUSTER".
  std::string job_id = trimmed(result.out);
  job_id = job_id.substr(0, job_id.find(';'));
  if (job_id.empty() || !std::all_of(job_id.begin(), job_id.end(), [](char c) {
        return std::isdigit(static_cast<unsigned char>(c)) != 0;
      })) {
    throw std::runtime_error("sbatch --parsable printed no job id: \"" + trimmed(result.out) +
                             "\"");
  }
  return job_id;
}

// A case ends by case_timeout_s at the latest, so a task ends within cases x case_timeout_s
// unless Slurm's time limit comes first, and then its unfinished cases record nothing.
void warn_if_tasks_may_outlast_their_limit(const SlurmCampaign& run, int cases_per_task) {
  const SlurmOptions& o = run.campaign->slurm;
  const double task_worst_s = cases_per_task * run.campaign->case_timeout_s;
  if (task_worst_s <= static_cast<double>(parse_slurm_time_limit(o.time_limit).count())) return;
  std::fprintf(stderr,
               "slurm: warning: a task's %d cases may take %d x case_timeout_s = %.0f s, more than "
               "time_limit %s: Slurm would end the task before its cases record their outcome\n",
               cases_per_task, cases_per_task, task_worst_s, o.time_limit.c_str());
}

// On a terminal the progress line is still open: a message starts on a line of its own.
void say(const std::string& text) {
  std::fprintf(stderr, "%s%s\n", isatty(STDERR_FILENO) == 1 ? "\n" : "", text.c_str());
}

void report_missing(const SlurmCampaign& run, int cases_per_task, const std::string& job_id,
                    const std::vector<int>& missing) {
  const std::map<int, std::string> endings = task_endings(job_id);
  const auto chunks = slurm_task_chunks(run.cases, cases_per_task);
  say(fmt::format(
      "slurm: {} of {} cases have no outcome: their task ended before writing it. Read the task's "
      "log, raise time_limit or lower cases_per_task in [slurm] if it ran out of time, then rerun "
      "with --resume to run only these:",
      missing.size(), run.cases.size()));
  // Task i holds the entries [i*c, i*c+c-1] of the case list; `missing` is ascending too.
  std::map<int, std::vector<int>> lost_by_task;
  std::size_t position = 0;
  for (const int index : missing) {
    while (run.cases[position] != index) ++position;
    lost_by_task[static_cast<int>(position) / cases_per_task].push_back(index);
  }
  for (const auto& [task, lost] : lost_by_task) {
    std::string cases;
    for (const int index : lost) cases += (cases.empty() ? "" : " ") + std::to_string(index);
    const auto ending = endings.find(task);
    std::fprintf(
        stderr, "  task %d (cases %s): %s; no outcome for case%s %s; log %s\n", task,
        chunk_text(chunks[static_cast<std::size_t>(task)]).c_str(),
        ending != endings.end() ? ending->second.c_str() : "ended (Slurm no longer lists it)",
        lost.size() == 1 ? "" : "s", cases.c_str(),
        (run.out_dir / "slurm" / fmt::format("{}_{}.out", job_id, task)).c_str());
  }
}

void validate(const SlurmCampaign& run) {
  const SlurmOptions& o = run.campaign->slurm;
  if (run.cases.empty()) throw std::invalid_argument("the Slurm engine got no cases to run");
  if (!std::is_sorted(run.cases.begin(), run.cases.end()) ||
      std::adjacent_find(run.cases.begin(), run.cases.end()) != run.cases.end()) {
    throw std::invalid_argument("the Slurm engine's case indices must be ascending and distinct");
  }
  if (o.cases_per_task < 1)
    throw std::invalid_argument("[slurm] cases_per_task must be at least 1");
  if (o.max_parallel < 0) {
    throw std::invalid_argument("[slurm] max_parallel must be 0 (the --jobs value) or more");
  }
  if (o.max_parallel == 0 && run.jobs < 1) throw std::invalid_argument("--jobs must be at least 1");
  parse_slurm_time_limit(o.time_limit);
  if (const std::string out = fs::absolute(run.out_dir).string(); has_whitespace(out)) {
    throw std::invalid_argument(
        "--engine slurm needs an --out folder without whitespace: sbatch "
        "splits #SBATCH --output at spaces (" +
        out + ")");
  }
  for (const auto& option : o.sbatch_options) {
    if (option.find('\n') != std::string::npos || option.rfind('-', 0) != 0) {
      throw std::invalid_argument(
          "[slurm] sbatch_options holds one sbatch option per entry, "
          "starting with - (\"--mem=2G\"): \"" +
          option + "\"");
    }
  }
}

std::string job_script(const SlurmCampaign& run, int cases_per_task) {
  validate(run);
  const SlurmOptions& o = run.campaign->slurm;
  const auto chunks = slurm_task_chunks(run.cases, cases_per_task);
  const bool consecutive =
      run.cases.back() - run.cases.front() + 1 == static_cast<int>(run.cases.size());
  // The task reads the same file and count as this process, on a node that shares no working
  // folder with it.
  const fs::path file = fs::absolute(run.campaign->source);
  const fs::path out = fs::absolute(run.out_dir);
  std::string name = "hilstation-" + run.campaign->name;
  std::replace_if(
      name.begin(), name.end(), [](unsigned char c) { return std::isspace(c) != 0; }, '_');
  // In --output, % starts one of Slurm's patterns (%A job, %a task); %% is a plain %.
  std::string out_pattern;
  for (const char c : out.string()) out_pattern += c == '%' ? std::string("%%") : std::string(1, c);
  const int parallel = o.max_parallel > 0 ? o.max_parallel : run.jobs;

  std::string script = "#!/bin/bash\n";
  script += fmt::format(
      "# Campaign {}: {} cases as a Slurm job array of {} tasks, up to {} cases each.\n"
      "# Written by `hilstation campaign --engine slurm` (docs/operator-guide.md).\n",
      run.campaign->name, run.cases.size(), chunks.size(), cases_per_task);
  script += "#SBATCH --job-name=" + name + "\n";
  script += fmt::format("#SBATCH --array=0-{}%{}\n", chunks.size() - 1, parallel);
  script += "#SBATCH --output=" + out_pattern + "/slurm/%A_%a.out\n";
  script += "#SBATCH --chdir=" + out_pattern + "\n";
  script += "#SBATCH --time=" + o.time_limit + "\n";
  // A case is one single-threaded simulate: the chunk's cases run one after another.
  script += "#SBATCH --ntasks=1\n#SBATCH --cpus-per-task=1\n";
  if (!o.partition.empty()) script += "#SBATCH --partition=" + o.partition + "\n";
  if (!o.account.empty()) script += "#SBATCH --account=" + o.account + "\n";
  for (const auto& option : o.sbatch_options) script += "#SBATCH " + option + "\n";
  if (!o.setup.empty()) {
    script += "\n# [slurm] setup\n";
    for (const auto& line : o.setup) script += line + "\n";
  }
  script += "\n";
  const std::string simulator =
      run.simulator.empty() ? ""
                            : " --simulator " + shell_quote(fs::absolute(run.simulator).string());
  const std::string command =
      fmt::format("{} campaign {} --out {} --cases {}{} --case",
                  shell_quote(fs::absolute(run.hilstation).string()), shell_quote(file.string()),
                  shell_quote(out.string()), run.campaign->cases, simulator);
  if (consecutive) {
    const int first = run.cases.front();
    const int last = run.cases.back();
    const int span = cases_per_task - 1;
    script += fmt::format("first=$(({} + SLURM_ARRAY_TASK_ID * {}))\n", first, cases_per_task);
    script += fmt::format("last=$((first + {} < {} ? first + {} : {}))\n", span, last, span, last);
    script += "exec " + command + " \"$first-$last\"\n";
  } else {
    script +=
        "# The cases to run have gaps (--resume): each task's ranges, by task index.\nchunks=(\n";
    for (const auto& chunk : chunks) script += "  \"" + chunk_text(chunk) + "\"\n";
    script += ")\nstatus=0\nfor cases in ${chunks[SLURM_ARRAY_TASK_ID]}; do\n";
    script += "  " + command + " \"$cases\" || status=$?\ndone\nexit $status\n";
  }
  return script;
}

}  // namespace

std::vector<std::vector<CaseRange>> slurm_task_chunks(const std::vector<int>& cases,
                                                      int cases_per_task) {
  std::vector<std::vector<CaseRange>> chunks;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    if (i % static_cast<std::size_t>(cases_per_task) == 0) chunks.emplace_back();
    auto& chunk = chunks.back();
    if (!chunk.empty() && cases[i] == chunk.back().last + 1) {
      chunk.back().last = cases[i];
    } else {
      chunk.push_back({cases[i], cases[i]});
    }
  }
  return chunks;
}

std::chrono::seconds parse_slurm_time_limit(const std::string& text) {
  const auto bad = [&] {
    return std::invalid_argument(
        "[slurm] time_limit \"" + text +
        "\" is not a finite Slurm time (MM, MM:SS, HH:MM:SS, D-HH, D-HH:MM or D-HH:MM:SS)");
  };
  std::vector<long> numbers;
  long days = 0;
  std::string rest = text;
  const auto dash = text.find('-');
  const auto parse_number = [&](const std::string& part) {
    long value = 0;
    const auto [end, ec] = std::from_chars(part.data(), part.data() + part.size(), value);
    if (part.empty() || ec != std::errc() || end != part.data() + part.size() || value < 0)
      throw bad();
    return value;
  };
  if (dash != std::string::npos) {
    days = parse_number(text.substr(0, dash));
    rest = text.substr(dash + 1);
  }
  std::istringstream parts(rest);
  for (std::string part; std::getline(parts, part, ':');) numbers.push_back(parse_number(part));
  if (numbers.empty() || numbers.size() > 3 || (!rest.empty() && rest.back() == ':')) throw bad();
  long seconds = 0;
  if (dash != std::string::npos) {  // D-HH[:MM[:SS]]
    const long scale[] = {3600, 60, 1};
    for (std::size_t i = 0; i < numbers.size(); ++i) seconds += numbers[i] * scale[i];
    seconds += days * 86400;
  } else if (numbers.size() == 1) {  // MM
    seconds = numbers[0] * 60;
  } else if (numbers.size() == 2) {  // MM:SS
    seconds = numbers[0] * 60 + numbers[1];
  } else {  // HH:MM:SS
    seconds = numbers[0] * 3600 + numbers[1] * 60 + numbers[2];
  }
  if (seconds <= 0) throw bad();
  return std::chrono::seconds(seconds);
}

std::string slurm_job_script(const SlurmCampaign& run) {
  return job_script(run, run.campaign->slurm.cases_per_task);
}

void check_slurm_submission(const SlurmCampaign& run) {
  if (run.cases.empty()) return;
  validate(run);
  require_slurm_commands();
  const int cases_per_task = chunk_for_cluster(run, max_array_size());
  // sbatch --test-only asks slurmctld whether it would take the job (partition, account, time
  // limit against the partition's) without submitting it.
  std::string pattern = (fs::temp_directory_path() / "hilstation-campaign-XXXXXX.sbatch").string();
  const int fd = mkstemps(pattern.data(), 7);
  if (fd < 0) throw std::runtime_error("cannot create " + pattern + ": " + std::strerror(errno));
  close(fd);
  std::ofstream(pattern) << job_script(run, cases_per_task);
  const std::vector<std::string> argv = {"sbatch", "--test-only", pattern};
  const ToolResult result = run_tool(argv);
  fs::remove(pattern);
  if (result.exit_code != 0)
    throw std::runtime_error("Slurm would refuse the job: " + tool_failure(argv, result));
}

int run_slurm_campaign(const SlurmCampaign& run, const std::atomic<bool>& stop) {
  if (run.cases.empty()) {  // --resume of a campaign whose cases all ran
    std::fprintf(stderr, "slurm: no case left to run, nothing submitted\n");
    return 0;
  }
  if (run.dry_run) {
    std::fputs(slurm_job_script(run).c_str(), stdout);
    warn_if_tasks_may_outlast_their_limit(run, run.campaign->slurm.cases_per_task);
    return 0;
  }
  validate(run);
  require_slurm_commands();
  const int max_tasks = max_array_size();
  const int cases_per_task = chunk_for_cluster(run, max_tasks);
  const SlurmOptions& o = run.campaign->slurm;
  if (cases_per_task != o.cases_per_task) {
    std::fprintf(stderr,
                 "slurm: cases_per_task raised from %d to %d: the cluster's MaxArraySize allows "
                 "%d tasks in one array\n",
                 o.cases_per_task, cases_per_task, max_tasks);
  }
  warn_if_tasks_may_outlast_their_limit(run, cases_per_task);
  const std::size_t tasks = slurm_task_chunks(run.cases, cases_per_task).size();
  const fs::path slurm_dir = fs::absolute(run.out_dir) / "slurm";
  fs::create_directories(slurm_dir);  // sbatch does not create the --output folder
  const fs::path script_file = slurm_dir / "campaign.sbatch";
  {
    std::ofstream out(script_file);
    out << job_script(run, cases_per_task);
    if (!out.flush()) throw std::runtime_error("cannot write " + script_file.string());
  }

  const std::string job_id = submit(script_file);
  std::ofstream(slurm_dir / "job-id") << job_id << "\n";
  const auto started = Clock::now();
  const std::string& time_limit = o.time_limit;
  const auto follow_limit =
      parse_slurm_time_limit(time_limit) * static_cast<long>(tasks) + kQueueGrace;
  std::fprintf(stderr, "slurm: job %s submitted: %zu cases in %zu array task%s; task logs in %s\n",
               job_id.c_str(), run.cases.size(), tasks, tasks == 1 ? "" : "s", slurm_dir.c_str());

  CampaignProgress progress(run.campaign->name, static_cast<int>(run.cases.size()), run.progress);
  OutcomeCounter outcomes(run.out_dir, run.cases);
  QueueState queue;
  queue.listed = true;  // until squeue says the job has left
  std::string last_error;
  while (queue.listed) {
    if (!sleep_unless_stopped(stop)) {
      const ToolResult cancelled = run_tool({"scancel", job_id});
      outcomes.update();
      say(fmt::format(
          "slurm: stopped: job {} {}; {} of {} cases done", job_id,
          cancelled.exit_code == 0 ? "cancelled" : "NOT cancelled (" + trimmed(cancelled.err) + ")",
          outcomes.done(), run.cases.size()));
      return static_cast<int>(outcomes.missing().size());
    }
    outcomes.update();
    std::string error;
    if (const auto state = queue_state(job_id, error)) {
      queue = *state;
      last_error.clear();
    } else if (error != last_error) {
      say("slurm: " + error + "; retrying");
      last_error = error;
    }
    progress.update(static_cast<int>(outcomes.done()), static_cast<int>(outcomes.failed()),
                    queue_note(queue));
    if (queue.running == 0 && never_starts(queue.pending_reason)) {
      (void)run_tool({"scancel", job_id});
      throw std::runtime_error(fmt::format(
          "Slurm holds job {} pending for {}, which waiting does not cure (squeue's JOB REASON "
          "CODES; PartitionTimeLimit: time_limit {} is above the partition's); the job is "
          "cancelled. Fix [slurm], then --resume",
          job_id, queue.pending_reason, time_limit));
    }
    if (queue.listed && Clock::now() - started > follow_limit) {
      say(fmt::format(
          "slurm: job {} still has tasks pending or running after {} ({} tasks x time_limit {} + "
          "{} min of queue): no longer followed. It goes on (`scancel {}` stops it); when it has "
          "ended, `--aggregate`, or `--resume` for the cases it did not finish.",
          job_id,
          format_duration(std::chrono::duration_cast<std::chrono::seconds>(Clock::now() - started)),
          tasks, time_limit, std::chrono::duration_cast<std::chrono::minutes>(kQueueGrace).count(),
          job_id));
      outcomes.update();
      return static_cast<int>(outcomes.missing().size());
    }
  }
  outcomes.update();
  progress.finish(static_cast<int>(outcomes.done()), static_cast<int>(outcomes.failed()));
  if (!outcomes.missing().empty()) report_missing(run, cases_per_task, job_id, outcomes.missing());
  return static_cast<int>(outcomes.missing().size());
}

}  // namespace hilstation::daemon
