#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <optional>

#include "daemon/supervisor/systemd_notifier.hpp"

// The service watchdog proves that the control loop runs, not merely the supervisor: WATCHDOG=1 is sent
// only when the control thread's heartbeat counter has advanced since the previous ping. A stalled
// control loop therefore lets the service manager's watchdog expire.
namespace cellguard::supervisor {

class Watchdog {
 public:
  using Clock = std::chrono::steady_clock;

  // interval: the service manager's (SystemdNotifier::watchdog_interval()); nullopt or zero disables.
  // The heartbeat must outlive the watchdog; the control thread increments it once per cycle.
  Watchdog(SystemdNotifier& notifier, const std::atomic<std::uint64_t>& heartbeat,
           std::optional<std::chrono::microseconds> interval);

  bool enabled() const { return interval_.count() > 0; }

  // Call from the supervisor loop at least every poll_interval(). Pings when half the interval has passed
  // since the last ping (or none was sent yet) and the heartbeat advanced since then; returns whether it
  // pinged.
  bool tick(Clock::time_point now);

  // Whether the last tick found the heartbeat unchanged for at least half the interval.
  bool stalled() const { return stalled_; }
  std::uint64_t pings() const { return pings_; }
  std::chrono::microseconds interval() const { return interval_; }
  // How often to call tick(): a quarter of the interval (1 s when disabled).
  std::chrono::milliseconds poll_interval() const;

 private:
  SystemdNotifier& notifier_;
  const std::atomic<std::uint64_t>& heartbeat_;
  std::chrono::microseconds interval_{0};
  std::uint64_t last_heartbeat_ = 0;
  std::optional<Clock::time_point> last_ping_;
  std::optional<Clock::time_point> unchanged_since_;
  bool stalled_ = false;
  std::uint64_t pings_ = 0;
};

}  // namespace cellguard::supervisor
