#pragma once

#include <cstdint>

#include "daemon/rt/monotonic_clock.hpp"

// Periodic release of a real-time loop on absolute deadlines: release k is at start + k * period on the
// injected clock, so lateness in one cycle never shifts the later ones (no drift).
//
// Overruns. When a cycle's body is still running at the next release time, that release is missed. The
// pacer then skips to the next period boundary still ahead (counting the skipped releases) instead of
// running the missed cycles back to back: a burst of late cycles would only add load when the thread is
// already behind, and each cycle works on the newest input anyway. The overrun is counted once per late
// wait, together with how many releases were lost and how many overruns came in a row (the safety
// contract stops the robot after N in a row).
//
//   PeriodicPacer pacer(clock, 4'000'000);
//   pacer.start();
//   for (;;) {
//     const PeriodicPacer::Release r = pacer.wait_next();   // sleeps until the release
//     body(r);                                             // compute time: clock.now_ns() - r.woke_ns
//   }
namespace cellguard::rt {

class PeriodicPacer {
 public:
  struct Release {
    std::uint64_t cycle = 0;                 // 0, 1, ... one per wait_next(), skipped releases not counted
    std::int64_t release_ns = 0;             // the period boundary this cycle belongs to
    std::int64_t woke_ns = 0;                // when wait_next() returned
    std::int64_t wake_latency_ns = 0;        // woke_ns - release_ns (>= 0)
    std::uint64_t skipped_releases = 0;      // boundaries lost just before this cycle (0: on time)
    std::uint32_t consecutive_overruns = 0;  // late waits in a row, this one included (0: on time)
  };

  // period_ns > 0 (a non-positive period is treated as 1 ns).
  PeriodicPacer(MonotonicClock& clock, std::int64_t period_ns) noexcept;

  // The first release is one period after now (or at first_release_ns when given).
  void start() noexcept;
  void start_at(std::int64_t first_release_ns) noexcept;

  // Sleeps until the next release (skipping boundaries already passed) and reports it.
  Release wait_next() noexcept;

  // Re-phases the period to an external event (e.g. the robot state that paced this cycle): the next
  // release is event_ns + period_ns.
  void rephase(std::int64_t event_ns) noexcept { next_release_ns_ = event_ns + period_ns_; }

  [[nodiscard]] std::int64_t period_ns() const noexcept { return period_ns_; }
  [[nodiscard]] std::int64_t next_release_ns() const noexcept { return next_release_ns_; }
  [[nodiscard]] std::uint64_t cycles() const noexcept { return cycles_; }
  [[nodiscard]] std::uint64_t overruns() const noexcept { return overruns_; }
  [[nodiscard]] std::uint64_t skipped_releases() const noexcept { return skipped_releases_; }
  [[nodiscard]] std::uint32_t consecutive_overruns() const noexcept { return consecutive_overruns_; }

 private:
  MonotonicClock& clock_;
  std::int64_t period_ns_;
  std::int64_t next_release_ns_ = 0;
  std::uint64_t cycles_ = 0;
  std::uint64_t overruns_ = 0;
  std::uint64_t skipped_releases_ = 0;
  std::uint32_t consecutive_overruns_ = 0;
};

}  // namespace cellguard::rt
