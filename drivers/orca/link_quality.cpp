#include "drivers/orca/link_quality.hpp"

#include <algorithm>

namespace cellguard::orca {

std::string_view to_text(LinkGrade grade) noexcept {
  switch (grade) {
    case LinkGrade::poor:
      return "poor";
    case LinkGrade::fair:
      return "fair";
    case LinkGrade::good:
      return "good";
    case LinkGrade::excellent:
      return "excellent";
  }
  return "unknown";
}

void QualityWindow::reset() noexcept {
  cycles_.fill(Cycle{});
  next_ = 0;
  count_ = 0;
}

void QualityWindow::record(bool fresh_state, bool late, std::int64_t rtt_us) noexcept {
  cycles_[static_cast<std::size_t>(next_)] = Cycle{rtt_us, fresh_state, late};
  next_ = (next_ + 1) % kCycles;
  count_ = std::min(count_ + 1, kCycles);
}

QualityReport QualityWindow::report(const QualityThresholds& t) const noexcept {
  QualityReport r;
  r.cycles = count_;
  std::int64_t rtt_sum = 0;
  for (int i = 0; i < count_; ++i) {
    const Cycle& c = cycles_[static_cast<std::size_t>(i)];
    r.successes += c.fresh ? 1 : 0;
    r.late_cycles += c.late ? 1 : 0;
    if (c.rtt_us == kNoRoundTrip) continue;
    r.rtt_min_us = r.rtt_samples == 0 ? c.rtt_us : std::min(r.rtt_min_us, c.rtt_us);
    r.rtt_max_us = r.rtt_samples == 0 ? c.rtt_us : std::max(r.rtt_max_us, c.rtt_us);
    rtt_sum += c.rtt_us;
    ++r.rtt_samples;
  }
  if (r.rtt_samples > 0) r.rtt_mean_us = rtt_sum / r.rtt_samples;
  if (count_ > 0) r.success_rate = static_cast<double>(r.successes) / count_;

  // A part-filled window says too little about the link to allow commanding, whatever it holds.
  const bool timed = r.rtt_samples > 0 || !t.needs_round_trip;
  if (count_ < kCycles || r.success_rate < t.fair_success) {
    r.grade = LinkGrade::poor;
  } else if (timed && r.success_rate >= t.excellent_success && r.rtt_max_us <= t.excellent_rtt_max_us &&
             r.late_cycles <= t.excellent_late) {
    r.grade = LinkGrade::excellent;
  } else if (timed && r.success_rate >= t.good_success && r.rtt_max_us <= t.good_rtt_max_us &&
             r.late_cycles <= t.good_late) {
    r.grade = LinkGrade::good;
  } else {
    r.grade = LinkGrade::fair;
  }
  return r;
}

}  // namespace cellguard::orca
