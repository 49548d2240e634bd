#include "daemon/core/spsc_queue.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <memory>
#include <thread>

namespace hilstation::daemon {
namespace {

struct TelemetryRecord {
  std::uint64_t cycle = 0;
  double torque_cmd_Nm[3]{};
};

TEST(SpscQueue, PopsInPushOrder) {
  SpscQueue<int> queue(4);
  EXPECT_EQ(queue.capacity(), 4U);
  EXPECT_TRUE(queue.empty());
  EXPECT_FALSE(queue.try_pop().has_value());
  for (int i = 0; i < 3; ++i) {
    EXPECT_TRUE(queue.try_push(i));
  }
  EXPECT_EQ(queue.size(), 3U);
  for (int i = 0; i < 3; ++i) {
    const auto v = queue.try_pop();
    ASSERT_TRUE(v.has_value());
    EXPECT_EQ(*v, i);
  }
  EXPECT_TRUE(queue.empty());
}

TEST(SpscQueue, RefusesWhenFullAndCountsDrops) {
  SpscQueue<int> queue(3);
  EXPECT_TRUE(queue.try_push(1));
  EXPECT_TRUE(queue.try_push(2));
  EXPECT_TRUE(queue.try_push(3));
  EXPECT_FALSE(queue.try_push(4));
  EXPECT_FALSE(queue.try_push(5));
  EXPECT_EQ(queue.dropped(), 2U);
  EXPECT_EQ(queue.pushed(), 3U);
  int out = 0;
  ASSERT_TRUE(queue.try_pop(out));
  EXPECT_EQ(out, 1);  // the oldest survives; the newest were refused
  EXPECT_TRUE(queue.try_push(6));
  for (const int expected : {2, 3, 6}) {
    ASSERT_TRUE(queue.try_pop(out));
    EXPECT_EQ(out, expected);
  }
  EXPECT_FALSE(queue.try_pop(out));
}

TEST(SpscQueue, WrapsAroundManyTimes) {
  SpscQueue<std::uint64_t> queue(5);
  std::uint64_t next_out = 0;
  for (std::uint64_t i = 0; i < 1000; ++i) {
    ASSERT_TRUE(queue.try_push(i));
    if (i % 3 == 2) {
      while (const auto v = queue.try_pop()) {
        ASSERT_EQ(*v, next_out++);
      }
    }
  }
  while (const auto v = queue.try_pop()) {
    ASSERT_EQ(*v, next_out++);
  }
  EXPECT_EQ(next_out, 1000U);
  EXPECT_EQ(queue.dropped(), 0U);
}

TEST(SpscQueue, MovesMoveOnlyItems) {
  SpscQueue<std::unique_ptr<int>> queue(2);
  EXPECT_TRUE(queue.try_push(std::make_unique<int>(7)));
  const auto v = queue.try_pop();
  ASSERT_TRUE(v.has_value());
  ASSERT_NE(*v, nullptr);
  EXPECT_EQ(**v, 7);
}

TEST(SpscQueue, TwoThreadsKeepOrderAndAccountForEveryItem) {
  // A small ring and a producer that never waits, as on the control thread: some items are
  // dropped, and every item is either popped exactly once, in order, or counted as dropped.
  SpscQueue<TelemetryRecord> queue(64);
  constexpr std::uint64_t kItems = 500000;
  std::atomic<bool> producer_done{false};
  std::uint64_t popped = 0;
  std::uint64_t out_of_order = 0;
  std::uint64_t corrupt = 0;

  std::thread consumer([&] {
    TelemetryRecord record;
    std::uint64_t last = 0;
    bool first = true;
    for (;;) {
      if (queue.try_pop(record)) {
        if (!first && record.cycle <= last) {
          ++out_of_order;
        }
        if (record.torque_cmd_Nm[0] != static_cast<double>(record.cycle) ||
            record.torque_cmd_Nm[2] != -static_cast<double>(record.cycle)) {
          ++corrupt;
        }
        first = false;
        last = record.cycle;
        ++popped;
      } else if (producer_done.load(std::memory_order_acquire)) {
        if (!queue.try_pop(record)) {
          break;
        }
        // got one after all: account for it the same way
        if (!first && record.cycle <= last) {
          ++out_of_order;
        }
        last = record.cycle;
        first = false;
        ++popped;
      }
    }
  });

  std::uint64_t refused = 0;
  for (std::uint64_t i = 1; i <= kItems; ++i) {
    const double x = static_cast<double>(i);
    if (!queue.try_push(TelemetryRecord{.cycle = i, .torque_cmd_Nm = {x, 0.5 * x, -x}})) {
      ++refused;
    }
  }
  producer_done.store(true, std::memory_order_release);
  consumer.join();

  EXPECT_EQ(out_of_order, 0U);
  EXPECT_EQ(corrupt, 0U);
  EXPECT_EQ(queue.dropped(), refused);
  EXPECT_EQ(popped + queue.dropped(), kItems);
  EXPECT_EQ(queue.pushed(), popped);
  EXPECT_TRUE(queue.empty());
}

}  // namespace
}  // namespace hilstation::daemon
