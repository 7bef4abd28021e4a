#pragma once

#include <semaphore.h>

#include <cstdint>

// Wakes a real-time thread when a hand-off has something new (e.g. the link thread publishes robot state
// k and the control thread waits for it, with its own deadline as the timeout). A POSIX semaphore: the
// calls (sem_post, sem_timedwait / sem_clockwait, sem_trywait) are wrapped by Xenomai's POSIX skin, and
// sem_post is async-signal-safe. The data itself travels through a LatestValue; the signal only says
// "look now", so posts that pile up while the waiter is busy are coalesced into one wake-up.
namespace cellguard::rt {

class WakeSignal {
 public:
  enum class Wait { kSignalled, kTimedOut };

  WakeSignal() noexcept;
  WakeSignal(const WakeSignal&) = delete;
  WakeSignal& operator=(const WakeSignal&) = delete;
  ~WakeSignal();

  // Any thread. Never blocks.
  void post() noexcept;

  // The waiting thread. Returns kSignalled when a post arrived (now or since the last wait; several are
  // consumed at once) or kTimedOut at the absolute CLOCK_MONOTONIC deadline.
  Wait wait_until(std::int64_t deadline_ns) noexcept;

  // The waiting thread: consumes any pending posts without blocking; true when there were some.
  bool try_consume() noexcept;

 private:
  sem_t semaphore_;
};

}  // namespace cellguard::rt
