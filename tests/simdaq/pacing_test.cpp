// Pacing: like the board's scan clock, scan n is due at start + n x period (absolute deadlines, so no drift);
// free-running mode never sleeps.

#include <gtest/gtest.h>

#include <memory>

#include "drivers/simdaq/simulated_scan_source.hpp"
#include "tests/simdaq/simdaq_fixture.hpp"

namespace cellguard::simdaq {
namespace {

using testing::PostCell;
using testing::RecordingClock;

constexpr std::int64_t kStart = 5'000'000'000;
constexpr std::int64_t kPeriod = 4'000'000;

struct PacedPost {
  PostCell post;
  SettableJointState joints;
  RecordingClock clock{kStart};
  std::unique_ptr<SimulatedScanSource> source;

  explicit PacedPost(Pacing pacing) {
    joints.set(control::JointVector::Zero(), control::JointVector::Zero());
    SimulatedDaqConfig config;
    config.pacing = pacing;
    source = std::make_unique<SimulatedScanSource>(simcell::Scenario{}, post.spots, post.robot, joints,
                                                   config, clock);
  }
};

TEST(SimdaqPacing, ReadScanSleepsUntilEachScanIsDue) {
  PacedPost cell(Pacing::real_time);
  ASSERT_EQ(cell.source->start(), daq::DaqError::ok);
  daq::Scan scan;
  for (int n = 0; n < 10; ++n) {
    ASSERT_EQ(cell.source->read_scan(scan), daq::DaqError::ok);
    const std::int64_t due = kStart + n * kPeriod;
    ASSERT_EQ(cell.clock.deadlines().size(), static_cast<std::size_t>(n + 1));
    EXPECT_EQ(cell.clock.deadlines().back(), due);  // absolute: start + n periods, not "now + period"
    EXPECT_EQ(scan.timestamp_ns, due);
    EXPECT_EQ(scan.read_time_ns, due);
    EXPECT_EQ(cell.clock.now_ns(), due);
    EXPECT_FALSE(scan.late);
  }
}

TEST(SimdaqPacing, WorkBetweenReadsDoesNotShiftTheDeadlines) {
  PacedPost cell(Pacing::real_time);
  ASSERT_EQ(cell.source->start(), daq::DaqError::ok);
  daq::Scan scan;
  for (int n = 0; n < 10; ++n) {
    ASSERT_EQ(cell.source->read_scan(scan), daq::DaqError::ok);
    EXPECT_EQ(scan.read_time_ns, kStart + n * kPeriod);
    cell.clock.advance(3'000'000);  // the consumer works 3 ms of each 4 ms period
  }
}

TEST(SimdaqPacing, ALateConsumerGetsLateScansWithoutGaps) {
  PacedPost cell(Pacing::real_time);
  ASSERT_EQ(cell.source->start(), daq::DaqError::ok);
  daq::Scan scan;
  ASSERT_EQ(cell.source->read_scan(scan), daq::DaqError::ok);
  cell.clock.advance(30'000'000);  // stalled for 30 ms: scans 1..7 are already due
  for (std::uint64_t n = 1; n <= 7; ++n) {
    ASSERT_EQ(cell.source->read_scan(scan), daq::DaqError::ok);
    EXPECT_EQ(scan.scan_number, n);  // a backlog, as in the board's buffer: nothing skipped
    EXPECT_TRUE(scan.valid);
    EXPECT_EQ(scan.timestamp_ns, kStart + static_cast<std::int64_t>(n) * kPeriod);
    EXPECT_EQ(scan.read_time_ns, kStart + 30'000'000);
    // Late once the lag exceeds the 8 ms threshold: scans 1..5 (lags 26..10 ms), not 6 and 7 (6, 2 ms).
    EXPECT_EQ(scan.late, n <= 5) << "scan " << n;
  }
  EXPECT_EQ(cell.source->counters().late_scans, 5u);
  ASSERT_EQ(cell.source->read_scan(scan), daq::DaqError::ok);  // caught up: waits again
  EXPECT_EQ(scan.read_time_ns, kStart + 8 * kPeriod);
}

TEST(SimdaqPacing, FreeRunningNeverSleeps) {
  PacedPost cell(Pacing::free_running);
  ASSERT_EQ(cell.source->start(), daq::DaqError::ok);
  daq::Scan scan;
  for (int n = 0; n < 1000; ++n) {
    ASSERT_EQ(cell.source->read_scan(scan), daq::DaqError::ok);
    EXPECT_EQ(scan.timestamp_ns, kStart + n * kPeriod);
    EXPECT_EQ(scan.read_time_ns, scan.timestamp_ns);  // virtual time: handed over the instant it is due
    EXPECT_FALSE(scan.late);
  }
  EXPECT_EQ(cell.clock.sleeps(), 0);
  EXPECT_EQ(cell.clock.now_ns(), kStart);
}

TEST(SimdaqPacing, SystemClockPacesAtThePeriod) {
  PostCell post;
  SettableJointState joints;
  joints.set(control::JointVector::Zero(), control::JointVector::Zero());
  daq::MonotonicClock& clock = daq::system_monotonic_clock();
  SimulatedScanSource source(simcell::Scenario{}, post.spots, post.robot, joints, {}, clock);
  ASSERT_EQ(source.start(), daq::DaqError::ok);
  const std::int64_t begin = clock.now_ns();
  daq::Scan scan;
  for (int n = 0; n < 6; ++n) {
    ASSERT_EQ(source.read_scan(scan), daq::DaqError::ok);
    EXPECT_GE(scan.read_time_ns, scan.timestamp_ns);
  }
  EXPECT_GE(clock.now_ns() - begin, 5 * kPeriod);  // scans 1..5 each waited for their tick
}

}  // namespace
}  // namespace cellguard::simdaq
