#include "drivers/loopback_transport.hpp"

#include <gtest/gtest.h>

#include "test_support.hpp"

namespace hilstation::drivers {
namespace {

using test::bytes_of;
using test::run_until;

struct LoopbackFixture : ::testing::Test {
  boost::asio::io_context io;
  LoopbackTransport::Pair pair = LoopbackTransport::make_pair(io);
  LoopbackTransport& a = *pair.first;
  LoopbackTransport& b = *pair.second;
  std::vector<std::byte> received_by_b;
  std::vector<TransportError> errors_of_b;

  void SetUp() override {
    b.set_receive_handler([this](std::span<const std::byte> bytes) {
      received_by_b.insert(received_by_b.end(), bytes.begin(), bytes.end());
    });
    b.set_error_handler([this](const TransportError& error) { errors_of_b.push_back(error); });
  }
};

TEST_F(LoopbackFixture, DeliversBytesInOrder) {
  a.start();
  b.start();
  std::vector<std::byte> expected;
  for (int i = 0; i < 100; ++i) {
    const std::vector<std::byte> chunk(static_cast<std::size_t>(i % 7 + 1),
                                       static_cast<std::byte>(i));
    ASSERT_EQ(a.send(chunk), SendStatus::Ok);
    expected.insert(expected.end(), chunk.begin(), chunk.end());
  }
  ASSERT_TRUE(run_until(io, [&] { return received_by_b.size() == expected.size(); }));
  EXPECT_EQ(received_by_b, expected);
  EXPECT_EQ(a.counters().bytes_tx, expected.size());
  EXPECT_EQ(b.counters().bytes_rx, expected.size());
}

TEST_F(LoopbackFixture, RecordsEveryChunkSent) {
  a.send(bytes_of("one"));
  a.send(bytes_of("two"));
  const auto chunks = a.sent_chunks();
  ASSERT_EQ(chunks.size(), 2u);
  EXPECT_EQ(chunks[0], bytes_of("one"));
  EXPECT_EQ(chunks[1], bytes_of("two"));
  EXPECT_EQ(a.sent_bytes(), bytes_of("onetwo"));
  a.clear_sent();
  EXPECT_TRUE(a.sent_chunks().empty());
}

TEST_F(LoopbackFixture, HoldsBytesUntilStart) {
  a.send(bytes_of("early"));
  io.poll();
  EXPECT_TRUE(received_by_b.empty());
  b.start();
  ASSERT_TRUE(run_until(io, [&] { return received_by_b.size() == 5; }));
  EXPECT_EQ(received_by_b, bytes_of("early"));
}

TEST_F(LoopbackFixture, InjectedBytesReachTheReceiveHandler) {
  b.start();
  b.inject(bytes_of("from the wire"));
  ASSERT_TRUE(run_until(io, [&] { return !received_by_b.empty(); }));
  EXPECT_EQ(received_by_b, bytes_of("from the wire"));
  EXPECT_TRUE(a.sent_chunks().empty());
}

TEST_F(LoopbackFixture, SimulatedDeviceLossReportsOnceAndRefusesFurtherSends) {
  b.start();
  b.simulate_device_gone();
  ASSERT_TRUE(run_until(io, [&] { return !errors_of_b.empty(); }));
  ASSERT_EQ(errors_of_b.size(), 1u);
  EXPECT_EQ(errors_of_b[0].kind, TransportErrorKind::DeviceGone);
  EXPECT_NE(errors_of_b[0].message.find("loop:b"), std::string::npos);
  EXPECT_FALSE(b.is_open());
  EXPECT_EQ(b.send(bytes_of("x")), SendStatus::Error);
}

TEST_F(LoopbackFixture, NothingIsDeliveredAfterClose) {
  b.start();
  a.send(bytes_of("late"));
  b.close();
  io.poll();
  EXPECT_TRUE(received_by_b.empty());
  EXPECT_EQ(a.send(bytes_of("more")), SendStatus::Ok);  // nobody listening: dropped
  EXPECT_EQ(b.send(bytes_of("x")), SendStatus::Error);
}

TEST_F(LoopbackFixture, DeliveryOffModelsADeadLink) {
  b.start();
  a.set_delivery(false);
  EXPECT_EQ(a.send(bytes_of("lost")), SendStatus::Ok);
  io.poll();
  EXPECT_TRUE(received_by_b.empty());
  EXPECT_EQ(a.sent_chunks().size(), 1u);
}

TEST_F(LoopbackFixture, DeliversInOrderWithSeveralIoThreads) {
  a.start();
  b.start();
  std::vector<std::byte> expected;
  for (int i = 0; i < 2000; ++i) expected.push_back(static_cast<std::byte>(i & 0xff));
  std::mutex mutex;
  std::vector<std::byte> received;
  std::condition_variable done;
  b.set_receive_handler([&](std::span<const std::byte> bytes) {
    std::lock_guard lock(mutex);
    received.insert(received.end(), bytes.begin(), bytes.end());
    done.notify_all();
  });
  {
    test::IoThread t1(io);
    test::IoThread t2(io);
    for (std::size_t i = 0; i < expected.size(); i += 10) {
      ASSERT_EQ(a.send(std::span<const std::byte>(expected).subspan(i, 10)), SendStatus::Ok);
    }
    std::unique_lock lock(mutex);
    ASSERT_TRUE(
        done.wait_for(lock, test::kDeadline, [&] { return received.size() == expected.size(); }));
  }
  EXPECT_EQ(received, expected);
}

}  // namespace
}  // namespace hilstation::drivers
