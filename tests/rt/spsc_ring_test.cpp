#include "daemon/handoff/spsc_ring.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <stdexcept>
#include <thread>

namespace cellguard::handoff {
namespace {

TEST(SpscRing, CapacityMustBeAPowerOfTwo) {
  for (std::size_t bad : {0U, 1U, 3U, 6U, 1000U}) {
    EXPECT_THROW(SpscRing<int>{bad}, std::invalid_argument) << bad;
  }
  for (std::size_t good : {2U, 4U, 1024U}) {
    SpscRing<int> ring(good);
    EXPECT_EQ(ring.capacity(), good);
  }
}

TEST(SpscRing, FifoOrderFullAndEmpty) {
  SpscRing<int> ring(4);
  int out = -1;
  EXPECT_TRUE(ring.empty());
  EXPECT_FALSE(ring.try_pop(out));
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(ring.try_push(i));
  EXPECT_EQ(ring.size(), 4U);
  EXPECT_FALSE(ring.try_push(99));  // full: dropped and counted
  EXPECT_FALSE(ring.try_push(100));
  EXPECT_EQ(ring.dropped(), 2U);
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(ring.try_pop(out));
    EXPECT_EQ(out, i);
  }
  EXPECT_FALSE(ring.try_pop(out));
  EXPECT_TRUE(ring.empty());
  EXPECT_EQ(ring.pushed(), 4U);
  EXPECT_EQ(ring.popped(), 4U);
}

TEST(SpscRing, WrapsAroundManyTimes) {
  SpscRing<std::uint64_t> ring(8);
  std::uint64_t next_in = 0, next_out = 0, out = 0;
  for (int round = 0; round < 1000; ++round) {
    const int n = 1 + round % 8;
    for (int i = 0; i < n; ++i) ASSERT_TRUE(ring.try_push(next_in++));
    for (int i = 0; i < n; ++i) {
      ASSERT_TRUE(ring.try_pop(out));
      ASSERT_EQ(out, next_out++);
    }
  }
  EXPECT_EQ(ring.dropped(), 0U);
}

TEST(SpscRing, PushWithFillsTheSlotInPlace) {
  struct Record {
    std::array<double, 8> values{};
  };
  SpscRing<Record> ring(2);
  EXPECT_TRUE(ring.try_push_with([](Record& r) noexcept { r.values.fill(1.5); }));
  EXPECT_TRUE(ring.try_push_with([](Record& r) noexcept { r.values.fill(2.5); }));
  bool called = false;
  EXPECT_FALSE(ring.try_push_with([&called](Record&) noexcept { called = true; }));
  EXPECT_FALSE(called);  // a full ring does not hand out a slot
  Record out;
  ASSERT_TRUE(ring.try_pop(out));
  EXPECT_EQ(out.values[7], 1.5);
  ASSERT_TRUE(ring.try_pop(out));
  EXPECT_EQ(out.values[0], 2.5);
}

// A producer that never waits against a consumer that pops as fast as it can: everything that was
// accepted arrives once, in order; everything else is counted as dropped.
TEST(SpscRing, ConcurrentProducerAndConsumerKeepOrderAndCountDrops) {
  constexpr std::uint64_t kItems = 500'000;
  struct Item {
    std::uint64_t id = 0;
    std::uint64_t check = 0;
  };
  SpscRing<Item> ring(64);
  std::uint64_t received = 0, out_of_order = 0, corrupt = 0, last = 0;
  std::atomic<bool> consumer_running{false};
  std::thread consumer([&] {
    Item item;
    consumer_running.store(true);
    while (true) {
      if (!ring.try_pop(item)) {
        if (ring.pushed() + ring.dropped() == kItems && ring.empty()) break;
        continue;
      }
      if (item.id <= last) ++out_of_order;
      if (item.check != ~item.id) ++corrupt;
      last = item.id;
      ++received;
    }
  });
  while (!consumer_running.load()) std::this_thread::yield();  // so that both sides really overlap
  std::uint64_t accepted = 0;
  for (std::uint64_t id = 1; id <= kItems; ++id) {
    if (ring.try_push(Item{id, ~id})) ++accepted;
  }
  consumer.join();
  EXPECT_EQ(out_of_order, 0U);
  EXPECT_EQ(corrupt, 0U);
  EXPECT_EQ(received, accepted);
  EXPECT_EQ(accepted + ring.dropped(), kItems);
}

// A producer that retries when full loses nothing.
TEST(SpscRing, ConcurrentRetryingProducerLosesNothing) {
  constexpr std::uint64_t kItems = 300'000;
  SpscRing<std::uint64_t> ring(16);
  std::uint64_t sum = 0, count = 0, out_of_order = 0;
  std::thread consumer([&] {
    std::uint64_t value = 0, expected = 1;
    while (count < kItems) {
      if (!ring.try_pop(value)) {
        std::this_thread::yield();
        continue;
      }
      if (value != expected) ++out_of_order;
      expected = value + 1;
      sum += value;
      ++count;
    }
  });
  std::uint64_t refused = 0;
  for (std::uint64_t v = 1; v <= kItems; ++v) {
    while (!ring.try_push(v)) {
      ++refused;
      std::this_thread::yield();
    }
  }
  consumer.join();
  EXPECT_EQ(out_of_order, 0U);
  EXPECT_EQ(sum, kItems * (kItems + 1) / 2);
  EXPECT_EQ(ring.dropped(), refused);  // every refused push counts as a drop
}

}  // namespace
}  // namespace cellguard::handoff
