#include "drivers/daq/scan_assembler.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstring>
#include <vector>

#include "fake_comedi.hpp"

namespace cellguard::daq::test {
namespace {

void feed(ScanAssembler& assembler, const std::vector<std::byte>& bytes, std::size_t from, std::size_t to) {
  while (from < to) {
    const std::span<std::byte> room = assembler.writable();
    ASSERT_FALSE(room.empty());
    const std::size_t n = std::min(room.size(), to - from);
    std::memcpy(room.data(), bytes.data() + from, n);
    assembler.commit(n);
    from += n;
  }
}

std::vector<std::uint32_t> pop(ScanAssembler& assembler, std::size_t channels) {
  std::array<std::uint32_t, kMaxChannels> samples{};
  assembler.pop_scan(samples);
  return {samples.begin(), samples.begin() + static_cast<std::ptrdiff_t>(channels)};
}

std::vector<std::uint32_t> widen(const std::vector<std::uint16_t>& v) { return {v.begin(), v.end()}; }

TEST(DaqScanAssembler, WholeScanInOneRead) {
  ScanAssembler assembler;
  assembler.configure(20, 2);
  EXPECT_EQ(assembler.scan_bytes(), 40U);
  const auto scan = ramp_scan(20, 100);
  feed(assembler, scan_bytes({scan}), 0, 40);
  ASSERT_TRUE(assembler.has_scan());
  EXPECT_FALSE(assembler.has_partial_scan());
  EXPECT_EQ(pop(assembler, 20), widen(scan));
  EXPECT_FALSE(assembler.has_scan());
  EXPECT_EQ(assembler.buffered_bytes(), 0U);
}

// A read may end after any byte of a scan, also inside a sample.
TEST(DaqScanAssembler, EverySplitPointOfAScan) {
  const auto scan = ramp_scan(20, 4000);
  const auto bytes = scan_bytes({scan});
  for (std::size_t split = 0; split <= bytes.size(); ++split) {
    SCOPED_TRACE(split);
    ScanAssembler assembler;
    assembler.configure(20, 2);
    feed(assembler, bytes, 0, split);
    EXPECT_EQ(assembler.has_scan(), split == bytes.size());
    feed(assembler, bytes, split, bytes.size());
    ASSERT_TRUE(assembler.has_scan());
    EXPECT_EQ(pop(assembler, 20), widen(scan));
    EXPECT_EQ(assembler.buffered_bytes(), 0U);
  }
}

// Two scans cut into three reads at every pair of points: the tail of one read completes the scan.
TEST(DaqScanAssembler, EveryPairOfSplitPointsAcrossTwoScans) {
  const auto first = ramp_scan(5, 10);
  const auto second = ramp_scan(5, 2000);
  const auto bytes = scan_bytes({first, second});
  for (std::size_t a = 0; a <= bytes.size(); ++a) {
    for (std::size_t b = a; b <= bytes.size(); ++b) {
      SCOPED_TRACE(testing::Message() << a << "/" << b);
      ScanAssembler assembler;
      assembler.configure(5, 2);
      std::vector<std::vector<std::uint32_t>> got;
      for (const auto& [from, to] :
           {std::pair{std::size_t{0}, a}, std::pair{a, b}, std::pair{b, bytes.size()}}) {
        feed(assembler, bytes, from, to);
        while (assembler.has_scan()) {
          got.push_back(pop(assembler, 5));
        }
      }
      ASSERT_EQ(got.size(), 2U);
      EXPECT_EQ(got[0], widen(first));
      EXPECT_EQ(got[1], widen(second));
    }
  }
}

TEST(DaqScanAssembler, BacklogInOneReadIsHandedOutInOrder) {
  ScanAssembler assembler;
  assembler.configure(20, 2);
  std::vector<std::vector<std::uint16_t>> scans;
  for (std::uint16_t i = 0; i < 7; ++i) {
    scans.push_back(ramp_scan(20, static_cast<std::uint16_t>(i * 100)));
  }
  const auto bytes = scan_bytes(scans);
  const std::span<std::byte> room = assembler.writable();
  ASSERT_GE(room.size(), bytes.size());
  std::memcpy(room.data(), bytes.data(), bytes.size());
  assembler.commit(bytes.size());
  for (const auto& scan : scans) {
    ASSERT_TRUE(assembler.has_scan());
    EXPECT_EQ(pop(assembler, 20), widen(scan));
  }
  EXPECT_FALSE(assembler.has_scan());
}

// Reads ask for a whole number of scans less the kept tail, so they end aligned when the driver can.
TEST(DaqScanAssembler, WritableAsksForWholeScans) {
  ScanAssembler assembler;
  assembler.configure(20, 2);
  EXPECT_EQ(assembler.writable().size() % 40, 0U);
  const auto bytes = scan_bytes({ramp_scan(20, 0)});
  feed(assembler, bytes, 0, 13);
  EXPECT_EQ((assembler.writable().size() + 13) % 40, 0U);
}

TEST(DaqScanAssembler, ThirtyTwoBitSamples) {
  ScanAssembler assembler;
  assembler.configure(3, 4);
  const std::vector<std::uint32_t> scan{1, 70000, 4095};
  const auto bytes = scan_bytes_32({scan});
  feed(assembler, bytes, 0, 5);
  EXPECT_FALSE(assembler.has_scan());
  feed(assembler, bytes, 5, bytes.size());
  ASSERT_TRUE(assembler.has_scan());
  EXPECT_EQ(pop(assembler, 3), scan);
}

TEST(DaqScanAssembler, ClearDropsAPartialScan) {
  ScanAssembler assembler;
  assembler.configure(2, 2);
  const auto old_bytes = scan_bytes({{1, 2}});
  feed(assembler, old_bytes, 0, 3);
  assembler.clear();
  const auto bytes = scan_bytes({{7, 8}});
  feed(assembler, bytes, 0, 4);
  ASSERT_TRUE(assembler.has_scan());
  EXPECT_EQ(pop(assembler, 2), (std::vector<std::uint32_t>{7, 8}));
}

}  // namespace
}  // namespace cellguard::daq::test
