#pragma once
// CLOCK_MONOTONIC behind an interface, so that timestamps, lateness and pacing are testable with a fake
// clock. A source computing scans on demand (the simulated cell) paces itself with sleep_until_ns.

#include <cstdint>

namespace cellguard::daq {

class MonotonicClock {
 public:
  virtual ~MonotonicClock() = default;
  // Nanoseconds on CLOCK_MONOTONIC.
  virtual std::int64_t now_ns() noexcept = 0;
  // Blocks until now_ns() >= deadline_ns (absolute, so that periodic pacing does not drift).
  virtual void sleep_until_ns(std::int64_t deadline_ns) noexcept = 0;
};

// The system's CLOCK_MONOTONIC (clock_gettime / clock_nanosleep with TIMER_ABSTIME, both wrapped by
// Xenomai's POSIX skin).
class SystemMonotonicClock final : public MonotonicClock {
 public:
  std::int64_t now_ns() noexcept override;
  void sleep_until_ns(std::int64_t deadline_ns) noexcept override;
};

// One process-wide instance for sources that are not given a clock.
MonotonicClock& system_monotonic_clock() noexcept;

}  // namespace cellguard::daq
