#include "drivers/daq/monotonic_clock.hpp"

#include <cerrno>
#include <ctime>

namespace cellguard::daq {

namespace {
constexpr std::int64_t kNsPerSecond = 1'000'000'000;
// Constant-initialised: no guard variable (and no lock) on first use from a real-time thread.
constinit SystemMonotonicClock g_system_clock;
}  // namespace

std::int64_t SystemMonotonicClock::now_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * kNsPerSecond + ts.tv_nsec;
}

void SystemMonotonicClock::sleep_until_ns(std::int64_t deadline_ns) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline_ns / kNsPerSecond);
  ts.tv_nsec = static_cast<long>(deadline_ns % kNsPerSecond);
  // A signal interrupts the sleep; the deadline is absolute, so sleeping again loses nothing.
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

MonotonicClock& system_monotonic_clock() noexcept { return g_system_clock; }

}  // namespace cellguard::daq
