#include "drivers/latest_value.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <thread>

namespace hilstation::drivers {
namespace {

struct WheelSpeeds {
  double wheel_speed_rad_s[4]{};
  std::int64_t t_sample_ns = 0;
};

TEST(LatestValue, EmptyUntilTheFirstSet) {
  LatestValue<WheelSpeeds> box;
  EXPECT_FALSE(box.try_get().has_value());
  EXPECT_EQ(box.generation(), 0U);
}

TEST(LatestValue, GenerationTellsFreshFromStale) {
  LatestValue<WheelSpeeds> box;
  box.set(WheelSpeeds{.wheel_speed_rad_s = {1, 2, 3, 4}, .t_sample_ns = 10});
  const auto first = box.try_get();
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(first->generation, 1U);
  EXPECT_EQ(first->value.t_sample_ns, 10);
  EXPECT_EQ(first->value.wheel_speed_rad_s[3], 4.0);

  // Nothing new: the value is still there (stale), try_get_newer says so.
  const auto again = box.try_get();
  ASSERT_TRUE(again.has_value());
  EXPECT_EQ(again->generation, first->generation);
  EXPECT_FALSE(box.try_get_newer(first->generation).has_value());

  box.set(WheelSpeeds{.t_sample_ns = 20});
  const auto fresh = box.try_get_newer(first->generation);
  ASSERT_TRUE(fresh.has_value());
  EXPECT_EQ(fresh->generation, 2U);
  EXPECT_EQ(fresh->value.t_sample_ns, 20);
  EXPECT_EQ(box.generation(), 2U);
}

TEST(LatestValue, HandlesSizesThatAreNotAMultipleOfEightBytes) {
  struct Odd {
    std::uint8_t bytes[13]{};
  };
  LatestValue<Odd> box;
  Odd v;
  for (std::uint8_t i = 0; i < 13; ++i) {
    v.bytes[i] = static_cast<std::uint8_t>(i * 17 + 1);
  }
  box.set(v);
  const auto got = box.try_get();
  ASSERT_TRUE(got.has_value());
  for (int i = 0; i < 13; ++i) {
    EXPECT_EQ(got->value.bytes[i], v.bytes[i]);
  }
}

// Every field is derived from `n`, so a reader can check consistency: a torn read mixes fields
// from two different writes.
struct Consistent {
  std::uint64_t n = 0;
  std::uint64_t n_squared = 0;
  double n_as_double = 0.0;
  std::uint64_t not_n = ~std::uint64_t{0};
  std::uint64_t filler[12]{};  // makes the copy long enough to be interrupted
  std::uint64_t n_again = 0;
};

Consistent make_consistent(std::uint64_t n) {
  Consistent c;
  c.n = n;
  c.n_squared = n * n;
  c.n_as_double = static_cast<double>(n);
  c.not_n = ~n;
  for (auto& f : c.filler) {
    f = n ^ 0x5555555555555555ULL;
  }
  c.n_again = n;
  return c;
}

bool is_consistent(const Consistent& c) {
  for (const auto f : c.filler) {
    if (f != (c.n ^ 0x5555555555555555ULL)) {
      return false;
    }
  }
  return c.n_squared == c.n * c.n && c.n_as_double == static_cast<double>(c.n) && c.not_n == ~c.n &&
         c.n_again == c.n;
}

TEST(LatestValue, ConcurrentReadersNeverSeeATornValue) {
  // No timing assumption (design.md §9): the writer waits until both readers run, then keeps
  // overwriting until it has written kMinWrites values and the readers have completed kMinReads
  // reads between them, however long a busy machine takes to schedule them.
  LatestValue<Consistent> box;
  constexpr std::uint64_t kMinWrites = 200000;
  constexpr std::uint64_t kMinReads = 20000;
  std::atomic<bool> done{false};
  std::atomic<int> readers_started{0};
  std::atomic<std::uint64_t> reads{0};
  std::atomic<std::uint64_t> torn{0};
  std::atomic<std::uint64_t> backwards{0};

  auto reader = [&] {
    readers_started.fetch_add(1);
    std::uint64_t last_generation = 0;
    std::uint64_t last_n = 0;
    while (!done.load(std::memory_order_acquire)) {
      const auto v = box.try_get();
      if (!v) {
        continue;
      }
      reads.fetch_add(1, std::memory_order_relaxed);
      if (!is_consistent(v->value)) {
        torn.fetch_add(1, std::memory_order_relaxed);
      }
      // Generations and values only move forward, and the generation matches the write count.
      if (v->generation < last_generation || v->value.n < last_n || v->generation != v->value.n) {
        backwards.fetch_add(1, std::memory_order_relaxed);
      }
      last_generation = v->generation;
      last_n = v->value.n;
    }
  };
  std::thread r1(reader);
  std::thread r2(reader);
  while (readers_started.load() < 2) {
    std::this_thread::yield();
  }
  std::uint64_t n = 0;
  while (n < kMinWrites || reads.load(std::memory_order_relaxed) < kMinReads) {
    box.set(make_consistent(++n));
  }
  done.store(true, std::memory_order_release);
  r1.join();
  r2.join();

  EXPECT_EQ(torn.load(), 0U);
  EXPECT_EQ(backwards.load(), 0U);
  EXPECT_GE(reads.load(), kMinReads);
  const auto last = box.try_get();
  ASSERT_TRUE(last.has_value());
  EXPECT_EQ(last->value.n, n);
  EXPECT_EQ(last->generation, n);
}

}  // namespace
}  // namespace hilstation::drivers
