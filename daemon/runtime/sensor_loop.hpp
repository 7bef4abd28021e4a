#pragma once

// The sensor thread's loop body: the next scan from the DAQ source (which blocks until it is due), the
// Sharp conversion and classification, and the latest-value hand-off to the control thread. A failed read
// is counted and the loop carries on; whether the DAQ is lost is decided off the real-time path, by the
// supervisor, from the time of the last scan (SensorHealth).
#include <atomic>
#include <cstdint>

#include "daemon/handoff/latest_value.hpp"
#include "daemon/rt/monotonic_clock.hpp"
#include "daemon/rt/thread_stats.hpp"
#include "daemon/runtime/handoff_types.hpp"
#include "drivers/daq/scan_source.hpp"
#include "drivers/sensing/spot_processor.hpp"

namespace cellguard::simdaq {
class SimulatedScanSource;
}

namespace cellguard::runtime {

// Written by the sensor thread, read by the supervisor (relaxed: each figure is a value on its own).
struct SensorHealth {
  std::atomic<std::uint64_t> read_errors{0};  // read_scan calls that failed (timeouts included)
  std::atomic<std::uint8_t> last_error{0};    // daq::DaqError of the last failed read
  std::atomic<std::int64_t> last_scan_ns{0};  // the loop's clock at the last read that delivered a scan
};

class SensorLoop {
 public:
  enum class Outcome { kScan, kReadFailed, kSourceEnded };

  // All references must outlive the loop. `clock` (the daemon's one real-time clock, shared with the
  // control and link loops) times each scan's processing, stamps SensorHealth::last_scan_ns and paces the
  // pause after a failed read. `simulated` (optional) is the same source when it is the simulated cell, for
  // its ground truth (true minimum separation, truth per spot, region separations and approach speed) in
  // the log.
  SensorLoop(daq::ScanSource& source, sensing::SpotProcessor& processor,
             handoff::LatestValue<SensorSample>& out, rt::ThreadStatsRecorder& stats, SensorHealth& health,
             rt::MonotonicClock& clock, const simdaq::SimulatedScanSource* simulated = nullptr) noexcept;

  // One read. kReadFailed: counted in the health figures; a read that failed at once (not a timeout,
  // which has already waited) is followed by a pause of one scan period, so a broken DAQ does not keep
  // the CPU busy. kSourceEnded: the source was stopped or has no more data.
  Outcome cycle() noexcept;

  // The sensor thread's body, on its SCHED_FIFO thread: real-time rules from the first line on (no
  // allocation, lock, log or file; docs/architecture.md). Cycles until `stop` is set or the source ends,
  // then publishes its final figures. While `stall` is set (a test hook) it sleeps in steps of
  // kStallStepNs instead of reading, as a thread held up by the host.
  void run(const std::atomic<bool>& stop, const std::atomic<bool>& stall) noexcept;
  static constexpr std::int64_t kStallStepNs = 1'000'000;

  std::uint64_t invalid_scans() const noexcept { return invalid_scans_; }

 private:
  void process_scan() noexcept;

  daq::ScanSource& source_;
  sensing::SpotProcessor& processor_;
  handoff::LatestValue<SensorSample>& out_;
  rt::ThreadStatsRecorder& stats_;
  SensorHealth& health_;
  rt::MonotonicClock& clock_;
  const simdaq::SimulatedScanSource* simulated_;
  daq::Scan scan_{};
  SensorSample sample_{};
  std::uint64_t invalid_scans_ = 0;
};

}  // namespace cellguard::runtime
