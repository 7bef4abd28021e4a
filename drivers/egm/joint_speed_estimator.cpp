#include "drivers/egm/joint_speed_estimator.hpp"

#include "drivers/orca/sequence.hpp"

namespace cellguard::egm {

orca::JointVector JointSpeedEstimator::estimate(const orca::JointVector& q, std::int32_t seq) const noexcept {
  orca::JointVector qd{};
  if (!has_previous_) return qd;
  const std::int32_t periods = orca::seq_distance(seq_, seq);
  if (periods < 1 || periods > kMaxGapPeriods) return qd;
  const double dt = period_s_ * periods;
  // The first-order filter over dt (backward Euler, stable for any gap): the weight of the new difference.
  const double weight = time_constant_s_ > 0.0 ? dt / (time_constant_s_ + dt) : 1.0;
  for (std::size_t i = 0; i < orca::kJoints; ++i) {
    const double raw = (q[i] - q_[i]) / dt;
    qd[i] = qd_[i] + weight * (raw - qd_[i]);
  }
  return qd;
}

void JointSpeedEstimator::accept(const orca::JointVector& q, std::int32_t seq,
                                 const orca::JointVector& qd) noexcept {
  q_ = q;
  qd_ = qd;
  seq_ = seq;
  has_previous_ = true;
}

}  // namespace cellguard::egm
