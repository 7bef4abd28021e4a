#include "drivers/daq/lag_monitor.hpp"

#include <gtest/gtest.h>

namespace cellguard::daq::test {
namespace {

TEST(DaqLagMonitor, SteadyLatencyIsNotLate) {
  LagMonitor monitor;
  monitor.configure(4'000'000, 8'000'000);
  for (int i = 0; i < 1000; ++i) {
    EXPECT_FALSE(monitor.late(300'000 + (i % 3) * 50'000));
  }
}

// A board timebase 100 ppm slow makes the lag grow 0.4 us per scan: 20 ms over 50 000 scans (200 s).
TEST(DaqLagMonitor, TimebaseDriftIsNotLate) {
  LagMonitor monitor;
  monitor.configure(4'000'000, 8'000'000);
  int late = 0;
  for (int i = 0; i < 50'000; ++i) {
    late += monitor.late(300'000 + static_cast<std::int64_t>(i) * 400) ? 1 : 0;
  }
  EXPECT_EQ(late, 0);
}

TEST(DaqLagMonitor, BacklogIsLateUntilCaughtUp) {
  LagMonitor monitor;
  monitor.configure(4'000'000, 8'000'000);
  EXPECT_FALSE(monitor.late(300'000));
  EXPECT_FALSE(monitor.late(300'000));
  // Three scans read at once, 12 ms behind for the oldest.
  EXPECT_TRUE(monitor.late(12'300'000));
  EXPECT_FALSE(monitor.late(8'300'000));  // just within the threshold
  EXPECT_FALSE(monitor.late(4'300'000));
  EXPECT_FALSE(monitor.late(300'000));
}

TEST(DaqLagMonitor, ResetForgetsTheFloor) {
  LagMonitor monitor;
  monitor.configure(4'000'000, 8'000'000);
  EXPECT_FALSE(monitor.late(0));
  monitor.reset();
  EXPECT_FALSE(monitor.late(50'000'000));
  EXPECT_EQ(monitor.floor_ns(), 50'000'000);
}

}  // namespace
}  // namespace cellguard::daq::test
