// The Slurm engine's job script and its pieces, without a Slurm (tests/e2e/campaign_slurm_test.cpp
// submits to a real one).

#include "daemon/campaign/slurm_engine.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using hilstation::daemon::CaseRange;
using hilstation::daemon::parse_slurm_time_limit;
using hilstation::daemon::slurm_job_script;
using hilstation::daemon::slurm_task_chunks;
using hilstation::daemon::SlurmCampaign;
using namespace std::chrono_literals;

std::vector<int> iota(int first, int count) {
  std::vector<int> cases;
  for (int i = 0; i < count; ++i) cases.push_back(first + i);
  return cases;
}

SlurmCampaign campaign_of(std::vector<int> cases) {
  SlurmCampaign campaign;
  campaign.campaign_file = "/lab/campaigns/rwa smoke.toml";
  campaign.out_dir = "/scratch/out";
  campaign.hilstation_binary = "/opt/hilstation/bin/hilstation";
  campaign.cases = std::move(cases);
  campaign.jobs = 4;
  return campaign;
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(SlurmTaskChunks, CutsTheCaseListEveryCasesPerTaskEntries) {
  const auto chunks = slurm_task_chunks(iota(0, 7), 3);
  ASSERT_EQ(chunks.size(), 3u);
  EXPECT_EQ(chunks[0], (std::vector<CaseRange>{{0, 2}}));
  EXPECT_EQ(chunks[1], (std::vector<CaseRange>{{3, 5}}));
  EXPECT_EQ(chunks[2], (std::vector<CaseRange>{{6, 6}}));
}

TEST(SlurmTaskChunks, KeepsAResumedCampaignsGapsAsSeparateRanges) {
  const auto chunks = slurm_task_chunks({1, 2, 5, 9, 10, 11, 12}, 4);
  ASSERT_EQ(chunks.size(), 2u);
  EXPECT_EQ(chunks[0], (std::vector<CaseRange>{{1, 2}, {5, 5}, {9, 9}}));
  EXPECT_EQ(chunks[1], (std::vector<CaseRange>{{10, 12}}));
}

TEST(SlurmJobScript, ArrayLineCountsTasksAndThrottlesToJobs) {
  SlurmCampaign campaign = campaign_of(iota(0, 24));
  campaign.options.cases_per_task = 5;
  const std::string script = slurm_job_script(campaign);
  EXPECT_EQ(script.rfind("#!/bin/bash\n", 0), 0u);
  EXPECT_TRUE(contains(script, "\n#SBATCH --array=0-4%4\n")) << script;
  campaign.options.max_parallel = 2;
  EXPECT_TRUE(contains(slurm_job_script(campaign), "\n#SBATCH --array=0-4%2\n"));
}

TEST(SlurmJobScript, ConsecutiveCasesComputeTheTaskRangeFromTheArrayIndex) {
  SlurmCampaign campaign = campaign_of(iota(10, 14));  // 10..23
  campaign.options.cases_per_task = 4;
  const std::string script = slurm_job_script(campaign);
  EXPECT_TRUE(contains(script, "first=$((10 + SLURM_ARRAY_TASK_ID * 4))\n")) << script;
  EXPECT_TRUE(contains(script, "last=$((first + 3 < 23 ? first + 3 : 23))\n")) << script;
  EXPECT_TRUE(contains(script, "\nexec '/opt/hilstation/bin/hilstation' campaign "
                               "'/lab/campaigns/rwa smoke.toml' --out '/scratch/out' --case "
                               "\"$first-$last\"\n"))
      << script;
  EXPECT_FALSE(contains(script, "chunks=("));
}

TEST(SlurmJobScript, ResumedCasesWithGapsAreListedPerTask) {
  SlurmCampaign campaign = campaign_of({1, 2, 5, 9, 10, 11, 12});
  campaign.options.cases_per_task = 4;
  const std::string script = slurm_job_script(campaign);
  EXPECT_TRUE(contains(script, "\n#SBATCH --array=0-1%4\n")) << script;
  EXPECT_TRUE(contains(script, "chunks=(\n  \"1-2 5 9\"\n  \"10-12\"\n)\n")) << script;
  EXPECT_TRUE(contains(script, "for cases in ${chunks[SLURM_ARRAY_TASK_ID]}; do\n")) << script;
  EXPECT_TRUE(contains(script, "--case \"$cases\" || status=$?\ndone\nexit $status\n")) << script;
  EXPECT_FALSE(contains(script, "SLURM_ARRAY_TASK_ID * "));
}

TEST(SlurmJobScript, OptionsBecomeSbatchLinesBeforeTheSetupLines) {
  SlurmCampaign campaign = campaign_of(iota(0, 3));
  campaign.options.partition = "short";
  campaign.options.account = "lab42";
  campaign.options.time_limit = "1-00:30";
  campaign.options.sbatch_options = {"--mem=2G", "--qos=low"};
  campaign.options.setup = {"module load gcc/12", "export OMP_NUM_THREADS=1"};
  const std::string script = slurm_job_script(campaign);
  const std::string expected_head =
      "#SBATCH --job-name=hilstation-rwa_smoke\n"
      "#SBATCH --array=0-2%4\n"
      "#SBATCH --output=/scratch/out/slurm/%A_%a.out\n"
      "#SBATCH --chdir=/scratch/out\n"
      "#SBATCH --time=1-00:30\n"
      "#SBATCH --ntasks=1\n"
      "#SBATCH --cpus-per-task=1\n"
      "#SBATCH --partition=short\n"
      "#SBATCH --account=lab42\n"
      "#SBATCH --mem=2G\n"
      "#SBATCH --qos=low\n"
      "\n# [slurm] setup\n"
      "module load gcc/12\n"
      "export OMP_NUM_THREADS=1\n";
  EXPECT_TRUE(contains(script, expected_head)) << script;
  EXPECT_LT(script.find("module load"), script.find("exec "));
}

TEST(SlurmJobScript, EscapesPercentInTheOutputPattern) {
  SlurmCampaign campaign = campaign_of(iota(0, 2));
  campaign.out_dir = "/scratch/100%";
  EXPECT_TRUE(contains(slurm_job_script(campaign), "#SBATCH --output=/scratch/100%%/slurm/%A_%a.out\n"));
}

TEST(SlurmJobScript, RefusesWhatSbatchCouldNotRun) {
  SlurmCampaign relative = campaign_of(iota(0, 2));
  relative.out_dir = "out";
  EXPECT_THROW(slurm_job_script(relative), std::invalid_argument);
  SlurmCampaign spaced = campaign_of(iota(0, 2));
  spaced.out_dir = "/scratch/my out";
  EXPECT_THROW(slurm_job_script(spaced), std::invalid_argument);
  SlurmCampaign unsorted = campaign_of({3, 1});
  EXPECT_THROW(slurm_job_script(unsorted), std::invalid_argument);
  SlurmCampaign none = campaign_of({});
  EXPECT_THROW(slurm_job_script(none), std::invalid_argument);
  SlurmCampaign bad_option = campaign_of(iota(0, 2));
  bad_option.options.sbatch_options = {"mem=2G"};
  EXPECT_THROW(slurm_job_script(bad_option), std::invalid_argument);
  SlurmCampaign zero_chunk = campaign_of(iota(0, 2));
  zero_chunk.options.cases_per_task = 0;
  EXPECT_THROW(slurm_job_script(zero_chunk), std::invalid_argument);
}

TEST(SlurmTimeLimit, ReadsEverySlurmTimeFormat) {
  EXPECT_EQ(parse_slurm_time_limit("15"), 15min);
  EXPECT_EQ(parse_slurm_time_limit("10:30"), 10min + 30s);
  EXPECT_EQ(parse_slurm_time_limit("00:10:00"), 10min);
  EXPECT_EQ(parse_slurm_time_limit("2-12"), 60h);
  EXPECT_EQ(parse_slurm_time_limit("1-02:03"), 26h + 3min);
  EXPECT_EQ(parse_slurm_time_limit("1-02:03:04"), 26h + 3min + 4s);
}

TEST(SlurmTimeLimit, RefusesUnlimitedAndMalformedTimes) {
  for (const char* text : {"UNLIMITED", "infinite", "", "0", "1:2:3:4", "10:", "-5", "1-", "a:b"}) {
    EXPECT_THROW(parse_slurm_time_limit(text), std::invalid_argument) << text;
  }
}

}  // namespace
