#pragma once
// Detects scans read later than usual. The lag of a scan is (time read - timestamp from its count). It has a
// usual part (conversion time plus wake-up latency) and drifts slowly, because the board's timebase and
// CLOCK_MONOTONIC differ by up to about 100 ppm (0.4 us per 4 ms scan). The monitor tracks the usual lag as
// a floor that follows any decrease at once and rises at most by the drift allowance per scan; a lag above
// the floor by more than the threshold is a backlog: the scan is old.

#include <algorithm>
#include <cstdint>

namespace cellguard::daq {

class LagMonitor {
 public:
  // Twice the worst timebase error, so that a slow board never looks late.
  static constexpr std::int64_t kDriftPpm = 200;

  void configure(std::int64_t period_ns, std::int64_t threshold_ns) noexcept {
    allowance_ns_ = std::max<std::int64_t>(1, period_ns * kDriftPpm / 1'000'000);
    threshold_ns_ = threshold_ns;
    reset();
  }

  // Forget the floor, e.g. when a new acquisition segment starts.
  void reset() noexcept { has_floor_ = false; }

  // Feeds one scan's lag; true when it is late.
  bool late(std::int64_t lag_ns) noexcept {
    if (!has_floor_) {
      floor_ns_ = lag_ns;
      has_floor_ = true;
      return false;
    }
    floor_ns_ = std::min(lag_ns, floor_ns_ + allowance_ns_);
    return lag_ns - floor_ns_ > threshold_ns_;
  }

  std::int64_t floor_ns() const noexcept { return floor_ns_; }

 private:
  std::int64_t allowance_ns_ = 1;
  std::int64_t threshold_ns_ = 8'000'000;
  std::int64_t floor_ns_ = 0;
  bool has_floor_ = false;
};

}  // namespace cellguard::daq
