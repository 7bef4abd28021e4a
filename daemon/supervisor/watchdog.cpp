#include "daemon/supervisor/watchdog.hpp"

#include <algorithm>

namespace cellguard::supervisor {

Watchdog::Watchdog(SystemdNotifier& notifier, const std::atomic<std::uint64_t>& heartbeat,
                   std::optional<std::chrono::microseconds> interval)
    : notifier_(notifier),
      heartbeat_(heartbeat),
      interval_(interval.value_or(std::chrono::microseconds(0))),
      last_heartbeat_(heartbeat.load(std::memory_order_acquire)) {}

bool Watchdog::tick(Clock::time_point now) {
  if (!enabled()) return false;
  const auto half = interval_ / 2;
  const std::uint64_t beat = heartbeat_.load(std::memory_order_acquire);
  if (beat == last_heartbeat_) {
    if (!unchanged_since_) unchanged_since_ = now;
    stalled_ = now - *unchanged_since_ >= half;
    return false;
  }
  unchanged_since_.reset();
  stalled_ = false;
  if (last_ping_ && now - *last_ping_ < half) return false;
  last_heartbeat_ = beat;
  last_ping_ = now;
  if (!notifier_.watchdog()) return false;
  ++pings_;
  return true;
}

std::chrono::milliseconds Watchdog::poll_interval() const {
  if (!enabled()) return std::chrono::milliseconds(1000);
  return std::max(std::chrono::milliseconds(1),
                  std::chrono::duration_cast<std::chrono::milliseconds>(interval_ / 4));
}

}  // namespace cellguard::supervisor
