// End to end: `hilstation campaign` on the local engine runs every case as its own simulate,
// aggregates them, stops cleanly on Ctrl-C, resumes to the same aggregate, and records a case
// that crashes or hangs with its stderr instead of losing it.

#include <signal.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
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
using hilstation::test::without_timing;
using ::testing::HasSubstr;

const std::string kSmoke = HILSTATION_SOURCE_DIR "/config/campaign_rwa_smoke.toml";

int outcomes_in(const fs::path& dir) {
  int n = 0;
  if (!fs::exists(dir / "cases")) return 0;
  for (const auto& c : fs::directory_iterator(dir / "cases")) n += fs::exists(c.path() / "outcome.json");
  return n;
}

TEST(Campaign, TheSmokeCampaignRunsEveryCaseAndTheSlidingModeLawPassesMoreThanPd) {
  const hilstation::test::ScratchDir dir("campaign_test");
  int code = -1;
  const std::string out = hilstation::test::run_shell(
      std::string(HILSTATION_BINARY) + " campaign " + kSmoke + " --out " + (dir / "c").string() +
          " --jobs 2 2>&1",
      &code);
  ASSERT_EQ(code, 0) << out;
  EXPECT_THAT(out, HasSubstr("campaign campaign_rwa_smoke: 24/24 cases"));
  const auto j = read_json(dir / "c" / "campaign.json");
  EXPECT_EQ(j["cases"], 24);
  EXPECT_EQ(j["outcomes"]["ok"], 24) << j["outcomes"];
  const auto& law = j["strata"]["law"];
  EXPECT_EQ(law["smc"]["cases"], 12);
  EXPECT_GT(law["smc"]["passes"].get<int>(), law["pd"]["passes"].get<int>());
  EXPECT_EQ(j["strata"]["law/fault_kind"]["smc/none"]["pass_rate"], 1.0);
  for (int i = 0; i < 24; ++i) {
    char name[16];
    std::snprintf(name, sizeof name, "%05d", i);
    const fs::path c = dir / "c" / "cases" / name;
    EXPECT_TRUE(fs::exists(c / "summary.json")) << c;
    EXPECT_TRUE(fs::exists(c / "case.toml")) << c;
    EXPECT_FALSE(fs::exists(c / "telemetry.csv")) << c;
    EXPECT_FALSE(fs::exists(c / "attitude.png")) << c;
  }
  for (const char* file : {"report.md", "pass-rate.png", "settling.png", "envelope-orthogonal3.png",
                           "envelope-standard4.png"}) {
    EXPECT_TRUE(fs::exists(dir / "c" / file)) << file;
  }
  // A second start into the same directory is refused; --aggregate rewrites the same result.
  EXPECT_THAT(hilstation::test::run_shell(std::string(HILSTATION_BINARY) + " campaign " + kSmoke +
                                              " --out " + (dir / "c").string() + " 2>&1", &code),
              HasSubstr("already holds a campaign"));
  EXPECT_EQ(code, 1);
  (void)hilstation::test::run_shell(std::string(HILSTATION_BINARY) + " campaign " + kSmoke + " --out " +
                                    (dir / "c").string() + " --aggregate 2>&1", &code);
  EXPECT_EQ(code, 0);
  EXPECT_EQ(without_timing(read_json(dir / "c" / "campaign.json")), without_timing(j));
}

// Stops a campaign with `signal` after a few cases, resumes it, and compares it with one run
// whole: the cases that had ended are not run again, and the aggregate is the same.
void expect_resume_after(int signal, int exit_code) {
  const hilstation::test::ScratchDir dir("campaign_test");
  const fs::path whole = dir / "whole", cut = dir / "cut";
  int code = -1;
  (void)hilstation::test::run_shell(std::string(HILSTATION_BINARY) + " campaign " + kSmoke +
                                    " --out " + whole.string() + " --jobs 2 2>&1", &code);
  ASSERT_EQ(code, 0);

  {
    hilstation::test::DaemonProcess campaign({"campaign", kSmoke, "--out", cut.string(), "--jobs", "1"});
    const auto deadline = std::chrono::steady_clock::now() + 120s;
    while (outcomes_in(cut) < 4 && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(20ms);
    }
    campaign.signal(signal);
    EXPECT_EQ(campaign.wait(60s), exit_code);
  }
  const int done = outcomes_in(cut);
  ASSERT_GE(done, 4);
  ASSERT_LT(done, 24);
  EXPECT_FALSE(fs::exists(cut / "campaign.json"));
  std::map<fs::path, fs::file_time_type> before;
  for (const auto& c : fs::directory_iterator(cut / "cases")) {
    if (fs::exists(c.path() / "outcome.json")) before[c.path()] = fs::last_write_time(c.path() / "outcome.json");
  }
  const std::string out = hilstation::test::run_shell(std::string(HILSTATION_BINARY) + " campaign " + kSmoke +
                                                          " --out " + cut.string() + " --resume --jobs 2 2>&1",
                                                      &code);
  ASSERT_EQ(code, 0) << out;
  EXPECT_THAT(out, HasSubstr("/" + std::to_string(24 - done) + " cases"));
  for (const auto& [c, t] : before) EXPECT_EQ(fs::last_write_time(c / "outcome.json"), t) << c;
  EXPECT_EQ(without_timing(read_json(cut / "campaign.json")), without_timing(read_json(whole / "campaign.json")));
}

