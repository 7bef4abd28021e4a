#include "daemon/rt/wake_signal.hpp"

#include <cerrno>
#include <ctime>

namespace cellguard::rt {

namespace {

constexpr std::int64_t kNsPerS = 1'000'000'000;

timespec to_timespec(std::int64_t ns) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(ns / kNsPerS);
  ts.tv_nsec = static_cast<long>(ns % kNsPerS);
  return ts;
}

}  // namespace

WakeSignal::WakeSignal() noexcept { sem_init(&semaphore_, 0, 0); }

WakeSignal::~WakeSignal() { sem_destroy(&semaphore_); }

void WakeSignal::post() noexcept { sem_post(&semaphore_); }

bool WakeSignal::try_consume() noexcept {
  bool any = false;
  while (sem_trywait(&semaphore_) == 0) any = true;
  return any;
}

WakeSignal::Wait WakeSignal::wait_until(std::int64_t deadline_ns) noexcept {
#if defined(CELLGUARD_RT_XENOMAI)
  // Cobalt's sem_timedwait measures the deadline on CLOCK_REALTIME: convert at the last moment (a step
  // of the realtime clock during the wait shifts this one timeout; the next cycle is exact again).
  timespec mono{}, real{};
  clock_gettime(CLOCK_MONOTONIC, &mono);
  clock_gettime(CLOCK_REALTIME, &real);
  const std::int64_t offset = (static_cast<std::int64_t>(real.tv_sec) - mono.tv_sec) * kNsPerS +
                              (static_cast<std::int64_t>(real.tv_nsec) - mono.tv_nsec);
  const timespec deadline = to_timespec(deadline_ns + offset);
  auto wait_once = [&] { return sem_timedwait(&semaphore_, &deadline); };
#else
  // glibc >= 2.30: the deadline on CLOCK_MONOTONIC itself, immune to realtime clock steps.
  const timespec deadline = to_timespec(deadline_ns);
  auto wait_once = [&] { return sem_clockwait(&semaphore_, CLOCK_MONOTONIC, &deadline); };
#endif
  int result = 0;
  while ((result = wait_once()) != 0 && errno == EINTR) {
  }
  if (result != 0) return Wait::kTimedOut;  // ETIMEDOUT (EINVAL cannot happen with a valid timespec)
  try_consume();                            // coalesce the posts that piled up
  return Wait::kSignalled;
}

}  // namespace cellguard::rt
