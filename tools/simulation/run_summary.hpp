#pragma once

// Figures of a run, accumulated cycle by cycle (from a running simulation or from a log): time in each
// danger level, the largest task errors in each level, the smallest true separation and the overrides.
#include <array>
#include <cstdint>
#include <limits>
#include <ostream>

#include "control/cycle.hpp"

namespace cellguard::sim {

struct CycleFigures {
  double period_s = 0.004;
  control::DangerLevel level = control::DangerLevel::kLow;
  control::TaskPhase phase = control::TaskPhase::kRunning;
  double e_pos_m = 0.0;
  double e_ori_rad = 0.0;
  double min_separation_m = std::numeric_limits<double>::quiet_NaN();  // NaN: unknown (real cell)
  control::OverrideReason override_reason = control::OverrideReason::kNone;
  bool limited = false;
};

class RunSummary {
 public:
  static constexpr int kLevels = 4;

  void add(const CycleFigures& cycle) noexcept;

  std::uint64_t cycles() const noexcept { return cycles_; }
  double duration_s() const noexcept { return duration_s_; }
  double time_in(control::DangerLevel level) const noexcept { return level_time_s_[index(level)]; }
  // Largest errors while in a level, leaving out the approach phase (the robot is still on its way to the
  // task) and the recovery phase (the error is being brought back on purpose).
  double max_e_pos(control::DangerLevel level) const noexcept { return max_e_pos_[index(level)]; }
  double max_e_ori(control::DangerLevel level) const noexcept { return max_e_ori_[index(level)]; }
  double min_separation_m() const noexcept { return min_separation_m_; }  // +inf: no person, NaN: unknown
  std::uint64_t override_cycles() const noexcept { return override_cycles_; }
  std::uint64_t override_onsets() const noexcept { return override_onsets_; }
  std::uint64_t limited_cycles() const noexcept { return limited_cycles_; }
  // Number of transitions into each level (how often the level was entered).
  std::uint64_t entries(control::DangerLevel level) const noexcept { return entries_[index(level)]; }

  void print(std::ostream& out) const;

 private:
  static int index(control::DangerLevel level) noexcept { return static_cast<int>(level); }

  std::uint64_t cycles_ = 0;
  double duration_s_ = 0.0;
  std::array<double, kLevels> level_time_s_{};
  std::array<double, kLevels> max_e_pos_{};
  std::array<double, kLevels> max_e_ori_{};
  std::array<std::uint64_t, kLevels> entries_{};
  double min_separation_m_ = std::numeric_limits<double>::infinity();
  bool separation_known_ = true;
  std::uint64_t override_cycles_ = 0;
  std::uint64_t override_onsets_ = 0;
  std::uint64_t limited_cycles_ = 0;
  bool has_previous_ = false;
  control::DangerLevel previous_level_ = control::DangerLevel::kLow;
  bool previous_override_ = false;
};

}  // namespace cellguard::sim
