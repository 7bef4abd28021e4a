#include "daemon/rt/periodic_pacer.hpp"

namespace cellguard::rt {

PeriodicPacer::PeriodicPacer(MonotonicClock& clock, std::int64_t period_ns) noexcept
    : clock_(clock), period_ns_(period_ns > 0 ? period_ns : 1) {}

void PeriodicPacer::start() noexcept { start_at(clock_.now_ns() + period_ns_); }

void PeriodicPacer::start_at(std::int64_t first_release_ns) noexcept {
  next_release_ns_ = first_release_ns;
  cycles_ = 0;
  overruns_ = 0;
  skipped_releases_ = 0;
  consecutive_overruns_ = 0;
}

PeriodicPacer::Release PeriodicPacer::wait_next() noexcept {
  Release r;
  const std::int64_t now = clock_.now_ns();
  if (now > next_release_ns_) {
    // Boundaries strictly before now are lost; the next one at or after now becomes the release.
    const std::int64_t lost = (now - next_release_ns_ - 1) / period_ns_ + 1;
    next_release_ns_ += lost * period_ns_;
    r.skipped_releases = static_cast<std::uint64_t>(lost);
    skipped_releases_ += r.skipped_releases;
    ++overruns_;
    ++consecutive_overruns_;
  } else {
    consecutive_overruns_ = 0;
  }
  if (now < next_release_ns_) clock_.sleep_until_ns(next_release_ns_);

  r.cycle = cycles_++;
  r.release_ns = next_release_ns_;
  r.woke_ns = clock_.now_ns();
  r.wake_latency_ns = r.woke_ns > r.release_ns ? r.woke_ns - r.release_ns : 0;
  r.consecutive_overruns = consecutive_overruns_;
  next_release_ns_ += period_ns_;
  return r;
}

}  // namespace cellguard::rt
