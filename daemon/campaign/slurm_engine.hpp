#pragma once
// The Slurm engine of a campaign: the cases to run as one job array, a task per chunk of
// consecutive cases, each task a `hilstation campaign FILE --out DIR --case FIRST-LAST` on a
// node; submitted with sbatch and followed with squeue and scontrol until no task is pending or
// running. The case folders are the truth, not Slurm: its accounting (sacct) needs slurmdbd,
// which many clusters and every test cluster lack, and a task that Slurm killed (time limit,
// node failure) shows as cases without an outcome.json. Paths are absolute: the nodes see the
// submitting host's files through a shared filesystem.

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

namespace hilstation::daemon {

// The [slurm] table of a campaign file.
struct SlurmOptions {
  std::string partition;                    // empty: the cluster's default partition
  std::string account;                      // empty: the user's default account
  std::string time_limit = "00:10:00";      // per array task (sbatch --time), finite
  int cases_per_task = 1;                   // task i runs the i-th chunk of this many cases
  int max_parallel = 0;                     // tasks at once (--array=...%K); 0: the --jobs value
  std::vector<std::string> setup;           // shell lines run before the task ("module load ...")
  std::vector<std::string> sbatch_options;  // extra sbatch options, verbatim ("--mem=2G")
};

struct SlurmCampaign {
  std::filesystem::path campaign_file;      // absolute
  std::filesystem::path out_dir;            // absolute, on the filesystem the nodes share
  std::filesystem::path hilstation_binary;  // absolute, the same path on every node
  std::vector<int> cases;                   // indices to run, ascending (all, or the missing ones)
  SlurmOptions options;
  int jobs = 1;            // the --jobs value: tasks at once when options.max_parallel is 0
  bool dry_run = false;    // print the script, submit nothing
  bool progress = true;    // a progress line on stderr while the job runs
};

// Consecutive case indices, as `--case FIRST-LAST` runs them.
struct CaseRange {
  int first = 0;
  int last = 0;
  bool operator==(const CaseRange&) const = default;
};

// What each array task runs, in task order: task i takes entries [i*c, i*c+c-1] of `cases`
// (ascending), c = cases_per_task, as ranges of consecutive indices (several when a resumed
// campaign's cases have gaps).
std::vector<std::vector<CaseRange>> slurm_task_chunks(const std::vector<int>& cases,
                                                      int cases_per_task);

// Slurm's time format (minutes, MM:SS, HH:MM:SS, D-HH, D-HH:MM, D-HH:MM:SS) as a duration;
// std::invalid_argument for anything else, UNLIMITED included (the follower needs a bound).
std::chrono::seconds parse_slurm_time_limit(const std::string& text);

// The job script: #SBATCH lines (array, name, output, time, partition, account, the extra
// options), the setup lines, then the task's cases from SLURM_ARRAY_TASK_ID: arithmetic when
// the cases are consecutive, each task's ranges listed in the script when they are not. std::invalid_argument
// when a path cannot stand in an #SBATCH line (whitespace) or an option is out of range.
std::string slurm_job_script(const SlurmCampaign& campaign);

// Writes DIR/slurm/campaign.sbatch, submits it (sbatch --parsable) and follows the job with a
// progress line until no task is pending or running, then names the cases left without an
// outcome with their task's log. Returns 0 when every case has its outcome, 1 when some have
// none (Slurm killed their task) or the job outlived every task's time limit in turn, 130 after
// SIGINT/SIGTERM (the job cancelled first). --dry-run prints the script and returns 0. Throws
// std::runtime_error when a Slurm command is missing or sbatch refuses (with its words).
int run_slurm_campaign(const SlurmCampaign& campaign);

}  // namespace hilstation::daemon
