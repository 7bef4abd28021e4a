#include "control/evasion.hpp"

#include <algorithm>
#include <cmath>

namespace cellguard::control {
namespace {

// sigma contribution of a force F at a point of frame `frame`: J_p^T F, column by column (only the joints
// that move the frame contribute).
void add_point_torque(const KinematicsData& data, int frame, const Vector3& point, const Vector3& force,
                      JointVector& sigma) noexcept {
  const int moving = RobotModel::joints_moving(frame);
  for (int j = 0; j < moving; ++j) {
    sigma[j] += data.joint_axis[j].cross(point - data.joint_origin[j]).dot(force);
  }
}

}  // namespace

JointVector virtual_torques(const KinematicsData& data, const WireModel& wire, const WireSegments& segments,
                            const std::array<Vector3, kNumFrames>& link_vector) noexcept {
  JointVector sigma = JointVector::Zero();
  const int count = std::min<int>(segments.count, static_cast<int>(wire.segments.size()));
  for (int frame = 1; frame < kNumFrames; ++frame) {
    const Vector3& force = link_vector[frame];
    if (force.isZero(0.0)) continue;
    bool applied = false;
    for (int s = 0; s < count; ++s) {
      if (wire.segments[s].from != frame) continue;
      add_point_torque(data, frame, segments.segment[s].p0, force, sigma);
      add_point_torque(data, frame, segments.segment[s].p1, force, sigma);
      applied = true;
    }
    if (!applied) {
      const int next = frame < kTcpFrame ? frame + 1 : kTcpFrame;
      add_point_torque(data, frame, data.frame[frame].translation(), force, sigma);
      add_point_torque(data, frame, data.frame[next].translation(), force, sigma);
    }
  }
  return sigma;
}

JointVector admittance_step(const JointVector& qd0, const JointVector& sigma, const JointVector& mass,
                            const JointVector& damping, double period_s) noexcept {
  JointVector next;
  for (int j = 0; j < kNumJoints; ++j) {
    const double d = damping[j];
    if (!(d > 0.0)) {
      next[j] = 0.0;
      continue;
    }
    const double a = mass[j] > 0.0 ? std::exp(-d * period_s / mass[j]) : 0.0;
    next[j] = a * qd0[j] + (1.0 - a) * sigma[j] / d;
  }
  return next;
}

JointVector bound_evasion(const JointVector& qd_evasion, const JointVector& q, const JointVector& anchor,
                          const EvasionBounds& bounds) noexcept {
  JointVector bounded = qd_evasion;
  for (int j = 0; j < kNumJoints; ++j) {
    const double rate = qd_evasion[j];
    const double offset = q[j] - anchor[j];
    const bool outwards = rate * offset > 0.0;
    const bool at_offset = outwards && std::abs(offset) >= bounds.max_offset[j];
    const bool at_upper = rate > 0.0 && q[j] >= bounds.upper[j] - bounds.margin;
    const bool at_lower = rate < 0.0 && q[j] <= bounds.lower[j] + bounds.margin;
    if (at_offset || at_upper || at_lower) bounded[j] = 0.0;
  }
  return bounded;
}

}  // namespace cellguard::control
