// Cases are drawn from (seed, index) alone, inside the file's ranges, paired over the sessions
// and laws, and written as session files that load back to the case.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "daemon/campaign/campaign_case.hpp"
#include "daemon/campaign/campaign_config.hpp"
#include "daemon/config/config_error.hpp"
#include "support/scratch_dir.hpp"

namespace hilstation::daemon {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

const std::string kSessions = "sessions = [\"" HILSTATION_SOURCE_DIR "/config/rwa_orthogonal3.toml\", \"" HILSTATION_SOURCE_DIR
                              "/config/rwa_standard4.toml\"]\n";

CampaignConfig campaign_from(const test::ScratchDir& dir, const std::string& extra,
                             const std::string& campaign_keys = "") {
  return load_campaign_config(dir.write("c.toml", "[campaign]\n" + kSessions +
                                                      "cases = 400\nseed = 11\n" + campaign_keys +
                                                      extra));
}

TEST(CampaignCase, TheSameSeedAndIndexDrawTheSameCaseAndAnotherSeedAnother) {
  const test::ScratchDir dir("campaign_case_test");
  const CampaignConfig a = campaign_from(dir, "[link]\nloss = [0.0, 0.03]\n");
  CampaignConfig b = a;
  b.seed = 12;
  int same_fault = 0;
  for (int i = 0; i < 40; ++i) {
    const CampaignCase x = campaign_case(a, i), y = campaign_case(a, i), z = campaign_case(b, i);
    EXPECT_EQ(x.fault, y.fault);
    EXPECT_EQ(x.loss, y.loss);
    EXPECT_EQ(x.emulator_seed, y.emulator_seed);
    same_fault += x.fault == z.fault ? 1 : 0;
  }
  EXPECT_LT(same_fault, 10);  // "none" can coincide; drawn values essentially never
}

TEST(CampaignCase, EveryDrawRunsOnEachSessionAndLawWithTheSameFaultAndConditions) {
  const test::ScratchDir dir("campaign_case_test");
  const CampaignConfig c = campaign_from(dir, "[link]\nloss = [0.0, 0.03]\n");
  ASSERT_EQ(c.pairs(), 4);
  for (int draw = 0; draw < 10; ++draw) {
    std::set<std::pair<std::string, std::string>> pairs;
    const CampaignCase first = campaign_case(c, draw * 4);
    for (int k = 0; k < 4; ++k) {
      const CampaignCase x = campaign_case(c, draw * 4 + k);
      EXPECT_EQ(x.draw, draw);
      pairs.insert({x.configuration, x.law});
      EXPECT_EQ(x.fault_kind, first.fault_kind);
      EXPECT_EQ(x.fault_onset_s, first.fault_onset_s);
      EXPECT_EQ(x.fault_value, first.fault_value);
      EXPECT_EQ(x.loss, first.loss);
      EXPECT_EQ(x.emulator_seed, first.emulator_seed);
    }
    EXPECT_EQ(pairs.size(), 4u);
  }
}

TEST(CampaignCase, DrawsStayInTheirRangesAndCoverThem) {
  const test::ScratchDir dir("campaign_case_test");
  const CampaignConfig c = campaign_from(
      dir,
      "[fault]\nkinds = [\"none\", \"fail\", \"scale\", \"bias\"]\nscale = [0.2, 1.0]\n"
      "bias_v = [-0.2, 0.2]\nonset_s = [5.0, 30.0]\nlength_s = [1.0, 2.0]\n"
      "[link]\nloss = [0.0, 0.03]\n[plant]\ninertia_scale = [0.9, 1.1]\n"
      "initial_angle_deg = [10.0, 90.0]\n");
  std::set<std::string> kinds;
  std::set<int> wheels4;
  double lo_onset = 1e9, hi_onset = 0.0;
  for (int i = 0; i < c.cases; ++i) {
    const CampaignCase x = campaign_case(c, i);
    kinds.insert(x.fault_kind);
    ASSERT_GE(x.loss, 0.0);
    ASSERT_LE(x.loss, 0.03);
    ASSERT_GE(x.inertia_scale, 0.9);
    ASSERT_LE(x.inertia_scale, 1.1);
    ASSERT_TRUE(x.q0_vector.has_value());
    const auto& q = *x.q0_vector;
    const double angle_deg = 2.0 * std::asin(std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2])) * 180.0 / M_PI;
    ASSERT_NEAR(angle_deg, std::clamp(angle_deg, 10.0, 90.0), 1e-3);
    if (x.fault_kind == "none") {
      EXPECT_FALSE(x.fault.has_value());
      continue;
    }
    ASSERT_TRUE(x.fault.has_value());
    lo_onset = std::min(lo_onset, x.fault_onset_s);
    hi_onset = std::max(hi_onset, x.fault_onset_s);
    ASSERT_TRUE(x.fault_end_s.has_value());
    EXPECT_GE(*x.fault_end_s - x.fault_onset_s, 1.0 - 1e-9);
    EXPECT_LE(*x.fault_end_s - x.fault_onset_s, 2.0 + 1e-9);
    if (x.configuration == "standard4") wheels4.insert(x.fault_wheel);
    if (x.fault_kind == "scale") {
      EXPECT_GE(x.fault_value, 0.2);
      EXPECT_LE(x.fault_value, 1.0);
    }
    if (x.fault_kind == "bias") {
      EXPECT_GE(x.fault_value, -0.2);
      EXPECT_LE(x.fault_value, 0.2);
    }
  }
  EXPECT_EQ(kinds, (std::set<std::string>{"none", "fail", "scale", "bias"}));
  EXPECT_EQ(wheels4, (std::set<int>{1, 2, 3, 4}));
  EXPECT_LT(lo_onset, 6.0);
  EXPECT_GT(hi_onset, 29.0);
}

