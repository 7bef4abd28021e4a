#include "tools/simulation/run_summary.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <numeric>
#include <string>

namespace cellguard::sim {

void RunSummary::add(const CycleFigures& cycle) noexcept {
  const int level = index(cycle.level);
  ++cycles_;
  duration_s_ += cycle.period_s;
  level_time_s_[level] += cycle.period_s;
  if (!has_previous_ || previous_level_ != cycle.level) ++entries_[level];
  const bool settled =
      cycle.phase != control::TaskPhase::kApproach && cycle.phase != control::TaskPhase::kRecovering;
  if (settled) {
    max_e_pos_[level] = std::max(max_e_pos_[level], cycle.e_pos_m);
    max_e_ori_[level] = std::max(max_e_ori_[level], cycle.e_ori_rad);
  }
  if (std::isnan(cycle.min_separation_m)) {
    separation_known_ = false;
  } else {
    min_separation_m_ = std::min(min_separation_m_, cycle.min_separation_m);
  }
  const bool overridden = cycle.override_reason != control::OverrideReason::kNone;
  if (overridden) ++override_cycles_;
  if (overridden && !(has_previous_ && previous_override_)) ++override_onsets_;
  if (cycle.limited) ++limited_cycles_;

  const bool stop = cycle.level == control::DangerLevel::kStop;
  if (stop) {
    if (!(has_previous_ && previous_level_ == control::DangerLevel::kStop)) {
      ++stop_onsets_[static_cast<std::uint8_t>(cycle.override_reason)];
      stop_s_ = 0.0;
    }
    stop_s_ += cycle.period_s;
    longest_stop_s_ = std::max(longest_stop_s_, stop_s_);
  }

  task_time_s_ = cycle.task_time_s;
  task_started_ = task_started_ || cycle.phase == control::TaskPhase::kRunning;
  if (task_started_) nominal_task_time_s_ += cycle.period_s;

  // NaN (unknown) compares false: such cycles count as neither near nor contact.
  const double separation = cycle.min_separation_m;
  if (separation < kNearSeparation) {
    near_time_s_ += cycle.period_s;
    // Named levels, not "above low": the start-up wait is not a detection.
    if (cycle.level == control::DangerLevel::kMedium || cycle.level == control::DangerLevel::kHigh || stop)
      near_detected_s_ += cycle.period_s;
  }
  if (separation < kVeryNearSeparation) {
    very_near_time_s_ += cycle.period_s;
    if (cycle.level == control::DangerLevel::kHigh || stop) very_near_detected_s_ += cycle.period_s;
  }
  if (separation <= 0.0) contact_ = true;

  has_previous_ = true;
  previous_level_ = cycle.level;
  previous_override_ = overridden;
}

std::uint64_t RunSummary::stop_onsets() const noexcept {
  return std::accumulate(stop_onsets_.begin(), stop_onsets_.end(), std::uint64_t{0});
}

double RunSummary::task_progress() const noexcept {
  if (std::isnan(task_time_s_) || !(nominal_task_time_s_ > 0.0))
    return std::numeric_limits<double>::quiet_NaN();
  return task_time_s_ / nominal_task_time_s_;
}

namespace {

// "near (< 0.25 m):  95.2 % of 2.10 s at medium or above", or "no close approach".
void print_close_time(std::ostream& out, const char* name, double threshold_m, double detected_s,
                      double total_s, const char* levels) {
  char line[160];
  if (total_s > 0.0) {
    std::snprintf(line, sizeof line, "    %-9s (< %.2f m): %5.1f %% of %.2f s at %s\n", name, threshold_m,
                  100.0 * detected_s / total_s, total_s, levels);
  } else {
    std::snprintf(line, sizeof line, "    %-9s (< %.2f m): no close approach\n", name, threshold_m);
  }
  out << line;
}

}  // namespace

void RunSummary::print(std::ostream& out) const {
  char line[160];
  std::snprintf(line, sizeof line, "%llu cycles, %.2f s\n", static_cast<unsigned long long>(cycles_),
                duration_s_);
  out << line;
  out << "  level    time_s  share  entered  max_e_pos_mm  max_e_ori_deg\n";
  for (int i = 0; i < kLevels; ++i) {
    const auto level = static_cast<control::DangerLevel>(i);
    const double share = duration_s_ > 0.0 ? 100.0 * level_time_s_[i] / duration_s_ : 0.0;
    std::snprintf(line, sizeof line, "  %-7s %7.2f %5.1f%% %8llu %13.2f %14.2f\n", control::to_string(level),
                  level_time_s_[i], share, static_cast<unsigned long long>(entries_[i]), 1e3 * max_e_pos_[i],
                  max_e_ori_[i] * 180.0 / std::numbers::pi);
    out << line;
  }
  if (!separation_known_) {
    out << "  minimum separation: unknown (no simulator truth)\n";
  } else if (std::isinf(min_separation_m_)) {
    out << "  minimum separation: no person in the cell\n";
  } else {
    std::snprintf(line, sizeof line, "  minimum separation: %.3f m%s\n", min_separation_m_,
                  contact_ ? "  CONTACT" : "");
    out << line;
  }
  std::snprintf(line, sizeof line, "  overrides: %llu (%llu cycles); reference limited in %llu cycles\n",
                static_cast<unsigned long long>(override_onsets_),
                static_cast<unsigned long long>(override_cycles_),
                static_cast<unsigned long long>(limited_cycles_));
  out << line;

  std::string causes;
  for (std::size_t code = 0; code < stop_onsets_.size(); ++code) {
    if (stop_onsets_[code] == 0) continue;
    causes += (causes.empty() ? "" : ", ") +
              std::string(control::to_string(static_cast<control::OverrideReason>(code))) + ' ' +
              std::to_string(stop_onsets_[code]);
  }
  if (causes.empty()) {
    out << "  stops by cause: none\n";
  } else {
    std::snprintf(line, sizeof line, "; longest %.2f s\n", longest_stop_s_);
    out << "  stops by cause: " << causes << line;
  }

  const double progress = task_progress();
  if (std::isnan(progress)) {
    out << (std::isnan(task_time_s_) ? "  task progress: unknown (no task clock)\n"
                                     : "  task progress: unknown (the task never ran)\n");
  } else {
    std::snprintf(line, sizeof line, "  task progress: %.2f s of %.2f s nominal (%.1f %%)\n", task_time_s_,
                  nominal_task_time_s_, 100.0 * progress);
    out << line;
  }

  if (!separation_known_) {
    out << "  close approach: unknown (no simulator truth)\n";
  } else {
    out << "  close approach detected:\n";
    print_close_time(out, "near", kNearSeparation, near_detected_s_, near_time_s_, "medium or above");
    print_close_time(out, "very near", kVeryNearSeparation, very_near_detected_s_, very_near_time_s_,
                     "high or stop");
  }
}

}  // namespace cellguard::sim