TEST(Campaign, ResumeAfterCtrlCRunsOnlyTheMissingCasesAndAggregatesTheSame) {
  expect_resume_after(SIGINT, 130);
}

// A killed engine takes its running cases with it (none is left to race the resume).
TEST(Campaign, ResumeAfterSigkillRunsOnlyTheMissingCasesAndAggregatesTheSame) {
  expect_resume_after(SIGKILL, 128 + SIGKILL);
}

TEST(Campaign, ACaseThatCrashesOrHangsIsRecordedWithItsStderr) {
  const hilstation::test::ScratchDir dir("campaign_test");
  const fs::path campaign = dir.write(
      "crash.toml", "[campaign]\nsessions = [\"" HILSTATION_SOURCE_DIR
                    "/config/rwa_orthogonal3.toml\"]\nlaws = [\"smc\"]\ncases = 4\nduration_s = 5\n"
                    "case_timeout_s = 3\n[pass]\nsettling_limit_s = 5\n");
  // A simulator that crashes on case 1 and hangs on case 2, and is hilstation otherwise.
  const fs::path simulator = dir.write(
      "simulator.sh", "#!/bin/sh\ncase \"$2\" in\n"
                      "  */00001/case.toml) echo 'injected: case 1 dereferences null' >&2; kill -SEGV $$ ;;\n"
                      "  */00002/case.toml) echo 'injected: case 2 hangs' >&2; exec sleep 60 ;;\n"
                      "esac\nexec " HILSTATION_BINARY " \"$@\"\n");
  fs::permissions(simulator, fs::perms::owner_all);
  int code = -1;
  const std::string out = hilstation::test::run_shell(
      std::string(HILSTATION_BINARY) + " campaign " + campaign.string() + " --out " +
          (dir / "c").string() + " --simulator " + simulator.string() + " 2>&1",
      &code);
  ASSERT_EQ(code, 0) << out;
  const auto j = read_json(dir / "c" / "campaign.json");
  EXPECT_EQ(j["outcomes"]["ok"], 2);
  EXPECT_EQ(j["outcomes"]["crashed"], 1);
  EXPECT_EQ(j["outcomes"]["timeout"], 1);
  const auto crashed = read_json(dir / "c" / "cases" / "00001" / "outcome.json");
  EXPECT_EQ(crashed["status"], "crashed");
  EXPECT_EQ(crashed["signal"], "SIGSEGV");
  EXPECT_THAT(crashed["stderr"].get<std::string>(), HasSubstr("injected: case 1 dereferences null"));
  const auto hung = read_json(dir / "c" / "cases" / "00002" / "outcome.json");
  EXPECT_EQ(hung["status"], "timeout");
  EXPECT_THAT(hung["stderr"].get<std::string>(), HasSubstr("injected: case 2 hangs"));
  EXPECT_GE(hung["wall_s"].get<double>(), 3.0);
  EXPECT_THAT(read_json(dir / "c" / "campaign.json")["verdicts"]["smc"].dump(), HasSubstr("crashed"));
}

}  // namespace

namespace {

// docs/results-campaign-rwa.md is what the code computes today: its 3,000 cases rerun with the
// documented command from a folder laid out as the repository (config/, docs/), compared byte
// for byte. Numerics are judged in the plain suite (under ASan the floating-point code is -O1).
TEST(CampaignReport, RegeneratesTheCommittedCampaignResults) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "the results' numbers are judged in the plain suite";
#endif
  const hilstation::test::ScratchDir dir("campaign_report_test");
  const fs::path source(HILSTATION_SOURCE_DIR);
  fs::create_directory_symlink(source / "config", dir / "config");
  fs::create_directory(dir / "docs");
  const std::string command = "hilstation campaign config/campaign_rwa_wheel_faults.toml --out "
                              "runs/campaign-rwa --report docs/results-campaign-rwa.md";
  int code = -1;
  const std::string out = hilstation::test::run_shell(
      "cd '" + dir.path().string() + "' && " + std::string(HILSTATION_BINARY) +
          command.substr(command.find(' ')) + " 2>&1",
      &code);
  ASSERT_EQ(code, 0) << out;
  EXPECT_EQ(hilstation::test::read_text(dir / "docs" / "results-campaign-rwa.md"),
            hilstation::test::read_text(source / "docs" / "results-campaign-rwa.md"))
      << "docs/results-campaign-rwa.md is stale: regenerate it with `" << command << "`";
  for (const auto& figure : fs::directory_iterator(dir / "docs")) {
    if (figure.path().extension() != ".png") continue;
    EXPECT_EQ(hilstation::test::read_text(figure.path()),
              hilstation::test::read_text(source / "docs" / figure.path().filename()))
        << figure.path().filename() << " is stale";
  }
}

}  // namespace
