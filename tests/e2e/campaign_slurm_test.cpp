// End to end: `hilstation campaign --engine slurm` against a real one-node Slurm, the private
// cluster that ctest's SlurmCluster.Start fixture starts (tests/support/slurm_cluster.sh): the
// smoke campaign aggregates to the local engine's campaign.json, a resume with gaps too; a task
// that Slurm ends leaves its cases reported missing with the task's log; Ctrl-C cancels the job.

#include <signal.h>
#include <stdlib.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include "support/campaign_json.hpp"
#include "support/daemon_process.hpp"
#include "support/scratch_dir.hpp"
#include "support/shell_command.hpp"

namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using hilstation::test::read_json;
using hilstation::test::run_shell;
using hilstation::test::without_timing;
using ::testing::HasSubstr;

const std::string kSmoke = HILSTATION_SOURCE_DIR "/config/campaign_rwa_smoke.toml";

std::string campaign(const std::string& args, int* code) {
  return run_shell(std::string(HILSTATION_BINARY) + " campaign " + kSmoke + " " + args + " 2>&1",
                   code);
}

// The job id the Slurm engine recorded in DIR/slurm/job-id, once it has submitted.
std::string job_id_of(const fs::path& out, std::chrono::seconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  do {
    const std::string id = hilstation::test::read_text(out / "slurm" / "job-id");
    if (!id.empty() && id.back() == '\n') return id.substr(0, id.size() - 1);
    std::this_thread::sleep_for(100ms);
  } while (std::chrono::steady_clock::now() < deadline);
  return "";
}

// Polls `squeue` until its output for the job satisfies `done`.
template <class Done>
bool wait_for_queue(const std::string& job_id, Done done, std::chrono::seconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (done(run_shell("squeue -h -r -j " + job_id + " -o '%i %T' 2>&1"))) return true;
    std::this_thread::sleep_for(200ms);
  }
  return false;
}

class CampaignOnSlurm : public ::testing::Test {
 protected:
  void SetUp() override {
    const char* cluster = std::getenv("HILSTATION_SLURM_CLUSTER");
    if (cluster == nullptr) {
      GTEST_SKIP() << "needs the private Slurm that ctest's SlurmCluster.Start fixture starts "
                      "(ctest -R 'SlurmCluster|CampaignOnSlurm')";
    }
    const fs::path conf = fs::path(cluster) / "slurm.conf";
    if (!fs::exists(conf)) GTEST_SKIP() << "SlurmCluster.Start started no cluster (it needs root)";
    setenv("SLURM_CONF", conf.c_str(), 1);
  }
};

TEST_F(CampaignOnSlurm, TheSmokeCampaignAggregatesAsOnTheLocalEngineAndResumesWithGaps) {
  const hilstation::test::ScratchDir dir("campaign_slurm_test");
  const fs::path local = dir / "local", slurm = dir / "slurm";
  int code = -1;
  const std::string local_out = campaign("--out " + local.string() + " --jobs 2", &code);
  ASSERT_EQ(code, 0) << local_out;
  const std::string slurm_out =
      campaign("--out " + slurm.string() + " --engine slurm --jobs 2", &code);
  ASSERT_EQ(code, 0) << slurm_out;
  EXPECT_THAT(slurm_out, HasSubstr("24 cases in 12 array tasks"));
  EXPECT_THAT(slurm_out, HasSubstr("campaign campaign_rwa_smoke: 24/24 cases"));
  EXPECT_EQ(without_timing(read_json(slurm / "campaign.json")),
            without_timing(read_json(local / "campaign.json")));
  const std::string job_id = job_id_of(slurm, 0s);
  for (int task = 0; task < 12; ++task) {
    EXPECT_TRUE(fs::exists(slurm / "slurm" / (job_id + "_" + std::to_string(task) + ".out")))
        << task;
  }

  // Cases lost from the middle: the resumed array lists each task's cases (two a task, as the
  // file's [slurm] says), and runs only those.
  for (const char* lost : {"00003", "00007", "00008"}) fs::remove_all(slurm / "cases" / lost);
  const std::string resumed =
      campaign("--out " + slurm.string() + " --engine slurm --jobs 2 --resume", &code);
  ASSERT_EQ(code, 0) << resumed;
  EXPECT_THAT(resumed, HasSubstr("3 cases in 2 array tasks"));
  EXPECT_THAT(hilstation::test::read_text(slurm / "slurm" / "campaign.sbatch"),
              HasSubstr("chunks=(\n  \"3 7\"\n  \"8\"\n)"));
  EXPECT_EQ(without_timing(read_json(slurm / "campaign.json")),
            without_timing(read_json(local / "campaign.json")));
}

TEST_F(CampaignOnSlurm, ATaskSlurmEndsLeavesItsCasesReportedMissingWithTheTasksLog) {
  const hilstation::test::ScratchDir dir("campaign_slurm_test");
  const fs::path out = dir / "c";
  // A simulator that hangs on case 5, and is hilstation otherwise.
  const fs::path simulator =
      dir.write("simulator.sh",
                "#!/bin/sh\ncase \"$2\" in */00005/case.toml) exec sleep 600 ;; esac\n"
                "exec " HILSTATION_BINARY " \"$@\"\n");
  fs::permissions(simulator, fs::perms::owner_all);
  int code = -1;
  std::string output;
  std::thread run([&] {
    output = campaign("--out " + out.string() + " --engine slurm --jobs 2 --cases 6 --simulator " +
                          simulator.string(),
                      &code);
  });
  // Two cases a task (the file's [slurm]): task 2 runs case 4, then hangs on case 5.
  const std::string job_id = job_id_of(out, 60s);
  const std::string task = job_id + "_2";
  const bool hanging =
      !job_id.empty() && wait_for_queue(
                             job_id,
                             [&](const std::string& queue) {
                               return queue.find(task + " RUNNING") != std::string::npos &&
                                      fs::exists(out / "cases" / "00004" / "outcome.json");
                             },
                             60s);
  if (hanging) (void)run_shell("scancel " + task);
  run.join();
  ASSERT_TRUE(hanging) << "task " << task << " never reached case 5:\n" << output;
  EXPECT_EQ(code, 1) << output;
  EXPECT_THAT(output, HasSubstr("slurm: 1 of 6 cases have no outcome"));
  EXPECT_THAT(output, HasSubstr("task 2 (cases 4-5): CANCELLED"));
  EXPECT_THAT(output, HasSubstr("no outcome for case 5; log " +
                                (out / "slurm" / (task + ".out")).string()));
  EXPECT_THAT(output, HasSubstr("`--resume` runs them"));
  EXPECT_FALSE(fs::exists(out / "campaign.json"));
}

TEST_F(CampaignOnSlurm, CtrlCCancelsTheJob) {
  const hilstation::test::ScratchDir dir("campaign_slurm_test");
  const fs::path out = dir / "c";
  hilstation::test::DaemonProcess run(
      {"campaign", kSmoke, "--out", out.string(), "--engine", "slurm", "--jobs", "1"});
  const std::string job_id = job_id_of(out, 60s);
  ASSERT_FALSE(job_id.empty());
  ASSERT_TRUE(wait_for_queue(
      job_id, [](const std::string& queue) { return queue.find("RUNNING") != std::string::npos; },
      60s));
  run.signal(SIGINT);
  EXPECT_EQ(run.wait(30s), 130);
  EXPECT_TRUE(wait_for_queue(
      job_id, [](const std::string& queue) { return queue.empty(); }, 30s))
      << run_shell("squeue -r -j " + job_id + " 2>&1");
  EXPECT_FALSE(fs::exists(out / "campaign.json"));
}

}  // namespace
