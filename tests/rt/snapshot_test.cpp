#include "daemon/handoff/snapshot.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <numeric>
#include <string>
#include <thread>
#include <vector>

namespace cellguard::handoff {
namespace {

// A configuration-like snapshot with heap-owned contents, so that a use after free shows under ASan and
// a mixture of two snapshots fails the check.
struct Config {
  std::uint64_t id = 0;
  std::vector<double> gains;
  std::string name;
};

Config make_config(std::uint64_t id) {
  Config c;
  c.id = id;
  c.gains.assign(1 + id % 17, static_cast<double>(id));
  c.name = "config-" + std::to_string(id);
  return c;
}

bool consistent(const Config& c) {
  if (c.gains.size() != 1 + c.id % 17 || c.name != "config-" + std::to_string(c.id)) return false;
  for (double g : c.gains) {
    if (g != static_cast<double>(c.id)) return false;
  }
  return true;
}

TEST(SnapshotExchange, NothingPublishedGivesAnEmptyView) {
  SnapshotExchange<Config> exchange;
  const SnapshotView<Config> view = exchange.acquire();
  EXPECT_FALSE(view);
  EXPECT_EQ(view.version, 0U);
  EXPECT_EQ(exchange.reader_version(), 0U);
}

TEST(SnapshotExchange, ReaderSeesNewSnapshotAtItsNextAcquire) {
  SnapshotExchange<Config> exchange;
  EXPECT_EQ(exchange.publish(make_config(1)), 1U);
  SnapshotView<Config> view = exchange.acquire();
  ASSERT_TRUE(view);
  EXPECT_EQ(view.version, 1U);
  EXPECT_EQ(view->id, 1U);

  EXPECT_EQ(exchange.publish(make_config(2)), 2U);
  // The reader has not reached a cycle boundary: its snapshot stays valid and is not freed.
  EXPECT_EQ(view->name, "config-1");
  EXPECT_EQ(exchange.retained(), 2U);
  EXPECT_EQ(exchange.collect(), 0U);

  view = exchange.acquire();
  EXPECT_EQ(view.version, 2U);
  EXPECT_EQ(view->id, 2U);
  EXPECT_EQ(exchange.reader_version(), 2U);
  EXPECT_EQ(exchange.collect(), 1U);  // version 1 is no longer used
  EXPECT_EQ(exchange.retained(), 1U);
}

TEST(SnapshotExchange, SnapshotsPileUpOnlyWhileTheReaderStays) {
  SnapshotExchange<Config> exchange;
  exchange.publish(make_config(1));
  ASSERT_EQ(exchange.acquire().version, 1U);
  for (std::uint64_t id = 2; id <= 5; ++id) exchange.publish(make_config(id));
  EXPECT_EQ(exchange.retained(), 5U);  // the reader still holds version 1
  EXPECT_EQ(exchange.published_version(), 5U);
  EXPECT_EQ(exchange.acquire().version, 5U);  // skips straight to the newest
  exchange.collect();
  EXPECT_EQ(exchange.retained(), 1U);
}

TEST(SnapshotExchange, BeforeTheFirstAcquireNothingIsFreed) {
  SnapshotExchange<Config> exchange;
  exchange.publish(make_config(1));
  exchange.publish(make_config(2));
  EXPECT_EQ(exchange.retained(), 2U);  // the reader may have loaded version 1 already
}

// The supervisor publishes and collects while a reader thread acquires at its "cycle boundaries" and
// reads the whole snapshot in between. Nothing it reads may be freed (ASan) or mixed, and versions never
// go back. The supervisor publishes until the reader has switched snapshots many times (progress, not
// time).
TEST(SnapshotExchange, ConcurrentSwapsWithAReaderThread) {
  constexpr std::uint64_t kChanges = 2'000;
  constexpr std::uint64_t kMaxPublishes = 10'000'000;
  SnapshotExchange<Config> exchange;
  exchange.publish(make_config(1));
  std::atomic<bool> done{false};
  std::atomic<std::uint64_t> changes{0};
  std::uint64_t cycles = 0, inconsistent = 0, backwards = 0;
  std::thread reader([&] {
    std::uint64_t last = 0;
    while (!done.load(std::memory_order_acquire)) {
      const SnapshotView<Config> view = exchange.acquire();
      if (!view) continue;
      if (view.version < last) ++backwards;
      if (view.version != last) changes.fetch_add(1, std::memory_order_relaxed);
      last = view.version;
      // A cycle's worth of use: read everything twice.
      for (int pass = 0; pass < 2; ++pass) {
        if (!consistent(*view) || view->id != view.version) ++inconsistent;
      }
      ++cycles;
    }
  });
  std::uint64_t id = 1;
  while (changes.load(std::memory_order_relaxed) < kChanges && id < kMaxPublishes) {
    exchange.publish(make_config(++id));
  }
  // Let the reader reach the last version, then stop it.
  while (exchange.reader_version() != id) std::this_thread::yield();
  done.store(true, std::memory_order_release);
  reader.join();

  EXPECT_GT(cycles, 0U);
  EXPECT_GE(changes.load(), kChanges);
  EXPECT_EQ(inconsistent, 0U);
  EXPECT_EQ(backwards, 0U);
  exchange.collect();
  EXPECT_EQ(exchange.retained(), 1U);
}

}  // namespace
}  // namespace cellguard::handoff
