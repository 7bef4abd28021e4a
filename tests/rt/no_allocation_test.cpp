// The per-cycle operations of the hand-offs and the real-time layer do not touch the heap.

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <vector>

#include "daemon/handoff/latest_value.hpp"
#include "daemon/handoff/snapshot.hpp"
#include "daemon/handoff/spsc_ring.hpp"
#include "daemon/rt/periodic_pacer.hpp"
#include "daemon/rt/thread_stats.hpp"
#include "tests/rt/fake_clock.hpp"
#include "tests/support/allocation_counter.hpp"

namespace cellguard {
namespace {

using testing::AllocationCounter;

struct Frame {
  std::array<double, 20> distances{};
  std::uint64_t id = 0;
};

TEST(NoAllocation, LatestValuePublishAndRead) {
  handoff::LatestValue<Frame> buffer;
  Frame frame;
  handoff::Sample<Frame> sample;
  const AllocationCounter counter;
  for (std::uint64_t k = 1; k <= 1000; ++k) {
    frame.id = k;
    buffer.publish(frame, static_cast<std::int64_t>(k));
    ASSERT_TRUE(buffer.try_read(sample));
    sample = buffer.read();
  }
  EXPECT_EQ(counter.count(), 0);
  EXPECT_EQ(sample.value.id, 1000U);
}

TEST(NoAllocation, RingPushAndPop) {
  handoff::SpscRing<Frame> ring(64);
  Frame frame, out;
  const AllocationCounter counter;
  for (int k = 0; k < 1000; ++k) {
    ring.try_push(frame);
    ring.try_push_with([k](Frame& slot) noexcept { slot.id = static_cast<std::uint64_t>(k); });
    ring.try_pop(out);
  }
  EXPECT_GT(ring.dropped(), 0U);  // full rings too
  EXPECT_EQ(counter.count(), 0);
}

TEST(NoAllocation, SnapshotAcquire) {
  handoff::SnapshotExchange<std::vector<double>> exchange;
  exchange.publish(std::vector<double>(100, 1.0));
  double sum = 0.0;
  {
    const AllocationCounter counter;
    for (int k = 0; k < 1000; ++k) sum += (*exchange.acquire())[0];
    EXPECT_EQ(counter.count(), 0);
  }
  exchange.publish(std::vector<double>(100, 2.0));  // the supervisor side allocates, off the cycle
  const AllocationCounter counter;
  sum += (*exchange.acquire())[0];
  EXPECT_EQ(counter.count(), 0);
  EXPECT_EQ(sum, 1002.0);
}

TEST(NoAllocation, PacerAndThreadStats) {
  rt::test::FakeClock clock;
  rt::PeriodicPacer pacer(clock, 4'000'000);
  handoff::LatestValue<rt::ThreadStats> out;
  rt::ThreadStatsRecorder recorder(out, 10);
  pacer.start();
  std::int64_t p99 = 0;
  const AllocationCounter counter;
  for (int k = 0; k < 1000; ++k) {
    const rt::PeriodicPacer::Release r = pacer.wait_next();
    clock.advance(k % 100 == 0 ? 5'000'000 : 200'000);  // an overrun now and then
    recorder.record_cycle(r.release_ns, r.wake_latency_ns, clock.now_ns() - r.woke_ns, r.skipped_releases,
                          r.consecutive_overruns);
    recorder.add_missed_messages();
  }
  p99 = out.read().value.compute.percentile_ns(0.99);
  EXPECT_EQ(counter.count(), 0);
  EXPECT_GT(p99, 0);
  EXPECT_GT(recorder.stats().overruns, 0U);
}

}  // namespace
}  // namespace cellguard
