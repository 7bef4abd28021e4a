#include "tools/sim_controller/servo_model.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace cellguard::sim {

orca::JointVector irb140_speed_limits() noexcept {
  constexpr double kDeg = std::numbers::pi / 180.0;
  return {200 * kDeg, 200 * kDeg, 260 * kDeg, 360 * kDeg, 360 * kDeg, 450 * kDeg};
}

ServoModel::ServoModel(const ServoParameters& parameters, const orca::JointVector& q0)
    : p_(parameters), q_(q0), applied_(q0) {
  if (p_.delay_cycles < 0 || p_.delay_cycles >= static_cast<int>(kMaxDelay)) {
    throw std::invalid_argument("servo delay must be 0.." + std::to_string(kMaxDelay - 1) + " cycles");
  }
  if (!(p_.time_constant_s > 0) || !(p_.period_s > 0)) {
    throw std::invalid_argument("servo time constant and period must be > 0");
  }
  delay_line_.fill(q0);
}

void ServoModel::step(const orca::JointVector& reference) noexcept {
  // The delay line holds the last delay_cycles references; the oldest is the one the servo acts on.
  const std::size_t delay = static_cast<std::size_t>(p_.delay_cycles);
  delay_line_[head_] = reference;
  applied_ = delay_line_[(head_ + kMaxDelay - delay) % kMaxDelay];
  head_ = (head_ + 1) % kMaxDelay;
  // Exact discretisation of the lag: each period closes (1 - exp(-T/tau)) of the gap.
  const double fraction = 1.0 - std::exp(-p_.period_s / p_.time_constant_s);
  for (std::size_t i = 0; i < orca::kJoints; ++i) {
    const double max_step = p_.max_speed[i] * p_.period_s;
    const double step = std::clamp((applied_[i] - q_[i]) * fraction, -max_step, max_step);
    q_[i] += step;
    qd_[i] = step / p_.period_s;
  }
}

void ServoModel::stop() noexcept {
  qd_.fill(0.0);
  applied_ = q_;
  delay_line_.fill(q_);
}

}  // namespace cellguard::sim
