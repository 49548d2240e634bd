#pragma once
// The Slurm engine of a campaign: the cases to run as one job array, a task per chunk of
// consecutive cases, each task a `hilstation campaign FILE --out DIR --case FIRST-LAST` on a
// node; submitted with sbatch and followed with squeue and scontrol until no task is pending or
// running; the caller aggregates afterwards, as after the local engine. The case folders are
// the truth, not Slurm: its accounting (sacct) needs slurmdbd, which many clusters and every
// test cluster lack, and a task that Slurm killed (time limit, node failure) shows as cases
// without an outcome.json. Paths are absolute: the nodes see the submitting host's files
// through a shared filesystem.

#include <atomic>
#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include "daemon/campaign/campaign_config.hpp"

namespace hilstation::daemon {

struct SlurmCampaign {
  const CampaignConfig* campaign = nullptr;  // its [slurm] table is the cluster's options
  std::filesystem::path out_dir;             // on the filesystem the nodes share
  // Both at the same path on every node: the binary each task runs (`campaign --case`), and the
  // --simulator it passes on (empty: the task's cases run in forks of the task, as locally).
  std::filesystem::path hilstation;
  std::filesystem::path simulator;
  std::vector<int> cases;  // indices to run, ascending (all, or the missing ones)
  int jobs = 1;            // the --jobs value: tasks at once when slurm.max_parallel is 0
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
// the cases are consecutive, each task's ranges listed in the script when they are not.
// std::invalid_argument when a path cannot stand in an #SBATCH line (whitespace) or an option is
// out of range.
std::string slurm_job_script(const SlurmCampaign& campaign);

// What run_slurm_campaign throws before it submits (bad options, a Slurm command missing, a
// controller that does not answer), so that the caller can refuse before it writes anything.
void check_slurm_submission(const SlurmCampaign& run);

// Writes DIR/slurm/campaign.sbatch, submits it (sbatch --parsable) and follows the job with a
// progress line until no task is pending or running, then names the cases left without an
// outcome with their task's state and log. Returns how many cases of the list have no outcome
// (0: all ran; Slurm killed the others' tasks, or the job outlived every task's time limit in
// turn and is no longer followed). When `stop` is set (Ctrl-C) the job is cancelled first.
// --dry-run prints the script and returns 0. Throws std::runtime_error when a Slurm command is
// missing or sbatch refuses (with its words), std::invalid_argument for options sbatch could
// not take.
int run_slurm_campaign(const SlurmCampaign& run, const std::atomic<bool>& stop);

}  // namespace hilstation::daemon
