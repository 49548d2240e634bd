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

// A campaign file's values and the run of its cases, the first pointing at the second.
struct SlurmRun {
  hilstation::daemon::CampaignConfig config;
  SlurmCampaign run;

  explicit SlurmRun(std::vector<int> cases) {
    config.source = "/lab/campaigns/rwa_smoke.toml";
    config.name = "rwa smoke";
    config.cases = 24;
    run.campaign = &config;
    run.out_dir = "/scratch/out";
    run.hilstation = "/opt/hilstation/bin/hilstation";
    run.cases = std::move(cases);
    run.jobs = 4;
  }
  SlurmRun(const SlurmRun&) = delete;
  SlurmRun& operator=(const SlurmRun&) = delete;

  hilstation::daemon::SlurmOptions& slurm() { return config.slurm; }
  std::string script() const { return slurm_job_script(run); }
};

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
  SlurmRun s(iota(0, 24));
  s.slurm().cases_per_task = 5;
  const std::string script = s.script();
  EXPECT_EQ(script.rfind("#!/bin/bash\n", 0), 0u);
  EXPECT_TRUE(contains(script, "\n#SBATCH --array=0-4%4\n")) << script;
  s.slurm().max_parallel = 2;
  EXPECT_TRUE(contains(s.script(), "\n#SBATCH --array=0-4%2\n"));
}

TEST(SlurmJobScript, ConsecutiveCasesComputeTheTaskRangeFromTheArrayIndex) {
  SlurmRun s(iota(10, 14));  // 10..23
  s.slurm().cases_per_task = 4;
  const std::string script = s.script();
  EXPECT_TRUE(contains(script, "first=$((10 + SLURM_ARRAY_TASK_ID * 4))\n")) << script;
  EXPECT_TRUE(contains(script, "last=$((first + 3 < 23 ? first + 3 : 23))\n")) << script;
  // The task runs the same file and case count (--cases may override the file's) as the caller.
  EXPECT_TRUE(contains(script,
                       "\nexec '/opt/hilstation/bin/hilstation' campaign "
                       "'/lab/campaigns/rwa_smoke.toml' --out '/scratch/out' --cases 24 "
                       "--case \"$first-$last\"\n"))
      << script;
  s.run.simulator = "/opt/hilstation/bin/hilstation-asan";
  EXPECT_TRUE(contains(s.script(),
                       "--cases 24 --simulator '/opt/hilstation/bin/hilstation-asan' "
                       "--case \"$first-$last\"\n"));
  EXPECT_FALSE(contains(script, "chunks=("));
}

TEST(SlurmJobScript, ResumedCasesWithGapsAreListedPerTask) {
  SlurmRun s({1, 2, 5, 9, 10, 11, 12});
  s.slurm().cases_per_task = 4;
  const std::string script = s.script();
  EXPECT_TRUE(contains(script, "\n#SBATCH --array=0-1%4\n")) << script;
  EXPECT_TRUE(contains(script, "chunks=(\n  \"1-2 5 9\"\n  \"10-12\"\n)\n")) << script;
  EXPECT_TRUE(contains(script, "for cases in ${chunks[SLURM_ARRAY_TASK_ID]}; do\n")) << script;
  EXPECT_TRUE(contains(script, "--case \"$cases\" || status=$?\ndone\nexit $status\n")) << script;
  EXPECT_FALSE(contains(script, "SLURM_ARRAY_TASK_ID * "));
}

TEST(SlurmJobScript, OptionsBecomeSbatchLinesBeforeTheSetupLines) {
  SlurmRun s(iota(0, 3));
  s.slurm().partition = "short";
  s.slurm().account = "lab42";
  s.slurm().time_limit = "1-00:30";
  s.slurm().sbatch_options = {"--mem=2G", "--qos=low"};
  s.slurm().setup = {"module load gcc/12", "export OMP_NUM_THREADS=1"};
  const std::string script = s.script();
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
  SlurmRun s(iota(0, 2));
  s.run.out_dir = "/scratch/100%";
  EXPECT_TRUE(contains(s.script(), "#SBATCH --output=/scratch/100%%/slurm/%A_%a.out\n"));
}

TEST(SlurmJobScript, RefusesWhatSbatchCouldNotRun) {
  SlurmRun spaced(iota(0, 2));
  spaced.run.out_dir = "/scratch/my out";
  EXPECT_THROW(spaced.script(), std::invalid_argument);
  SlurmRun unsorted({3, 1});
  EXPECT_THROW(unsorted.script(), std::invalid_argument);
  SlurmRun none({});
  EXPECT_THROW(none.script(), std::invalid_argument);
  SlurmRun bad_option(iota(0, 2));
  bad_option.slurm().sbatch_options = {"mem=2G"};
  EXPECT_THROW(bad_option.script(), std::invalid_argument);
  SlurmRun zero_chunk(iota(0, 2));
  zero_chunk.slurm().cases_per_task = 0;
  EXPECT_THROW(zero_chunk.script(), std::invalid_argument);
  SlurmRun unlimited(iota(0, 2));
  unlimited.slurm().time_limit = "UNLIMITED";
  EXPECT_THROW(unlimited.script(), std::invalid_argument);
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
