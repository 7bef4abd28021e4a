#include "drivers/simdaq/joint_state_provider.hpp"

namespace cellguard::simdaq {

void SettableJointState::set(const control::JointVector& q, const control::JointVector& qd,
                             std::int64_t timestamp_ns) noexcept {
  state_.q = q;
  state_.qd = qd;
  state_.timestamp_ns = timestamp_ns;
  available_ = true;
}

bool SettableJointState::latest(JointState& out) const noexcept {
  if (!available_) {
    return false;
  }
  out = state_;
  return true;
}

}  // namespace cellguard::simdaq
