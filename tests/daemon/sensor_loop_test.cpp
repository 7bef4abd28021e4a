// The sensor thread's loop body (runtime::SensorLoop) on the clock it is given, the daemon's one real-time
// clock: the pause after a failed read, the time of the last scan that the supervisor's "DAQ lost" rule
// reads, and the wake-up latency in the thread's statistics all come from it. A fake clock that moves only
// when the test says so makes each of them exact.
#include <gtest/gtest.h>

#include <cstdint>
#include <memory>
#include <string>

#include "daemon/config/controller_config.hpp"
#include "daemon/config/sensing_setup.hpp"
#include "daemon/runtime/sensor_loop.hpp"
#include "tests/rt/fake_clock.hpp"

namespace cellguard::runtime {
namespace {

constexpr std::int64_t kScanPeriodNs = 4'000'000;

// A DAQ source that answers every read with `error`, or with `scan` after moving the clock by
// `read_takes_ns` (a read that blocks until the scan is due).
class ScriptedSource final : public daq::ScanSource {
 public:
  explicit ScriptedSource(rt::test::FakeClock& clock) : clock_(clock) { info_.period_ns = kScanPeriodNs; }

  daq::DaqError start() override { return daq::DaqError::ok; }
  void stop() noexcept override {}
  daq::DaqError read_scan(daq::Scan& out) noexcept override {
    if (error != daq::DaqError::ok) return error;
    clock_.advance(read_takes_ns);
    out = scan;
    return daq::DaqError::ok;
  }
  const daq::SourceInfo& info() const noexcept override { return info_; }
  const daq::SourceCounters& counters() const noexcept override { return counters_; }
  std::string error_message() const override { return "scripted"; }

  daq::DaqError error = daq::DaqError::ok;
  daq::Scan scan{};
  std::int64_t read_takes_ns = 0;

 private:
  rt::test::FakeClock& clock_;
  daq::SourceInfo info_;
  daq::SourceCounters counters_;
};

// The sensor thread's surroundings as the daemon wires them, on a fake clock.
struct SensorLoopRig {
  SensorLoopRig()
      : processor(config::make_spot_processor(
            config::load_controller_config(
                std::string(CELLGUARD_SOURCE_DIR) + "/config/cellguard.yaml",
                std::string(CELLGUARD_SOURCE_DIR) + "/config/scenarios/pick-and-place.yaml")
                .cell)),
        loop(source, *processor, out, stats, health, clock) {}

  rt::test::FakeClock clock{5'000'000'000};
  ScriptedSource source{clock};
  std::unique_ptr<sensing::SpotProcessor> processor;
  handoff::LatestValue<SensorSample> out;
  handoff::LatestValue<rt::ThreadStats> stats_value;
  rt::ThreadStatsRecorder stats{stats_value, 1};
  SensorHealth health;
  SensorLoop loop;
};

TEST(SensorLoop, AFailedReadPausesOneScanPeriodOnTheLoopsClock) {
  SensorLoopRig rig;
  rig.source.error = daq::DaqError::io_error;
  const std::int64_t before = rig.clock.now_ns();
  EXPECT_EQ(rig.loop.cycle(), SensorLoop::Outcome::kReadFailed);
  EXPECT_EQ(rig.clock.sleeps(), 1);
  EXPECT_EQ(rig.clock.now_ns(), before + kScanPeriodNs);
  EXPECT_EQ(rig.health.read_errors.load(), 1u);
  // A timeout has waited already: no pause after it.
  rig.source.error = daq::DaqError::timeout;
  EXPECT_EQ(rig.loop.cycle(), SensorLoop::Outcome::kReadFailed);
  EXPECT_EQ(rig.clock.sleeps(), 1);
  EXPECT_EQ(rig.clock.now_ns(), before + kScanPeriodNs);
}

TEST(SensorLoop, AScanIsStampedAndTimedOnTheLoopsClock) {
  SensorLoopRig rig;
  // The scan began 300 us before the read returned it; the read itself took a whole period.
  rig.source.read_takes_ns = kScanPeriodNs;
  rig.source.scan.scan_number = 7;
  rig.source.scan.channel_count = static_cast<std::uint8_t>(rig.processor->config().spot_count);
  rig.source.scan.valid = true;
  const std::int64_t read_done = rig.clock.now_ns() + kScanPeriodNs;
  rig.source.scan.timestamp_ns = read_done - 300'000;
  ASSERT_EQ(rig.loop.cycle(), SensorLoop::Outcome::kScan);
  EXPECT_EQ(rig.health.last_scan_ns.load(), read_done);
  handoff::Sample<rt::ThreadStats> stats;
  ASSERT_TRUE(rig.stats_value.try_read(stats) && stats.valid());
  EXPECT_EQ(stats.value.cycles, 1u);
  EXPECT_EQ(stats.value.wake_latency.max_ns(), 300'000);
  EXPECT_EQ(stats.value.compute.max_ns(), 0);  // the fake clock did not move while the scan was processed
  handoff::Sample<SensorSample> sample;
  ASSERT_TRUE(rig.out.try_read(sample) && sample.valid());
  EXPECT_EQ(sample.value.frame.scan_number, 7u);
  EXPECT_EQ(sample.value.scan_time_ns, read_done - 300'000);
}

}  // namespace
}  // namespace cellguard::runtime
