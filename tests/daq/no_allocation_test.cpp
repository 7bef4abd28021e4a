// Proves that read_scan never touches the heap after start(), also through partial reads and overrun
// recoveries: every heap allocation is counted (tests/support/allocation_counter).

#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <memory>
#include <new>

#include "drivers/daq/replay_scan_source.hpp"
#include "source_fixture.hpp"
#include "tests/support/allocation_counter.hpp"

namespace cellguard::daq::test {
namespace {

using cellguard::testing::AllocationCounter;

// The counter must see allocations, or the zero below would prove nothing.
TEST(DaqNoAllocation, CounterSeesHeapAllocations) {
  const AllocationCounter counter;
  auto p = std::make_unique<std::array<double, 6>>();
  auto v = std::make_unique<std::uint8_t[]>(100);
  EXPECT_EQ(counter.count(), 2);
  p->fill(1.0);
  v[0] = 1;
}

// An endless stream in 37-byte reads (a read ends inside a scan, and inside a sample, most of the time),
// with an EPIPE overrun and re-arm every 500 reads.
void stream_in_pieces(SourceFixture& f) {
  f.fake->stream = true;
  f.fake->stream_chunk_bytes = 37;
  f.fake->stream_overrun_every = 500;
}

// 20 000 scans of the streamed data.
TEST(DaqNoAllocation, ComediReadScanAfterStart) {
  SourceFixture f;
  stream_in_pieces(f);
  ASSERT_EQ(f.source->start(), DaqError::ok) << f.source->error_message();
  Scan scan;
  std::size_t valid = 0;
  std::size_t invalid = 0;
  const AllocationCounter counter;
  for (int i = 0; i < 20'000; ++i) {
    const DaqError e = f.source->read_scan(scan);
    if (e != DaqError::ok) {
      ADD_FAILURE() << message(e);
      break;
    }
    (scan.valid ? valid : invalid) += 1;
  }
  EXPECT_EQ(counter.count(), 0);
  EXPECT_GT(f.source->counters().overruns, 10U);
  EXPECT_EQ(invalid, f.source->counters().overruns);
  EXPECT_GT(f.source->counters().partial_reads, 1000U);
  EXPECT_EQ(valid + invalid, 20'000U);
}

// The same with a board's 64 single-ended channels in one scan.
TEST(DaqNoAllocation, ComediReadScanAfterStartWith64Channels) {
  DaqConfig config;
  config.channels.clear();
  for (unsigned c = 0; c < kBoardChannels; ++c) config.channels.push_back(c);
  SourceFixture f(config);
  stream_in_pieces(f);
  ASSERT_EQ(f.source->start(), DaqError::ok) << f.source->error_message();
  Scan scan;
  std::size_t scans = 0;
  const AllocationCounter counter;
  for (int i = 0; i < 20'000; ++i) {
    if (f.source->read_scan(scan) != DaqError::ok) break;
    ++scans;
  }
  EXPECT_EQ(counter.count(), 0);
  EXPECT_EQ(scans, 20'000U);
  EXPECT_EQ(scan.channel_count, 64);
  EXPECT_GT(f.source->counters().overruns, 0U);
}

// The generated data arrives intact through the partial reads: sample k of a command is (7k + 3) % 4096.
TEST(DaqNoAllocation, StreamedDataIsReassembledExactly) {
  DaqConfig config;
  config.settle_scans_after_rearm = 0;
  SourceFixture f(config);
  f.fake->stream = true;
  f.fake->stream_chunk_bytes = 37;
  ASSERT_EQ(f.source->start(), DaqError::ok);
  Scan scan;
  for (std::uint64_t n = 0; n < 1000; ++n) {
    ASSERT_EQ(f.source->read_scan(scan), DaqError::ok);
    ASSERT_EQ(scan.scan_number, n);
    for (std::size_t c = 0; c < 20; ++c) {
      ASSERT_EQ(scan.counts[c], FakeComedi::stream_sample(n * 20 + c)) << n << "/" << c;
    }
  }
}

TEST(DaqNoAllocation, ReplayReadScan) {
  ReplayScanSource replay(std::vector<Scan>(5000), SourceInfo{});
  ASSERT_EQ(replay.start(), DaqError::ok);
  Scan scan;
  const AllocationCounter counter;
  while (replay.read_scan(scan) == DaqError::ok) {
  }
  EXPECT_EQ(counter.count(), 0);
  EXPECT_EQ(replay.counters().scans_delivered, 5000U);
}

}  // namespace
}  // namespace cellguard::daq::test
