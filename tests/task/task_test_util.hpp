#pragma once

#include <cmath>
#include <numbers>
#include <random>

#include "control/task_trajectory.hpp"

// Random poses and limits for the property tests (fixed seeds in the tests).
namespace cellguard::control::testing {

inline Vector3 random_unit_vector(std::mt19937& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Vector3 v;
  do {
    v = Vector3(normal(rng), normal(rng), normal(rng));
  } while (v.norm() < 1e-3);
  return v.normalized();
}

inline Quaternion random_orientation(std::mt19937& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Quaternion q(normal(rng), normal(rng), normal(rng), normal(rng));
  return q.normalized();
}

inline TaskPose random_pose(std::mt19937& rng) {
  std::uniform_real_distribution<double> coordinate(-0.8, 0.8);
  return {Vector3(coordinate(rng), coordinate(rng), coordinate(rng)), random_orientation(rng)};
}

inline MotionLimits random_limits(std::mt19937& rng) {
  std::uniform_real_distribution<double> factor(0.2, 3.0);
  MotionLimits limits;
  limits.linear_speed *= factor(rng);
  limits.linear_accel *= factor(rng);
  limits.angular_speed *= factor(rng);
  limits.angular_accel *= factor(rng);
  return limits;
}

// The angle between two orientations (q and -q are the same), rad.
// Through atan2: acos loses precision near 0.
inline double angle_between(const Quaternion& a, const Quaternion& b) {
  const Quaternion d = a.normalized() * b.normalized().conjugate();
  return 2.0 * std::atan2(d.vec().norm(), std::abs(d.w()));
}

}  // namespace cellguard::control::testing
