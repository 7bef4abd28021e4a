#include "daemon/rt/thread_stats.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace cellguard::rt {
namespace {

TEST(LatencyHistogram, BinsCoverOneMicrosecondToOneHundredMilliseconds) {
  EXPECT_EQ(LatencyHistogram::bin_of(0), 0U);
  EXPECT_EQ(LatencyHistogram::bin_of(999), 0U);  // underflow
  EXPECT_EQ(LatencyHistogram::bin_of(1'000), 1U);
  EXPECT_EQ(LatencyHistogram::bin_of(1'199), 1U);
  EXPECT_EQ(LatencyHistogram::bin_of(1'200), 2U);
  EXPECT_EQ(LatencyHistogram::bin_of(10'000), 11U);  // a decade is 10 bins
  EXPECT_EQ(LatencyHistogram::bin_of(99'999'999), LatencyHistogram::kBins - 2);
  EXPECT_EQ(LatencyHistogram::bin_of(100'000'000), LatencyHistogram::kBins - 1);  // overflow
  EXPECT_EQ(LatencyHistogram::bin_of(5'000'000'000), LatencyHistogram::kBins - 1);
  for (std::size_t i = 1; i < LatencyHistogram::kBins; ++i) {
    EXPECT_LT(LatencyHistogram::bin_lower_ns(i - 1), LatencyHistogram::bin_lower_ns(i));
    EXPECT_EQ(LatencyHistogram::bin_upper_ns(i - 1), LatencyHistogram::bin_lower_ns(i));
    // Every value of a bin maps to it.
    EXPECT_EQ(LatencyHistogram::bin_of(LatencyHistogram::bin_lower_ns(i)), i);
    EXPECT_EQ(LatencyHistogram::bin_of(LatencyHistogram::bin_upper_ns(i - 1) - 1), i - 1);
  }
}

TEST(LatencyHistogram, CountsMinMaxMean) {
  LatencyHistogram h;
  EXPECT_EQ(h.count(), 0U);
  EXPECT_EQ(h.percentile_ns(0.99), 0);
  for (std::int64_t ns : {3'000, 1'500, 40'000, -5}) h.record(ns);
  EXPECT_EQ(h.count(), 4U);
  EXPECT_EQ(h.min_ns(), 0);  // the negative one counts as 0
  EXPECT_EQ(h.max_ns(), 40'000);
  EXPECT_DOUBLE_EQ(h.mean_ns(), (3'000 + 1'500 + 40'000) / 4.0);
  EXPECT_EQ(h.bin_count(0), 1U);
  EXPECT_EQ(h.bin_count(LatencyHistogram::bin_of(1'500)), 1U);
  h.reset();
  EXPECT_EQ(h.count(), 0U);
  EXPECT_EQ(h.max_ns(), 0);
}

// Percentiles are upper bounds within one bin: never below the exact quantile, at most one bin width
// (a factor 4/3 with these edges) above it, never above the maximum.
TEST(LatencyHistogram, PercentilesBoundTheExactQuantilesFromAbove) {
  std::mt19937_64 rng(7);
  std::lognormal_distribution<double> dist(std::log(20'000.0), 1.0);  // around 20 us, long tail
  LatencyHistogram h;
  std::vector<std::int64_t> samples;
  for (int i = 0; i < 20'000; ++i) {
    const auto ns = static_cast<std::int64_t>(dist(rng));
    samples.push_back(ns);
    h.record(ns);
  }
  std::sort(samples.begin(), samples.end());
  for (double q : {0.0, 0.1, 0.5, 0.9, 0.99, 0.999, 1.0}) {
    const std::size_t rank =
        std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(q * samples.size())));
    const std::int64_t exact = samples[rank - 1];
    const std::int64_t estimate = h.percentile_ns(q);
    EXPECT_GE(estimate, exact) << q;
    EXPECT_LE(estimate, h.max_ns()) << q;
    if (exact >= 1'000 && exact < 100'000'000) {
      EXPECT_LE(estimate, exact * 4 / 3 + 1) << q;
    }
  }
  EXPECT_EQ(h.percentile_ns(1.0), samples.back());
}

TEST(LatencyHistogram, PercentileOfASingleBinIsClampedToTheObservedRange) {
  LatencyHistogram h;
  for (int i = 0; i < 10; ++i) h.record(52'000);  // bin [50 us, 60 us)
  EXPECT_EQ(h.percentile_ns(0.5), 52'000);
  EXPECT_EQ(h.percentile_ns(0.99), 52'000);
}

TEST(ThreadStatsRecorder, PublishesEveryNCyclesAConsistentCopy) {
  handoff::LatestValue<ThreadStats> out;
  ThreadStatsRecorder recorder(out, 4);
  for (int k = 0; k < 3; ++k) recorder.record_cycle(1'000 * k, 10'000, 200'000);
  EXPECT_EQ(out.sequence(), 0U);
  recorder.record_cycle(3'000, 12'000, 2'500'000, 2, 1);  // an overrun before this cycle: 2 releases lost
  EXPECT_EQ(out.sequence(), 1U);
  recorder.add_missed_messages(3);
  recorder.set_dropped_records(7);

  const handoff::Sample<ThreadStats> sample = out.read();
  EXPECT_EQ(sample.timestamp_ns, 3'000);
  const ThreadStats& s = sample.value;
  EXPECT_EQ(s.cycles, 4U);
  EXPECT_EQ(s.wake_latency.count(), 4U);
  EXPECT_EQ(s.compute.count(), 4U);
  EXPECT_EQ(s.compute.max_ns(), 2'500'000);
  EXPECT_EQ(s.overruns, 1U);
  EXPECT_EQ(s.skipped_releases, 2U);
  EXPECT_EQ(s.max_consecutive_overruns, 1U);
  EXPECT_EQ(s.missed_messages, 0U);  // counted after the publication
  EXPECT_EQ(s.last_cycle_ns, 3'000);

  recorder.publish(9'000);
  EXPECT_EQ(out.read().value.missed_messages, 3U);
  EXPECT_EQ(out.read().value.dropped_records, 7U);
}

TEST(ThreadStatsFormat, NamesTheThreadAndGivesPercentilesInMicroseconds) {
  handoff::LatestValue<ThreadStats> out;
  ThreadStatsRecorder recorder(out, 1);
  for (int k = 0; k < 100; ++k) recorder.record_cycle(k, 1'000 * (k + 1), 300'000);
  recorder.add_dropped_records(5);
  const std::string text = format_thread_stats("control", recorder.stats());
  EXPECT_NE(text.find("control: 100 cycles"), std::string::npos) << text;
  EXPECT_NE(text.find("dropped records 5"), std::string::npos) << text;
  EXPECT_NE(text.find("wake-up latency us: min 1.0"), std::string::npos) << text;
  EXPECT_NE(text.find("max 100.0"), std::string::npos) << text;
  EXPECT_NE(text.find("p99 <= 100.0"), std::string::npos) << text;  // bin [80, 100) us, clamped to max
  EXPECT_NE(text.find("compute us:         min 300.0"), std::string::npos) << text;

  EXPECT_NE(format_thread_stats("sensor", ThreadStats{}).find("no samples"), std::string::npos);
}

}  // namespace
}  // namespace cellguard::rt
