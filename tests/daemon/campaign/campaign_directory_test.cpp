// A campaign directory's resume check (daemon/campaign/campaign_directory.hpp).

#include "daemon/campaign/campaign_directory.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "support/scratch_dir.hpp"

namespace {

using hilstation::daemon::CampaignConfig;
using hilstation::daemon::prepare_campaign_directory;

const std::string kCampaign = "[campaign]\ncases = 4\nseed = 7\n";
const std::string kSlurm = "\n[slurm]\ntime_limit = \"00:10:00\"\n";

TEST(CampaignDirectory, AResumeTakesAnotherSlurmTableButNoOtherChange) {
  const hilstation::test::ScratchDir dir("campaign_directory_test");
  CampaignConfig campaign;
  campaign.cases = 4;
  campaign.source = dir.write("campaign.toml", kCampaign + kSlurm + "[pass]\nband_deg = 0.5\n");
  prepare_campaign_directory(campaign, dir / "c", false);

  // The time limit raised after Slurm ended tasks: the same cases, run elsewhere.
  dir.write("campaign.toml", kCampaign +
                                 "\n[slurm]\ntime_limit = \"01:00:00\"\npartition = \"long\"\n"
                                 "[pass]\nband_deg = 0.5\n");
  EXPECT_NO_THROW(prepare_campaign_directory(campaign, dir / "c", true));
  dir.write("campaign.toml", kCampaign + "[pass]\nband_deg = 0.5\n");
  EXPECT_NO_THROW(prepare_campaign_directory(campaign, dir / "c", true));

  // A change after the [slurm] table is a change of the cases.
  dir.write("campaign.toml", kCampaign + kSlurm + "[pass]\nband_deg = 1.0\n");
  EXPECT_THROW(prepare_campaign_directory(campaign, dir / "c", true), std::runtime_error);
  dir.write("campaign.toml",
            "[campaign]\ncases = 4\nseed = 8\n" + kSlurm + "[pass]\nband_deg = 0.5\n");
  EXPECT_THROW(prepare_campaign_directory(campaign, dir / "c", true), std::runtime_error);
}

}  // namespace
