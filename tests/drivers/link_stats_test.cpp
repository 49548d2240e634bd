#include "drivers/link_stats.hpp"

#include <gtest/gtest.h>

#include <chrono>

namespace hilstation::drivers {
namespace {

using namespace std::chrono_literals;

TEST(SequenceTracker, InOrderFramesLoseNothing) {
  SequenceTracker tracker;
  for (std::uint16_t seq = 10; seq < 20; ++seq) {
    EXPECT_EQ(tracker.observe(seq), SequenceObservation{});
  }
}

TEST(SequenceTracker, CountsTheFramesInAGap) {
  SequenceTracker tracker;
  tracker.observe(5);
  EXPECT_EQ(tracker.observe(9).lost, 3u);  // 6, 7, 8 missing
  EXPECT_EQ(tracker.observe(10).lost, 0u);
}

TEST(SequenceTracker, WrapsAroundAtU16WithoutCountingLoss) {
  SequenceTracker tracker;
  tracker.observe(65534);
  EXPECT_EQ(tracker.observe(65535).lost, 0u);
  EXPECT_EQ(tracker.observe(0).lost, 0u);
  EXPECT_EQ(tracker.observe(1).lost, 0u);
}

TEST(SequenceTracker, CountsAGapAcrossTheWrap) {
  SequenceTracker tracker;
  tracker.observe(65533);
  EXPECT_EQ(tracker.observe(2).lost, 4u);  // 65534, 65535, 0, 1
}

TEST(SequenceTracker, DuplicateIsNotALoss) {
  SequenceTracker tracker;
  tracker.observe(7);
  const SequenceObservation again = tracker.observe(7);
  EXPECT_TRUE(again.duplicate);
  EXPECT_EQ(again.lost, 0u);
}

TEST(SequenceTracker, BackwardsJumpIsAResetNotSixtyThousandLostFrames) {
  SequenceTracker tracker;
  tracker.observe(500);
  const SequenceObservation restart = tracker.observe(0);
  EXPECT_TRUE(restart.reset);
  EXPECT_EQ(restart.lost, 0u);
  EXPECT_EQ(tracker.observe(1), SequenceObservation{});  // tracking restarted at 0
}

TEST(LinkStatsRecorder, TracksSequenceGapsPerBoard) {
  LinkStatsRecorder recorder;
  recorder.record_rx_frame(1, 100);
  recorder.record_rx_frame(2, 7);
  recorder.record_rx_frame(1, 101);
  recorder.record_rx_frame(2, 8);
  recorder.record_rx_frame(1, 104);  // lost 102, 103
  recorder.record_rx_frame(2, 8);    // duplicate
  recorder.record_rx_frame(2, 3);    // reset
  const LinkStats stats = recorder.snapshot();
  EXPECT_EQ(stats.frames_rx, 7u);
  EXPECT_EQ(stats.lost_frames, 2u);
  EXPECT_EQ(stats.duplicate_frames, 1u);
  EXPECT_EQ(stats.sequence_resets, 1u);
}

TEST(LinkStatsRecorder, CountsBytesFramesAndDecoderCounters) {
  LinkStatsRecorder recorder;
  recorder.record_tx_frame(23);
  recorder.record_tx_frame(11);
  recorder.record_tx_refused();
  recorder.record_rx_bytes(100);
  recorder.record_rx_bytes(5);
  recorder.record_decoder(protocol::DecoderStats{.frames = 3,
                                                 .crc_errors = 2,
                                                 .framing_errors = 4,
                                                 .oversize_frames = 1,
                                                 .non_finite = 5,
                                                 .version_mismatches = 6,
                                                 .bytes_discarded = 77});
  const LinkStats stats = recorder.snapshot();
  EXPECT_EQ(stats.frames_tx, 2u);
  EXPECT_EQ(stats.bytes_tx, 34u);
  EXPECT_EQ(stats.tx_refused, 1u);
  EXPECT_EQ(stats.bytes_rx, 105u);
  EXPECT_EQ(stats.crc_errors, 2u);
  EXPECT_EQ(stats.framing_errors, 4u);
  EXPECT_EQ(stats.oversize_frames, 1u);
  EXPECT_EQ(stats.non_finite, 5u);
  EXPECT_EQ(stats.version_mismatches, 6u);
  EXPECT_EQ(stats.bytes_discarded, 77u);
}

}  // namespace
}  // namespace hilstation::drivers
