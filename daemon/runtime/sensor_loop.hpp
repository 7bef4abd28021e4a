#pragma once

// The sensor thread's loop body: the next scan from the DAQ source (which blocks until it is due), the
// Sharp conversion and classification, and the latest-value hand-off to the control thread.
#include <atomic>
#include <cstdint>

#include "daemon/handoff/latest_value.hpp"
#include "daemon/rt/thread_stats.hpp"
#include "daemon/runtime/handoff_types.hpp"
#include "drivers/daq/scan_source.hpp"
#include "drivers/sensing/spot_processor.hpp"

namespace cellguard::simdaq {
class SimulatedScanSource;
}

namespace cellguard::runtime {

class SensorLoop {
 public:
  // All references must outlive the loop. `simulated` (optional) is the same source when it is the
  // simulated cell, for its ground truth (true minimum separation) in the log.
  SensorLoop(daq::ScanSource& source, sensing::SpotProcessor& processor,
             handoff::LatestValue<SensorSample>& out, rt::ThreadStatsRecorder& stats,
             const simdaq::SimulatedScanSource* simulated = nullptr) noexcept;

  // One scan. False when the source has stopped (or failed: see the source's error_message()).
  bool cycle() noexcept;

  // Until `stop` is set or the source stops.
  void run(const std::atomic<bool>& stop) noexcept;

  std::uint64_t invalid_scans() const noexcept { return invalid_scans_; }

 private:
  daq::ScanSource& source_;
  sensing::SpotProcessor& processor_;
  handoff::LatestValue<SensorSample>& out_;
  rt::ThreadStatsRecorder& stats_;
  const simdaq::SimulatedScanSource* simulated_;
  daq::Scan scan_{};
  SensorSample sample_{};
  std::uint64_t invalid_scans_ = 0;
};

}  // namespace cellguard::runtime
