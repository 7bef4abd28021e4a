#include "tools/simulation/run_summary.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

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
  has_previous_ = true;
  previous_level_ = cycle.level;
  previous_override_ = overridden;
}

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
                  min_separation_m_ <= 0.0 ? "  CONTACT" : "");
    out << line;
  }
  std::snprintf(
      line, sizeof line, "  protective stops: %llu (%llu cycles); reference limited in %llu cycles\n",
      static_cast<unsigned long long>(override_onsets_), static_cast<unsigned long long>(override_cycles_),
      static_cast<unsigned long long>(limited_cycles_));
  out << line;
}

}  // namespace cellguard::sim
