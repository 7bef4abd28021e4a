#pragma once

// Joint speeds for a controller that reports positions only (EgmRobot carries no speeds): the difference
// of two accepted positions over the controller's own time between them, low-pass filtered. The time
// comes from the header seqno, which the controller counts once per \SampleRate period, so network jitter
// on arrival does not enter the difference. Allocation-free and clock-free; the caller feeds each accepted
// state once.

#include <cstdint>

#include "drivers/orca/samples.hpp"

namespace cellguard::egm {

class JointSpeedEstimator {
 public:
  // period_s: the controller's period; time_constant_s: of the first-order filter (0: no filtering).
  JointSpeedEstimator(double period_s, double time_constant_s) noexcept
      : period_s_(period_s), time_constant_s_(time_constant_s) {}

  // Forgets the history: the next estimate is zero (a new session starts at rest, bumplessly).
  void restart() noexcept { has_previous_ = false; }

  // The estimate at position q (rad) with sequence number seq, not yet taken over: the state may still be
  // refused. Gaps of several periods use their whole length; beyond kMaxGapPeriods the difference says
  // nothing about the present motion and the estimate starts again from zero.
  [[nodiscard]] orca::JointVector estimate(const orca::JointVector& q, std::int32_t seq) const noexcept;

  // Takes over the state that estimate() was asked about, with its estimate.
  void accept(const orca::JointVector& q, std::int32_t seq, const orca::JointVector& qd) noexcept;

  static constexpr std::int32_t kMaxGapPeriods = 25;  // 100 ms at 250 Hz

 private:
  double period_s_;
  double time_constant_s_;
  bool has_previous_ = false;
  orca::JointVector q_{};
  orca::JointVector qd_{};
  std::int32_t seq_ = 0;
};

}  // namespace cellguard::egm
