#include "daemon/rt/wake_signal.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "daemon/rt/monotonic_clock.hpp"

namespace cellguard::rt {
namespace {

std::int64_t now() { return system_monotonic_clock().now_ns(); }

TEST(WakeSignal, PendingPostWakesAtOnceAndIsCoalesced) {
  WakeSignal signal;
  signal.post();
  signal.post();
  signal.post();
  EXPECT_EQ(signal.wait_until(now() + 1'000'000'000), WakeSignal::Wait::kSignalled);
  // The three posts gave one wake-up: the next wait times out.
  EXPECT_EQ(signal.wait_until(now() + 1'000'000), WakeSignal::Wait::kTimedOut);
}

TEST(WakeSignal, TimesOutAtTheAbsoluteDeadline) {
  WakeSignal signal;
  const std::int64_t deadline = now() + 2'000'000;
  EXPECT_EQ(signal.wait_until(deadline), WakeSignal::Wait::kTimedOut);
  EXPECT_GE(now(), deadline);
  EXPECT_EQ(signal.wait_until(now() - 1'000), WakeSignal::Wait::kTimedOut);  // a deadline in the past
}

TEST(WakeSignal, TryConsumeDrainsWithoutBlocking) {
  WakeSignal signal;
  EXPECT_FALSE(signal.try_consume());
  signal.post();
  signal.post();
  EXPECT_TRUE(signal.try_consume());
  EXPECT_FALSE(signal.try_consume());
}

TEST(WakeSignal, AnotherThreadWakesTheWaiter) {
  WakeSignal ready, wake;
  std::atomic<bool> posted{false};
  std::thread poster([&] {
    ready.wait_until(now() + 10'000'000'000);
    posted = true;
    wake.post();
  });
  ready.post();
  // A generous deadline: the wait ends by the post, not by the timeout.
  EXPECT_EQ(wake.wait_until(now() + 10'000'000'000), WakeSignal::Wait::kSignalled);
  EXPECT_TRUE(posted);
  poster.join();
}

}  // namespace
}  // namespace cellguard::rt
