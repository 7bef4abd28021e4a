#pragma once

// The controller's joint servo as the daemon sees it: a reference takes a few cycles to reach the servo
// (transport and interpolation delay), then each joint follows it with a first-order lag, never faster
// than the robot's speed limits.

#include <array>
#include <cstddef>

#include "drivers/orca/samples.hpp"

namespace cellguard::sim {

// IRB 140 axis speed limits, rad/s (200, 200, 260, 360, 360, 450 deg/s).
[[nodiscard]] orca::JointVector irb140_speed_limits() noexcept;

struct ServoParameters {
  int delay_cycles = 2;            // cycles from a reference arriving to the servo acting on it
  double time_constant_s = 0.016;  // first-order lag of each joint
  double period_s = 0.004;
  orca::JointVector max_speed = irb140_speed_limits();
};

class ServoModel {
 public:
  static constexpr std::size_t kMaxDelay = 16;

  // Starts at rest at q0, holding q0. Throws std::invalid_argument on bad parameters.
  ServoModel(const ServoParameters& parameters, const orca::JointVector& q0);

  // Feeds this cycle's reference (the last one applies again when no command came) and advances one
  // period. Does not allocate.
  void step(const orca::JointVector& reference) noexcept;
  // Brakes: the robot stands still where it is and the delayed references are forgotten.
  void stop() noexcept;

  [[nodiscard]] const orca::JointVector& q() const noexcept { return q_; }
  [[nodiscard]] const orca::JointVector& qd() const noexcept { return qd_; }
  // The reference the servo is acting on now (after the delay).
  [[nodiscard]] const orca::JointVector& applied_reference() const noexcept { return applied_; }

 private:
  ServoParameters p_;
  orca::JointVector q_{};
  orca::JointVector qd_{};
  orca::JointVector applied_{};
  std::array<orca::JointVector, kMaxDelay> delay_line_{};
  std::size_t head_ = 0;
};

}  // namespace cellguard::sim