TEST(CampaignCase, TheCaseFileLoadsBackToTheCase) {
  const test::ScratchDir dir("campaign_case_test");
  const CampaignConfig c = campaign_from(
      dir, "[link]\nloss = [0.0, 0.03]\nlatency_ms = [5.0, 20.0]\n[plant]\n"
           "motor_constant_scale = [0.9, 1.1]\ntach_noise_rad_s = [0.0, 0.2]\n",
      "duration_s = 30.0\n[pass]\nband_deg = 0.25\nsettling_limit_s = 20.0\n");
  for (int i = 0; i < 12; ++i) {
    const CampaignCase x = campaign_case(c, i);
    const RwaConfig s = case_session(c, x);
    const auto file = dir.write("case.toml", rwa_config_toml(s));
    const RwaConfig back = load_rwa_config(file);
    EXPECT_EQ(back.law, x.law == "pd" ? AttitudeLaw::Pd : AttitudeLaw::SlidingMode);
    EXPECT_EQ(back.duration_s, 30.0);
    EXPECT_EQ(back.settle_band_deg, 0.25);
    EXPECT_EQ(back.host_faults, s.host_faults);
    EXPECT_EQ(back.emulator.loss, x.loss);
    EXPECT_EQ(back.emulator.latency_ms, *x.latency_ms);
    EXPECT_EQ(back.emulator.tach_noise_rad_s, *x.tach_noise_rad_s);
    EXPECT_EQ(back.emulator.motor_constant_scale, x.motor_constant_scale);
    EXPECT_EQ(back.emulator.seed, x.emulator_seed);
    EXPECT_FALSE(back.output.telemetry);  // a campaign keeps no telemetry unless asked
    EXPECT_FALSE(back.output.figures);
    if (x.fault) {
      ASSERT_EQ(back.host_faults.size(), 1u);
      EXPECT_EQ(back.host_faults[0], *x.fault);
    }
  }
}

TEST(CampaignCase, AnIndexOutsideTheCampaignIsRefused) {
  const test::ScratchDir dir("campaign_case_test");
  const CampaignConfig c = campaign_from(dir, "");
  EXPECT_THROW((void)campaign_case(c, c.cases), std::out_of_range);
  EXPECT_THROW((void)campaign_case(c, -1), std::out_of_range);
  EXPECT_EQ(case_directory_name(42), "00042");
}

TEST(CampaignConfig, ProblemsAreListedWithFileAndLine) {
  const test::ScratchDir dir("campaign_case_test");
  try {
    (void)campaign_from(dir,
                        "[fault]\nkinds = [\"fial\"]\nscale = [0.8, 0.2]\n[link]\nloss = 0.1\n"
                        "[plant]\nmass = 2\n",
                        "laws = [\"lqr\"]\n");
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_THAT(what, HasSubstr("c.toml:5: campaign.laws: \"lqr\" is not one of smc, pd"));
    EXPECT_THAT(what, HasSubstr("fault.kinds: \"fial\" is not one of none, fail, scale, bias, stuck"));
    EXPECT_THAT(what, HasSubstr("fault.scale must be [low, high] with low <= high"));
    EXPECT_THAT(what, HasSubstr("link.loss must be an array of 2 numbers"));
    EXPECT_THAT(what, HasSubstr("unknown key plant.mass"));
  }
}

TEST(CampaignConfig, ASlurmTimeLimitSlurmWouldNotReadIsRefusedWithItsLine) {
  const test::ScratchDir dir("campaign_case_test");
  try {
    (void)campaign_from(dir, "[slurm]\ntime_limit = \"ten minutes\"\n");
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("c.toml:6: [slurm] time_limit \"ten minutes\" is not a finite Slurm time"));
  }
}

TEST(CampaignConfig, ASafeSessionIsRefusedByItsKindNotByItsKeys) {
  const test::ScratchDir dir("campaign_case_test");
  try {
    (void)load_campaign_config(dir.write(
        "s.toml", "[campaign]\nsessions = [\"" HILSTATION_SOURCE_DIR "/config/safe_full.toml\"]\n"));
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("safe_full.toml is a safe session; a campaign runs RWA sessions only"));
    EXPECT_THAT(e.what(), Not(HasSubstr("unknown key")));
  }
}

TEST(CampaignConfig, AMissingSessionFileOrANumericalStudyIsRefused) {
  const test::ScratchDir dir("campaign_case_test");
  EXPECT_THROW((void)load_campaign_config(
                   dir.write("a.toml", "[campaign]\nsessions = [\"nowhere.toml\"]\n")),
               ConfigError);
  try {
    (void)load_campaign_config(dir.write(
        "b.toml", "[campaign]\nsessions = [\"" HILSTATION_SOURCE_DIR "/config/rwa_numerical_case1.toml\"]\n"));
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("is a numerical study"));
  }
}

}  // namespace
}  // namespace hilstation::daemon
