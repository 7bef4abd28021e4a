#pragma once

// A counting wake-up between two real-time threads: a POSIX semaphore (sem_post is async-signal-safe
// and wait-free for the poster; Xenomai's POSIX skin wraps sem_*), waited on with an absolute
// CLOCK_MONOTONIC deadline so that a missing event never stalls the waiter past its own period.
#include <semaphore.h>

#include <cerrno>
#include <cstdint>
#include <ctime>

namespace cellguard::runtime {

class WakeEvent {
 public:
  WakeEvent() noexcept { sem_init(&sem_, 0, 0); }
  ~WakeEvent() { sem_destroy(&sem_); }
  WakeEvent(const WakeEvent&) = delete;
  WakeEvent& operator=(const WakeEvent&) = delete;

  void post() noexcept { sem_post(&sem_); }

  // Forgets posts nobody waited for (e.g. answers to cycles that ran on their own deadline).
  void drain() noexcept {
    while (sem_trywait(&sem_) == 0) {
    }
  }

  // True when a post was taken, false at the deadline.
  bool wait_until_ns(std::int64_t deadline_ns) noexcept {
    timespec ts{};
    ts.tv_sec = static_cast<time_t>(deadline_ns / 1'000'000'000);
    ts.tv_nsec = static_cast<long>(deadline_ns % 1'000'000'000);
    for (;;) {
      if (sem_clockwait(&sem_, CLOCK_MONOTONIC, &ts) == 0) return true;
      if (errno != EINTR) return false;
    }
  }

 private:
  sem_t sem_{};
};

}  // namespace cellguard::runtime
