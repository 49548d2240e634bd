#include "daemon/emulator/link_impairment.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <chrono>
#include <vector>

#include "protocol/frame_decoder.hpp"
#include "protocol/frame_encoder.hpp"

namespace hilstation::daemon {
namespace {

using namespace std::chrono_literals;

constexpr timing::TimePoint kT0{std::chrono::seconds(50)};

LinkImpairmentConfig ideal(double baud = 57600.0) {
  LinkImpairmentConfig config;
  config.baud_rate_Bd = baud;
  config.latency = 0ns;
  return config;
}

std::vector<std::byte> frame_bytes(std::uint16_t seq) {
  protocol::WheelVoltage command;
  command.wheel_count = 3;
  command.voltage_V = {1.5f, -2.0f, 0.25f, 0.0f};
  const auto encoded =
      protocol::encode(protocol::Frame{.board_id = 1, .seq = seq, .message = command});
  return {encoded->view().begin(), encoded->view().end()};
}

std::vector<std::byte> non_zero_bytes(std::size_t n) {
  std::vector<std::byte> bytes(n);
  for (std::size_t i = 0; i < n; ++i) bytes[i] = static_cast<std::byte>(1 + i % 250);
  return bytes;
}

std::vector<TimedByte> drain(LinkImpairment& link) {
  std::vector<TimedByte> out;
  link.pop_due(timing::TimePoint::max(), out);
  return out;
}

TEST(LinkImpairment, PacingMakesNBytesTakeNTimesTenOverBaudSeconds) {
  std::mt19937_64 rng{1};
  LinkImpairment link(ideal(57600.0), rng);
  const std::size_t n = 100;
  link.push(non_zero_bytes(n), kT0);
  const auto out = drain(link);
  ASSERT_EQ(out.size(), n);
  const auto byte_time = std::chrono::nanoseconds(173611);  // 10 / 57600 s, rounded
  EXPECT_EQ(link.byte_time(), byte_time);
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_EQ(out[i].at, kT0 + static_cast<std::int64_t>(i + 1) * byte_time) << i;
  }
  // N bytes take N * 10 / baud seconds.
  EXPECT_NEAR(timing::to_s(out.back().at - kT0), n * 10.0 / 57600.0, 1e-6);
}

TEST(LinkImpairment, BytesPushedLaterQueueBehindTheLine) {
  std::mt19937_64 rng{1};
  LinkImpairment link(ideal(9600.0), rng);
  link.push(non_zero_bytes(10), kT0);
  link.push(non_zero_bytes(1), kT0 + 1ms);  // the line is busy until 10 ms
  const auto out = drain(link);
  ASSERT_EQ(out.size(), 11u);
  EXPECT_EQ(out[10].at, kT0 + 11 * link.byte_time());
  link.push(non_zero_bytes(1), kT0 + 1s);  // idle line: starts at once
  const auto later = drain(link);
  ASSERT_EQ(later.size(), 1u);
  EXPECT_EQ(later[0].at, kT0 + 1s + link.byte_time());
}

TEST(LinkImpairment, LatencyDelaysEveryByte) {
  std::mt19937_64 rng{1};
  auto config = ideal(57600.0);
  config.latency = 7ms;
  LinkImpairment link(config, rng);
  link.push(non_zero_bytes(1), kT0);
  ASSERT_TRUE(link.next_delivery().has_value());
  EXPECT_EQ(*link.next_delivery(), kT0 + link.byte_time() + 7ms);
  std::vector<TimedByte> out;
  EXPECT_EQ(link.pop_due(kT0 + 7ms, out), 0u);  // not due yet
  EXPECT_EQ(link.pop_due(kT0 + 8ms, out), 1u);
}

TEST(LinkImpairment, NoPacingAtZeroBaud) {
  std::mt19937_64 rng{1};
  LinkImpairment link(ideal(0.0), rng);
  link.push(non_zero_bytes(50), kT0);
  const auto out = drain(link);
  ASSERT_EQ(out.size(), 50u);
  EXPECT_EQ(out.back().at, kT0);
}

TEST(LinkImpairment, LossOfOneDropsEverything) {
  std::mt19937_64 rng{1};
  auto config = ideal();
  config.loss_probability = 1.0;
  LinkImpairment link(config, rng);
  for (std::uint16_t i = 0; i < 20; ++i) link.push(frame_bytes(i), kT0 + i * 10ms);
  const auto out = drain(link);
  for (const auto& b : out) EXPECT_EQ(b.value, std::byte{0});  // at most stray delimiters
  EXPECT_EQ(link.stats().frames_in, 20u);
  EXPECT_EQ(link.stats().frames_lost, 20u);
}

TEST(LinkImpairment, LossDropsWholeFramesSoTheRestDecodeCleanly) {
  std::mt19937_64 rng{7};
  auto config = ideal();
  config.loss_probability = 0.5;
  LinkImpairment link(config, rng);
  for (std::uint16_t i = 0; i < 200; ++i) link.push(frame_bytes(i), kT0 + i * 10ms);
  protocol::FrameDecoder decoder;
  int frames = 0;
  for (const auto& b : drain(link)) {
    protocol::Frame f;
    if (decoder.push(b.value, f) == protocol::DecodeStatus::Frame) ++frames;
  }
  EXPECT_EQ(decoder.stats().crc_errors + decoder.stats().framing_errors, 0u);
  EXPECT_EQ(frames, 200 - static_cast<int>(link.stats().frames_lost));
  EXPECT_GT(frames, 50);
  EXPECT_LT(frames, 150);
}

TEST(LinkImpairment, CorruptionFlipsOneBitPerByte) {
  std::mt19937_64 rng{3};
  auto config = ideal();
  config.corrupt_probability = 1.0;
  LinkImpairment link(config, rng);
  const auto in = non_zero_bytes(64);
  link.push(in, kT0);
  const auto out = drain(link);
  ASSERT_EQ(out.size(), in.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    EXPECT_EQ(std::popcount(static_cast<unsigned>(in[i] ^ out[i].value)), 1) << i;
  }
  EXPECT_EQ(link.stats().bytes_corrupted, 64u);
}

TEST(LinkImpairment, OutageWindowDropsBytesOnlyInsideIt) {
  std::mt19937_64 rng{1};
  auto config = ideal(0.0);
  config.faults = {parse_fault_spec("link:drop@1-2")};
  LinkImpairment before_origin(config, rng);
  before_origin.push(non_zero_bytes(1), kT0 + 1500ms);  // no origin yet: no fault is active
  EXPECT_EQ(drain(before_origin).size(), 1u);
  LinkImpairment link(config, rng);
  link.set_fault_origin(kT0);
  link.push(non_zero_bytes(1), kT0 + 500ms);
  link.push(non_zero_bytes(1), kT0 + 1000ms);
  link.push(non_zero_bytes(1), kT0 + 1999ms);
  link.push(non_zero_bytes(1), kT0 + 2000ms);
  const auto out = drain(link);
  EXPECT_EQ(out.size(), 2u);  // the bytes at 0.5 s and 2.0 s (windows are [start, end))
  EXPECT_EQ(link.stats().bytes_outage, 2u);
}

TEST(LinkImpairment, LatencyFaultAddsToTheBaseLatency) {
  std::mt19937_64 rng{1};
  auto config = ideal(0.0);
  config.latency = 5ms;
  config.faults = {parse_fault_spec("link:latency=100@0-1")};
  LinkImpairment link(config, rng);
  link.set_fault_origin(kT0);
  link.push(non_zero_bytes(1), kT0 + 100ms);
  EXPECT_EQ(*link.next_delivery(), kT0 + 205ms);
}

TEST(LinkImpairment, LossFaultActsOnlyInItsWindow) {
  std::mt19937_64 rng{1};
  auto config = ideal();
  config.faults = {parse_fault_spec("link:loss=1@1-2")};
  LinkImpairment link(config, rng);
  link.set_fault_origin(kT0);
  for (int i = 0; i < 30; ++i)
    link.push(frame_bytes(static_cast<std::uint16_t>(i)), kT0 + i * 100ms);
  EXPECT_EQ(link.stats().frames_lost, 10u);  // the frames at 1.0 .. 1.9 s
}

TEST(LinkImpairment, JitterNeverReordersBytes) {
  std::mt19937_64 rng{5};
  auto config = ideal();
  config.latency = 5ms;
  config.jitter = 20ms;
  LinkImpairment link(config, rng);
  for (std::uint16_t i = 0; i < 100; ++i) link.push(frame_bytes(i), kT0 + i * 1ms);
  const auto out = drain(link);
  for (std::size_t i = 1; i < out.size(); ++i) EXPECT_LE(out[i - 1].at, out[i].at);
}

TEST(LinkImpairment, SameSeedSameImpairments) {
  auto config = ideal();
  config.latency = 5ms;
  config.jitter = 3ms;
  config.loss_probability = 0.2;
  config.corrupt_probability = 0.01;
  const auto run = [&](std::uint64_t seed) {
    std::mt19937_64 rng{seed};
    LinkImpairment link(config, rng);
    for (std::uint16_t i = 0; i < 200; ++i) link.push(frame_bytes(i), kT0 + i * 10ms);
    return drain(link);
  };
  EXPECT_EQ(run(11), run(11));
  EXPECT_NE(run(11), run(12));
}

TEST(LinkImpairment, FullQueueDropsAndCounts) {
  std::mt19937_64 rng{1};
  auto config = ideal();
  config.capacity_bytes = 10;
  LinkImpairment link(config, rng);
  link.push(non_zero_bytes(15), kT0);
  EXPECT_EQ(link.queued_bytes(), 10u);
  EXPECT_EQ(link.stats().bytes_overflow, 5u);
}

}  // namespace
}  // namespace hilstation::daemon
