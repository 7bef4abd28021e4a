#pragma once

// Figures of a run, accumulated cycle by cycle (from a running simulation or from a log): time in each
// danger level, the largest task errors in each level, the smallest true separation, the overrides and
// protective stops, the task's progress, and how much of the time close to a person was detected.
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
  double task_time_s = std::numeric_limits<double>::quiet_NaN();       // the task clock; NaN: unknown
  control::OverrideReason override_reason = control::OverrideReason::kNone;
  bool limited = false;
};

class RunSummary {
 public:
  static constexpr int kLevels = 5;  // Table I, the protective stop and the start-up wait
  // True separations below which a person is "near" and "very near" the robot.
  static constexpr double kNearSeparation = 0.25;      // m
  static constexpr double kVeryNearSeparation = 0.15;  // m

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

  // Protective stops entered (onsets of level kStop, the first cycle included), by the override reason of
  // the onset cycle.
  std::uint64_t stop_onsets(control::OverrideReason reason) const noexcept {
    return stop_onsets_[static_cast<std::uint8_t>(reason)];
  }
  std::uint64_t stop_onsets() const noexcept;                         // all causes
  double longest_stop_s() const noexcept { return longest_stop_s_; }  // longest uninterrupted level kStop

  // The task clock at the last cycle (NaN: unknown), against the time from the first cycle in phase
  // kRunning to the end of the run: what the clock would show had nothing held the task up (0 before the
  // task ran). The clock a cycle reports is the one it started with, so an unhindered run falls one period
  // short of 1.
  double task_time_s() const noexcept { return task_time_s_; }
  double nominal_task_time_s() const noexcept { return nominal_task_time_s_; }
  double task_progress() const noexcept;  // task_time_s / nominal_task_time_s; NaN unknown or nominal 0

  // Time with the true separation below kNearSeparation, and of it the time the controller saw danger
  // (medium, high or stop); the same below kVeryNearSeparation, where only high or stop counts.
  double near_time_s() const noexcept { return near_time_s_; }
  double near_detected_s() const noexcept { return near_detected_s_; }
  double very_near_time_s() const noexcept { return very_near_time_s_; }
  double very_near_detected_s() const noexcept { return very_near_detected_s_; }
  bool contact() const noexcept { return contact_; }  // a cycle with true separation <= 0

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
  // Indexed by the reason's code: a log may carry codes this build has no name for.
  std::array<std::uint64_t, 256> stop_onsets_{};
  double stop_s_ = 0.0;  // the current run of level kStop
  double longest_stop_s_ = 0.0;
  double task_time_s_ = std::numeric_limits<double>::quiet_NaN();
  bool task_started_ = false;
  double nominal_task_time_s_ = 0.0;
  double near_time_s_ = 0.0;
  double near_detected_s_ = 0.0;
  double very_near_time_s_ = 0.0;
  double very_near_detected_s_ = 0.0;
  bool contact_ = false;
  bool has_previous_ = false;
  control::DangerLevel previous_level_ = control::DangerLevel::kLow;
  bool previous_override_ = false;
};

}  // namespace cellguard::sim
