#include "daemon/runtime/sensor_loop.hpp"

#include <algorithm>
#include <cmath>

#include "daemon/rt/monotonic_clock.hpp"
#include "drivers/simdaq/simulated_scan_source.hpp"

namespace cellguard::runtime {

SensorLoop::SensorLoop(daq::ScanSource& source, sensing::SpotProcessor& processor,
                       handoff::LatestValue<SensorSample>& out, rt::ThreadStatsRecorder& stats,
                       SensorHealth& health, rt::MonotonicClock& clock,
                       const simdaq::SimulatedScanSource* simulated) noexcept
    : source_(source),
      processor_(processor),
      out_(out),
      stats_(stats),
      health_(health),
      clock_(clock),
      simulated_(simulated) {}

SensorLoop::Outcome SensorLoop::cycle() noexcept {
  const daq::DaqError error = source_.read_scan(scan_);
  // Stopped (shutdown) or a replay at its end: nothing more will come. Everything else is counted and
  // tried again; a fatal error repeats until the supervisor declares the DAQ lost.
  if (error == daq::DaqError::not_running || error == daq::DaqError::end_of_data) {
    return Outcome::kSourceEnded;
  }
  if (error != daq::DaqError::ok) {
    health_.read_errors.fetch_add(1, std::memory_order_relaxed);
    health_.last_error.store(static_cast<std::uint8_t>(error), std::memory_order_relaxed);
    if (error != daq::DaqError::timeout) clock_.sleep_until_ns(clock_.now_ns() + source_.info().period_ns);
    return Outcome::kReadFailed;
  }
  health_.last_scan_ns.store(clock_.now_ns(), std::memory_order_relaxed);
  process_scan();
  return Outcome::kScan;
}

void SensorLoop::process_scan() noexcept {
  const std::int64_t woke_ns = clock_.now_ns();
  const std::size_t spots = processor_.config().spot_count;

  if (scan_.valid && scan_.channel_count == spots) {
    const double t = static_cast<double>(scan_.timestamp_ns) * 1e-9;
    sample_.frame = processor_.process_counts(scan_.scan_number, t, scan_.channel_counts());
  } else {
    // A placeholder (overrun, no joint state for the simulated cell) or a scan of the wrong width: every
    // spot is a fault, never "nothing in range"; the filters start again with the next real scan.
    ++invalid_scans_;
    processor_.reset();
    sample_.frame.scan_number = scan_.scan_number;
    sample_.frame.time_s = static_cast<double>(scan_.timestamp_ns) * 1e-9;
    sample_.frame.spot_count = spots;
    for (std::size_t i = 0; i < spots; ++i) {
      sample_.frame.spots[i] = sensing::SpotReading{};  // kFault, kNotReady
      sample_.frame.spots[i].distance_m = std::nan("");
      sample_.frame.spots[i].age_s = INFINITY;
    }
  }
  sample_.count =
      static_cast<std::uint32_t>(std::min<std::size_t>(scan_.channel_count, sample_.counts.size()));
  std::copy_n(scan_.counts.begin(), sample_.count, sample_.counts.begin());
  sample_.scan_time_ns = scan_.timestamp_ns;
  // The simulator's truth belongs to real scans only: a placeholder (no joint state yet) has no scene.
  const bool truth = simulated_ != nullptr && scan_.valid;
  sample_.min_separation_m = truth ? simulated_->cell().true_min_separation() : std::nan("");
  sample_.truth_count = 0;
  sample_.sep_region.fill(std::nan(""));
  sample_.approach_speed_mps = std::nan("");
  if (truth) {
    const simcell::CellSample& cell = simulated_->cell().last();
    sample_.truth_count = static_cast<std::uint32_t>(std::min(cell.count, sample_.truth.size()));
    std::copy_n(cell.truth.begin(), sample_.truth_count, sample_.truth.begin());
    std::copy_n(cell.truth_separation_m.begin(), sample_.truth_count, sample_.truth_separation_m.begin());
    sample_.sep_region = cell.separation_by_region;
    sample_.approach_speed_mps = cell.approach_speed_mps;
  }
  out_.publish(sample_, scan_.timestamp_ns);

  const std::int64_t done_ns = clock_.now_ns();
  const std::uint64_t skipped =
      scan_.lost_before ? 1 : 0;  // the source counts the lost scans themselves (SourceCounters)
  stats_.record_cycle(scan_.timestamp_ns, std::max<std::int64_t>(0, woke_ns - scan_.timestamp_ns),
                      done_ns - woke_ns, skipped, 0);
}

void SensorLoop::run(const std::atomic<bool>& stop, const std::atomic<bool>& stall) noexcept {
  while (!stop.load(std::memory_order_relaxed)) {
    if (stall.load(std::memory_order_relaxed)) {
      clock_.sleep_until_ns(clock_.now_ns() + kStallStepNs);
      continue;
    }
    if (cycle() == Outcome::kSourceEnded) break;
  }
  stats_.publish(clock_.now_ns());  // the final figures, for the status after the stop
}

}  // namespace cellguard::runtime
