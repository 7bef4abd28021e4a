#include "daemon/rt/periodic_pacer.hpp"

#include <gtest/gtest.h>

#include "tests/rt/fake_clock.hpp"

namespace cellguard::rt {
namespace {

constexpr std::int64_t kPeriod = 4'000'000;  // 250 Hz
constexpr std::int64_t kStart = 1'000'000'000;

TEST(PeriodicPacer, ReleasesOnAbsoluteBoundaries) {
  test::FakeClock clock(kStart);
  PeriodicPacer pacer(clock, kPeriod);
  pacer.start();
  for (std::uint64_t k = 0; k < 5; ++k) {
    const PeriodicPacer::Release r = pacer.wait_next();
    EXPECT_EQ(r.cycle, k);
    EXPECT_EQ(r.release_ns, kStart + static_cast<std::int64_t>(k + 1) * kPeriod);
    EXPECT_EQ(r.skipped_releases, 0U);
    EXPECT_EQ(r.consecutive_overruns, 0U);
    clock.advance(1'000'000);  // the body: 1 ms
  }
  EXPECT_EQ(pacer.cycles(), 5U);
  EXPECT_EQ(pacer.overruns(), 0U);
  EXPECT_EQ(clock.sleeps(), 5);
}

TEST(PeriodicPacer, WakeUpLatencyIsReportedAndDoesNotShiftLaterReleases) {
  test::FakeClock clock(kStart);
  clock.set_wake_latency(50'000);
  PeriodicPacer pacer(clock, kPeriod);
  pacer.start_at(kStart + kPeriod);
  for (std::int64_t k = 1; k <= 4; ++k) {
    const PeriodicPacer::Release r = pacer.wait_next();
    EXPECT_EQ(r.release_ns, kStart + k * kPeriod);  // no drift
    EXPECT_EQ(r.woke_ns, r.release_ns + 50'000);
    EXPECT_EQ(r.wake_latency_ns, 50'000);
  }
  EXPECT_EQ(pacer.overruns(), 0U);
}

TEST(PeriodicPacer, AnOverrunSkipsToTheNextBoundaryInsteadOfBursting) {
  test::FakeClock clock(kStart);
  PeriodicPacer pacer(clock, kPeriod);
  pacer.start_at(kStart);
  const PeriodicPacer::Release first = pacer.wait_next();
  EXPECT_EQ(first.release_ns, kStart);
  clock.advance(kPeriod + kPeriod / 2);  // the body takes 1.5 periods: release kStart + P is lost

  const PeriodicPacer::Release late = pacer.wait_next();
  EXPECT_EQ(late.release_ns, kStart + 2 * kPeriod);
  EXPECT_EQ(late.skipped_releases, 1U);
  EXPECT_EQ(late.consecutive_overruns, 1U);
  EXPECT_EQ(late.cycle, 1U);
  EXPECT_EQ(pacer.overruns(), 1U);
  EXPECT_EQ(pacer.skipped_releases(), 1U);

  // Back on time: the next release follows one period later and the run of overruns ends.
  clock.advance(1'000);
  const PeriodicPacer::Release next = pacer.wait_next();
  EXPECT_EQ(next.release_ns, kStart + 3 * kPeriod);
  EXPECT_EQ(next.skipped_releases, 0U);
  EXPECT_EQ(next.consecutive_overruns, 0U);
  EXPECT_EQ(pacer.consecutive_overruns(), 0U);
}

TEST(PeriodicPacer, ALongOverrunLosesEveryBoundaryItCrossed) {
  test::FakeClock clock(kStart);
  PeriodicPacer pacer(clock, kPeriod);
  pacer.start_at(kStart);
  pacer.wait_next();
  clock.advance(3 * kPeriod + kPeriod / 5);  // 3.2 periods: boundaries +1, +2, +3 lie before now
  const PeriodicPacer::Release r = pacer.wait_next();
  EXPECT_EQ(r.skipped_releases, 3U);
  EXPECT_EQ(r.release_ns, kStart + 4 * kPeriod);
  EXPECT_EQ(pacer.overruns(), 1U);  // one overrun, three releases lost
  EXPECT_EQ(pacer.skipped_releases(), 3U);
}

TEST(PeriodicPacer, FinishingExactlyOnTheBoundaryIsOnTime) {
  test::FakeClock clock(kStart);
  PeriodicPacer pacer(clock, kPeriod);
  pacer.start_at(kStart);
  pacer.wait_next();
  clock.advance(kPeriod);
  const PeriodicPacer::Release r = pacer.wait_next();
  EXPECT_EQ(r.release_ns, kStart + kPeriod);
  EXPECT_EQ(r.skipped_releases, 0U);
  EXPECT_EQ(r.wake_latency_ns, 0);
  EXPECT_EQ(pacer.overruns(), 0U);
}

TEST(PeriodicPacer, ConsecutiveOverrunsAreCountedInARow) {
  test::FakeClock clock(kStart);
  PeriodicPacer pacer(clock, kPeriod);
  pacer.start_at(kStart);
  pacer.wait_next();
  for (std::uint32_t n = 1; n <= 4; ++n) {
    clock.advance(kPeriod + 1);  // every body just over one period
    const PeriodicPacer::Release r = pacer.wait_next();
    EXPECT_EQ(r.consecutive_overruns, n);
    EXPECT_EQ(r.skipped_releases, 1U);
  }
  EXPECT_EQ(pacer.overruns(), 4U);
}

TEST(PeriodicPacer, WakingLateThroughABoundaryCountsAtTheNextWait) {
  test::FakeClock clock(kStart);
  PeriodicPacer pacer(clock, kPeriod);
  pacer.start_at(kStart + kPeriod);
  clock.set_wake_latency(kPeriod + 10);  // the thread was held off past the following boundary too
  const PeriodicPacer::Release r = pacer.wait_next();
  EXPECT_EQ(r.wake_latency_ns, kPeriod + 10);
  clock.set_wake_latency(0);
  const PeriodicPacer::Release after = pacer.wait_next();
  EXPECT_EQ(after.skipped_releases, 1U);
  EXPECT_EQ(after.release_ns, kStart + 3 * kPeriod);
}

TEST(PeriodicPacer, RephaseFollowsAnExternalEvent) {
  test::FakeClock clock(kStart);
  PeriodicPacer pacer(clock, kPeriod);
  pacer.start_at(kStart);
  pacer.wait_next();
  pacer.rephase(kStart + 1'234'567);  // e.g. the robot state arrived then
  EXPECT_EQ(pacer.next_release_ns(), kStart + 1'234'567 + kPeriod);
  EXPECT_EQ(pacer.wait_next().release_ns, kStart + 1'234'567 + kPeriod);
}

TEST(PeriodicPacer, SystemClockSleepsToAnAbsoluteDeadline) {
  MonotonicClock& clock = system_monotonic_clock();
  const std::int64_t deadline = clock.now_ns() + 200'000;
  clock.sleep_until_ns(deadline);
  EXPECT_GE(clock.now_ns(), deadline);
}

}  // namespace
}  // namespace cellguard::rt
