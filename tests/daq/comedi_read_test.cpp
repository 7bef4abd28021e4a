// The acquisition path: scan alignment over partial reads, timestamps by scan count, lateness, overrun
// recovery, fatal errors.

#include <gtest/gtest.h>

#include <cerrno>
#include <cmath>

#include "source_fixture.hpp"

namespace cellguard::daq::test {
namespace {

constexpr std::size_t kChannels = 20;
constexpr std::size_t kScanBytes = kChannels * 2;

std::vector<std::byte> scans_from(std::uint16_t first_base, std::size_t count) {
  std::vector<std::vector<std::uint16_t>> scans;
  for (std::size_t i = 0; i < count; ++i) {
    scans.push_back(ramp_scan(kChannels, static_cast<std::uint16_t>(first_base + 100 * i)));
  }
  return scan_bytes(scans);
}

std::vector<std::byte> slice(const std::vector<std::byte>& b, std::size_t from, std::size_t to) {
  return {b.begin() + static_cast<std::ptrdiff_t>(from), b.begin() + static_cast<std::ptrdiff_t>(to)};
}

void expect_ramp(const Scan& scan, std::uint16_t base) {
  ASSERT_EQ(scan.channel_count, kChannels);
  for (std::size_t c = 0; c < kChannels; ++c) {
    EXPECT_EQ(scan.counts[c], base + c) << "channel " << c;
  }
}

TEST(DaqComediRead, DeliversWholeScansWithCountsAndVolts) {
  SourceFixture f;
  f.fake->board.converter = ConversionPolynomial{{0.01, 0.001, 0.0, 0.0}, 0.0, 1};
  f.fake->steps = {ReadStep::data(scans_from(1000, 2))};
  ASSERT_EQ(f.source->start(), DaqError::ok);
  Scan scan;
  ASSERT_EQ(f.source->read_scan(scan), DaqError::ok);
  EXPECT_EQ(scan.scan_number, 0U);
  EXPECT_TRUE(scan.valid);
  EXPECT_FALSE(scan.lost_before);
  EXPECT_FALSE(scan.overrun_recovery);
  EXPECT_FALSE(scan.late);
  expect_ramp(scan, 1000);
  // Through the calibrated converter: 0.01 V + code x 1 mV.
  EXPECT_DOUBLE_EQ(scan.volts[0], 1.01);
  EXPECT_DOUBLE_EQ(scan.volts[19], 0.01 + 1019 * 0.001);
  EXPECT_EQ(scan.channel_volts().size(), kChannels);
  // Channels beyond the configuration carry nothing.
  EXPECT_EQ(scan.counts[20], 0);
  EXPECT_TRUE(std::isnan(scan.volts[31]));

  ASSERT_EQ(f.source->read_scan(scan), DaqError::ok);
  EXPECT_EQ(scan.scan_number, 1U);
  expect_ramp(scan, 1100);
  EXPECT_EQ(f.fake->reads, 1);  // both scans came in one read
  EXPECT_EQ(f.source->counters().scans_delivered, 2U);
}

// A read that returns part of a scan, at every byte offset (also inside a sample), is completed by the next.
TEST(DaqComediRead, EverySplitPointOfAScanIsReassembled) {
  const auto bytes = scans_from(500, 3);
  for (std::size_t split = 1; split < kScanBytes; ++split) {
    SCOPED_TRACE(split);
    SourceFixture f;
    const std::size_t cut = kScanBytes + split;  // inside scan 1
    f.fake->steps = {ReadStep::data(slice(bytes, 0, cut)), ReadStep::data(slice(bytes, cut, bytes.size()))};
    ASSERT_EQ(f.source->start(), DaqError::ok);
    Scan scan;
    for (std::uint64_t n = 0; n < 3; ++n) {
      ASSERT_EQ(f.source->read_scan(scan), DaqError::ok);
      EXPECT_EQ(scan.scan_number, n);
      EXPECT_TRUE(scan.valid);
      EXPECT_FALSE(scan.lost_before);
      expect_ramp(scan, static_cast<std::uint16_t>(500 + 100 * n));
    }
    EXPECT_EQ(f.source->counters().partial_reads, 1U);
    EXPECT_EQ(f.fake->steps_left(), 0U);
  }
}

TEST(DaqComediRead, ByteByByteReads) {
  SourceFixture f;
  const auto bytes = scans_from(7, 2);
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    f.fake->steps.push_back(ReadStep::data(slice(bytes, i, i + 1)));
  }
  ASSERT_EQ(f.source->start(), DaqError::ok);
  Scan scan;
  ASSERT_EQ(f.source->read_scan(scan), DaqError::ok);
  expect_ramp(scan, 7);
  ASSERT_EQ(f.source->read_scan(scan), DaqError::ok);
  expect_ramp(scan, 107);
  EXPECT_EQ(f.fake->reads, static_cast<int>(bytes.size()));
}

TEST(DaqComediRead, ThirtyTwoBitSamples) {
  SourceFixture f;
  f.fake->board.ai_flags |= comedi::kSdfLsampl;
  std::vector<std::uint32_t> scan32(kChannels);
  for (std::size_t c = 0; c < kChannels; ++c) {
    scan32[c] = 4000 + static_cast<std::uint32_t>(c);
  }
  const auto bytes = scan_bytes_32({scan32});
  f.fake->steps = {ReadStep::data(slice(bytes, 0, 41)), ReadStep::data(slice(bytes, 41, bytes.size()))};
  ASSERT_EQ(f.source->start(), DaqError::ok);
  Scan scan;
  ASSERT_EQ(f.source->read_scan(scan), DaqError::ok);
  expect_ramp(scan, 4000);
}

TEST(DaqComediRead, TimestampsFollowTheScanCountNotTheReadTime) {
  SourceFixture f;
  const auto bytes = scans_from(0, 4);
  // Irregular read times: 1 ms late, 3 ms late, then two scans at once.
  f.fake->steps = {ReadStep::data(slice(bytes, 0, 40), kT0 + 1'000'000),
                   ReadStep::data(slice(bytes, 40, 80), kT0 + kPeriod + 3'000'000),
                   ReadStep::data(slice(bytes, 80, 160), kT0 + 3 * kPeriod + 500'000)};
  ASSERT_EQ(f.source->start(), DaqError::ok);
  Scan scan;
  for (std::int64_t n = 0; n < 4; ++n) {
    ASSERT_EQ(f.source->read_scan(scan), DaqError::ok);
    EXPECT_EQ(scan.scan_number, static_cast<std::uint64_t>(n));
    EXPECT_EQ(scan.timestamp_ns, kT0 + n * kPeriod);
    EXPECT_FALSE(scan.late);
  }
  EXPECT_EQ(scan.read_time_ns, kT0 + 3 * kPeriod + 500'000);
}

TEST(DaqComediRead, BackloggedScansAreFlaggedLate) {
  SourceFixture f;
  const auto bytes = scans_from(0, 6);
  // Scans 0 and 1 on time; then the reader stalls and scans 2-5 arrive together, 13.2 ms after scan 2 began:
  // scans 2 and 3 are more than 8 ms older than usual, 4 and 5 are not.
  f.fake->steps = {ReadStep::data(slice(bytes, 0, 40), kT0 + 200'000),
                   ReadStep::data(slice(bytes, 40, 80), kT0 + kPeriod + 200'000),
                   ReadStep::data(slice(bytes, 80, 240), kT0 + 5 * kPeriod + 1'200'000)};
  ASSERT_EQ(f.source->start(), DaqError::ok);
  std::vector<bool> late;
  Scan scan;
  for (int i = 0; i < 6; ++i) {
    ASSERT_EQ(f.source->read_scan(scan), DaqError::ok);
    EXPECT_TRUE(scan.valid);
    late.push_back(scan.late);
  }
  EXPECT_EQ(late, (std::vector<bool>{false, false, true, true, false, false}));
  EXPECT_EQ(f.source->counters().late_scans, 2U);
}

TEST(DaqComediRead, OverrunGivesAnInvalidScanThenRearmsAndResumes) {
  SourceFixture f;  // one settling scan dropped after the re-arm
  const auto before = scans_from(0, 2);
  const auto after = scans_from(2000, 3);
  // EPIPE discovered 100 ms after the start: the re-arm happens then.
  const std::int64_t rearm = kT0 + 100'000'000;
  f.fake->steps = {ReadStep::data(before, kT0 + 5'000'000), ReadStep::error(EPIPE, rearm),
                   ReadStep::data(after, rearm + 2 * kPeriod + 100'000)};
  ASSERT_EQ(f.source->start(), DaqError::ok);
  const AcquisitionCommand started = f.fake->commands.at(0);

  Scan scan;
  ASSERT_EQ(f.source->read_scan(scan), DaqError::ok);
  ASSERT_EQ(f.source->read_scan(scan), DaqError::ok);
  EXPECT_EQ(scan.scan_number, 1U);
  EXPECT_TRUE(scan.valid);

  // The placeholder: next number, invalid, no data.
  ASSERT_EQ(f.source->read_scan(scan), DaqError::ok);
  EXPECT_EQ(scan.scan_number, 2U);
  EXPECT_EQ(scan.timestamp_ns, kT0 + 2 * kPeriod);
  EXPECT_FALSE(scan.valid);
  EXPECT_TRUE(scan.lost_before);
  EXPECT_TRUE(scan.overrun_recovery);
  EXPECT_EQ(scan.counts[0], 0);
  EXPECT_TRUE(std::isnan(scan.volts[0]));
  EXPECT_EQ(f.fake->cancels, 1);
  ASSERT_EQ(f.fake->commands.size(), 2U);
  EXPECT_EQ(f.fake->commands[1].chanlist, started.chanlist);
  EXPECT_EQ(f.fake->commands[1].scan_begin_arg, started.scan_begin_arg);
  EXPECT_EQ(f.fake->commands[1].flags, started.flags);

  // The re-armed command's scan 0 is numbered 25 (100 ms / 4 ms); it settles and is dropped.
  ASSERT_EQ(f.source->read_scan(scan), DaqError::ok);
  EXPECT_EQ(scan.scan_number, 26U);
  EXPECT_EQ(scan.timestamp_ns, rearm + kPeriod);
  EXPECT_TRUE(scan.valid);
  EXPECT_TRUE(scan.lost_before);
  EXPECT_TRUE(scan.overrun_recovery);
  expect_ramp(scan, 2100);

  ASSERT_EQ(f.source->read_scan(scan), DaqError::ok);
  EXPECT_EQ(scan.scan_number, 27U);
  EXPECT_EQ(scan.timestamp_ns, rearm + 2 * kPeriod);
  EXPECT_FALSE(scan.lost_before);
  EXPECT_FALSE(scan.overrun_recovery);
  EXPECT_FALSE(scan.late);
  expect_ramp(scan, 2200);

  const SourceCounters& c = f.source->counters();
  EXPECT_EQ(c.overruns, 1U);
  EXPECT_EQ(c.scans_lost, 23U);  // slots 2..24, the placeholder's included
  EXPECT_EQ(c.scans_discarded, 1U);
  EXPECT_EQ(c.scans_delivered, 5U);
}

TEST(DaqComediRead, ImmediateOverrunStillAdvancesTheCount) {
  DaqConfig config;
  config.settle_scans_after_rearm = 0;
  SourceFixture f(config);
  f.fake->steps = {ReadStep::error(EPIPE, kT0), ReadStep::data(scans_from(0, 1))};
  ASSERT_EQ(f.source->start(), DaqError::ok);
  Scan scan;
  ASSERT_EQ(f.source->read_scan(scan), DaqError::ok);
  EXPECT_EQ(scan.scan_number, 0U);
  EXPECT_FALSE(scan.valid);
  ASSERT_EQ(f.source->read_scan(scan), DaqError::ok);
  EXPECT_EQ(scan.scan_number, 1U);  // never a reused number
  EXPECT_TRUE(scan.valid);
  EXPECT_TRUE(scan.lost_before);
  EXPECT_EQ(scan.timestamp_ns, kT0);
}

// The tail of the ended command must not be completed by the new command's first bytes.
TEST(DaqComediRead, PartialScanBeforeAnOverrunIsDropped) {
  DaqConfig config;
  config.settle_scans_after_rearm = 0;
  SourceFixture f(config);
  const auto old_data = scans_from(0, 2);
  f.fake->steps = {ReadStep::data(slice(old_data, 0, 40 + 17)), ReadStep::error(EPIPE),
                   ReadStep::data(scans_from(3000, 1))};
  ASSERT_EQ(f.source->start(), DaqError::ok);
  Scan scan;
  ASSERT_EQ(f.source->read_scan(scan), DaqError::ok);
  expect_ramp(scan, 0);
  ASSERT_EQ(f.source->read_scan(scan), DaqError::ok);
  EXPECT_FALSE(scan.valid);
  ASSERT_EQ(f.source->read_scan(scan), DaqError::ok);
  EXPECT_TRUE(scan.valid);
  expect_ramp(scan, 3000);
}

TEST(DaqComediRead, RepeatedOverrunsKeepNumbersIncreasing) {
  DaqConfig config;
  config.settle_scans_after_rearm = 0;
  SourceFixture f(config);
  for (int i = 0; i < 5; ++i) {
    f.fake->steps.push_back(ReadStep::data(scans_from(0, 1)));
    f.fake->steps.push_back(ReadStep::error(EPIPE));
  }
  ASSERT_EQ(f.source->start(), DaqError::ok);
  Scan scan;
  std::uint64_t last = 0;
  for (int i = 0; i < 10; ++i) {
    ASSERT_EQ(f.source->read_scan(scan), DaqError::ok);
    if (i > 0) {
      EXPECT_GT(scan.scan_number, last);
    }
    EXPECT_EQ(scan.valid, i % 2 == 0);
    last = scan.scan_number;
  }
  EXPECT_EQ(f.source->counters().overruns, 5U);
  EXPECT_EQ(f.fake->commands.size(), 6U);
}

TEST(DaqComediRead, CommandThatEndsOnItsOwnIsRecovered) {
  DaqConfig config;
  config.settle_scans_after_rearm = 0;
  SourceFixture f(config);
  f.fake->steps = {ReadStep::end(), ReadStep::data(scans_from(0, 1))};
  ASSERT_EQ(f.source->start(), DaqError::ok);
  Scan scan;
  ASSERT_EQ(f.source->read_scan(scan), DaqError::ok);
  EXPECT_FALSE(scan.valid);
  EXPECT_TRUE(scan.overrun_recovery);
  ASSERT_EQ(f.source->read_scan(scan), DaqError::ok);
  EXPECT_TRUE(scan.valid);
  EXPECT_EQ(f.source->counters().unexpected_stops, 1U);
  EXPECT_EQ(f.source->counters().overruns, 0U);
}

TEST(DaqComediRead, FailedRearmIsFatal) {
  SourceFixture f;
  f.fake->board.command_errnos = {0, -EBUSY};
  f.fake->steps = {ReadStep::error(EPIPE)};
  ASSERT_EQ(f.source->start(), DaqError::ok);
  Scan scan;
  EXPECT_EQ(f.source->read_scan(scan), DaqError::rearm_failed);
  EXPECT_EQ(f.source->read_scan(scan), DaqError::rearm_failed);
  EXPECT_TRUE(is_fatal(DaqError::rearm_failed));
  EXPECT_EQ(f.source->error_message(),
            "/dev/comedi0: cannot restart the acquisition after an overrun: Device or resource busy; "
            "acquisition stopped");
}

TEST(DaqComediRead, DeviceGoneIsFatalAndReported) {
  SourceFixture f;
  f.fake->steps = {ReadStep::data(scans_from(0, 1)), ReadStep::error(ENODEV),
                   ReadStep::data(scans_from(0, 1))};
  ASSERT_EQ(f.source->start(), DaqError::ok);
  Scan scan;
  ASSERT_EQ(f.source->read_scan(scan), DaqError::ok);
  EXPECT_EQ(f.source->read_scan(scan), DaqError::device_lost);
  // Sticky: no more data is read until a new start().
  EXPECT_EQ(f.source->read_scan(scan), DaqError::device_lost);
  EXPECT_EQ(f.fake->steps_left(), 1U);
  EXPECT_EQ(f.source->last_errno(), ENODEV);
  EXPECT_EQ(f.source->error_message(),
            "/dev/comedi0: DAQ device lost (ENODEV): No such device; acquisition stopped");
  EXPECT_EQ(f.fake->cancels, 0);
}

TEST(DaqComediRead, IoErrorIsFatal) {
  SourceFixture f;
  f.fake->steps = {ReadStep::error(EIO)};
  ASSERT_EQ(f.source->start(), DaqError::ok);
  Scan scan;
  EXPECT_EQ(f.source->read_scan(scan), DaqError::io_error);
  EXPECT_NE(f.source->error_message().find("Input/output error"), std::string::npos);
  // A new start() clears the fault.
  f.fake->steps.push_back(ReadStep::data(scans_from(0, 1)));
  ASSERT_EQ(f.source->start(), DaqError::ok);
  ASSERT_EQ(f.source->read_scan(scan), DaqError::ok);
  EXPECT_EQ(scan.scan_number, 0U);
}

TEST(DaqComediRead, OtherReadErrorsAreFatal) {
  SourceFixture f;
  f.fake->steps = {ReadStep::error(EFAULT)};
  ASSERT_EQ(f.source->start(), DaqError::ok);
  Scan scan;
  EXPECT_EQ(f.source->read_scan(scan), DaqError::read_failed);
}

TEST(DaqComediRead, InterruptedCallsAreRetried) {
  SourceFixture f;
  f.fake->steps = {ReadStep::wait_error(EINTR), ReadStep::error(EINTR), ReadStep::error(EAGAIN),
                   ReadStep::data(scans_from(0, 1))};
  ASSERT_EQ(f.source->start(), DaqError::ok);
  Scan scan;
  ASSERT_EQ(f.source->read_scan(scan), DaqError::ok);
  EXPECT_EQ(scan.scan_number, 0U);
  EXPECT_TRUE(scan.valid);
  EXPECT_EQ(f.source->counters().interrupted, 2U);
}

TEST(DaqComediRead, TimeoutIsReportedAndNotFatal) {
  SourceFixture f;
  f.fake->steps = {ReadStep::data(slice(scans_from(0, 1), 0, 10)), ReadStep::timeout(),
                   ReadStep::data(slice(scans_from(0, 1), 10, 40))};
  ASSERT_EQ(f.source->start(), DaqError::ok);
  Scan scan;
  EXPECT_EQ(f.source->read_scan(scan), DaqError::timeout);
  EXPECT_FALSE(is_fatal(DaqError::timeout));
  ASSERT_EQ(f.source->read_scan(scan), DaqError::ok);
  EXPECT_EQ(scan.scan_number, 0U);
  expect_ramp(scan, 0);
  EXPECT_EQ(f.source->counters().timeouts, 1U);
}

TEST(DaqComediRead, RestartBeginsAtScanZeroWithANewStartTime) {
  SourceFixture f;
  f.fake->steps = {ReadStep::data(scans_from(0, 2))};
  ASSERT_EQ(f.source->start(), DaqError::ok);
  Scan scan;
  ASSERT_EQ(f.source->read_scan(scan), DaqError::ok);
  f.source->stop();
  EXPECT_EQ(f.source->read_scan(scan), DaqError::not_running);
  f.clock.set(kT0 + 7'000'000'000);
  f.fake->steps.push_back(ReadStep::data(scans_from(900, 1)));
  ASSERT_EQ(f.source->start(), DaqError::ok);
  ASSERT_EQ(f.source->read_scan(scan), DaqError::ok);
  // The unread scan of the first run was buffered and is dropped.
  EXPECT_EQ(scan.scan_number, 0U);
  EXPECT_EQ(scan.timestamp_ns, kT0 + 7'000'000'000);
  expect_ramp(scan, 900);
}

}  // namespace
}  // namespace cellguard::daq::test
