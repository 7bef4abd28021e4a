#pragma once

#include <cstdint>

// The real-time threads' clock behind a small interface, so that the pacing and the loop bodies are
// testable with a fake clock that moves only when the test says so.
namespace cellguard::rt {

class MonotonicClock {
 public:
  virtual ~MonotonicClock() = default;
  // Nanoseconds on CLOCK_MONOTONIC.
  virtual std::int64_t now_ns() noexcept = 0;
  // Returns once now_ns() >= deadline_ns. Absolute, so that periodic pacing does not drift.
  virtual void sleep_until_ns(std::int64_t deadline_ns) noexcept = 0;
};

// clock_gettime(CLOCK_MONOTONIC) and clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME), both wrapped by
// Xenomai's POSIX skin. A signal interrupting the sleep resumes it (the deadline is absolute).
class SystemMonotonicClock final : public MonotonicClock {
 public:
  std::int64_t now_ns() noexcept override;
  void sleep_until_ns(std::int64_t deadline_ns) noexcept override;
};

// One process-wide instance for code that is not given a clock.
MonotonicClock& system_monotonic_clock() noexcept;

}  // namespace cellguard::rt
