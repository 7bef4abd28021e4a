#include "control/reference_limiter.hpp"

#include <algorithm>
#include <cmath>

namespace cellguard::control {
namespace {

// Largest rate towards a limit `distance` away that lands inside it this step and can still brake to rest
// before it: v T + v^2 / (2 a) <= distance. Braking at a from there keeps satisfying it, so the bound never
// asks for more than the acceleration limit.
double rate_towards_limit(double distance, double period_s, double accel, double max_velocity) noexcept {
  if (!(distance > 0.0)) return 0.0;
  double v = distance / period_s;
  if (accel > 0.0) {
    const double at = accel * period_s;
    v = std::min(v, -at + std::sqrt(at * at + 2.0 * accel * distance));
  }
  return std::min(v, max_velocity);
}

}  // namespace

ReferenceLimits make_reference_limits(const RobotModel& robot, double velocity_scale, double position_margin,
                                      const JointVector& max_acceleration) noexcept {
  ReferenceLimits limits;
  const double scale = std::clamp(velocity_scale, 0.0, 1.0);
  const double margin = std::max(0.0, position_margin);
  for (int j = 0; j < kNumJoints; ++j) {
    const JointModel& joint = robot.joints[j];
    double lower = joint.lower + margin;
    double upper = joint.upper - margin;
    if (lower > upper) lower = upper = 0.5 * (joint.lower + joint.upper);
    limits.lower[j] = lower;
    limits.upper[j] = upper;
    limits.max_velocity[j] = std::max(0.0, joint.max_velocity * scale);
    limits.max_acceleration[j] = std::max(0.0, max_acceleration[j]);
  }
  return limits;
}

LimitedReference limit_reference(const ReferenceLimits& limits, double period_s, const JointVector& q_prev,
                                 const JointVector& qd_prev, const JointVector& qd_desired) noexcept {
  LimitedReference out;
  JointVector box_lower;
  JointVector box_upper;
  for (int j = 0; j < kNumJoints; ++j) {
    const double a = limits.max_acceleration[j];
    const double vmax = limits.max_velocity[j];
    box_upper[j] = rate_towards_limit(limits.upper[j] - q_prev[j], period_s, a, vmax);
    box_lower[j] = -rate_towards_limit(q_prev[j] - limits.lower[j], period_s, a, vmax);
  }

  // A non-finite desired rate is no command: brake instead.
  JointVector desired = qd_desired;
  if (!desired.allFinite()) {
    desired = braking_rate(limits, period_s, qd_prev);
    out.limited = true;
  }

  // Uniform scale into the box (it contains zero).
  double scale = 1.0;
  for (int j = 0; j < kNumJoints; ++j) {
    if (desired[j] > box_upper[j]) scale = std::min(scale, box_upper[j] / desired[j]);
    if (desired[j] < box_lower[j]) scale = std::min(scale, box_lower[j] / desired[j]);
  }
  scale = std::clamp(scale, 0.0, 1.0);
  const JointVector target = scale * desired;

  // Uniform scale of the change into the acceleration bounds.
  const JointVector change = target - qd_prev;
  double accel_scale = 1.0;
  for (int j = 0; j < kNumJoints; ++j) {
    const double step = limits.max_acceleration[j] * period_s;
    const double magnitude = std::abs(change[j]);
    if (magnitude > step) accel_scale = std::min(accel_scale, step / magnitude);
  }
  // An admissible change is taken as asked: qd_prev + (target - qd_prev) can round 1 ulp off target, which
  // would report a reference as limited that was not.
  JointVector qd = accel_scale < 1.0 ? JointVector(qd_prev + accel_scale * change) : target;

  // Final guard per joint: within the acceleration step where the box allows it, always within the box.
  for (int j = 0; j < kNumJoints; ++j) {
    const double step = limits.max_acceleration[j] * period_s;
    double v = std::clamp(qd[j], qd_prev[j] - step, qd_prev[j] + step);
    v = std::clamp(v, box_lower[j], box_upper[j]);
    qd[j] = v;
  }

  out.limited = out.limited || scale < 1.0 || accel_scale < 1.0 || qd != desired;
  out.qd = qd;
  out.q = q_prev + qd * period_s;
  // Rounding of q_prev + qd T must not cross a limit the rate was chosen to respect.
  for (int j = 0; j < kNumJoints; ++j) {
    if (qd[j] > 0.0 && q_prev[j] <= limits.upper[j]) out.q[j] = std::min(out.q[j], limits.upper[j]);
    if (qd[j] < 0.0 && q_prev[j] >= limits.lower[j]) out.q[j] = std::max(out.q[j], limits.lower[j]);
  }
  return out;
}

JointVector braking_rate(const ReferenceLimits& limits, double period_s,
                         const JointVector& qd_prev) noexcept {
  double reduction = 1.0;  // fraction of qd_prev removed this step
  for (int j = 0; j < kNumJoints; ++j) {
    const double magnitude = std::abs(qd_prev[j]);
    if (magnitude > 0.0) reduction = std::min(reduction, limits.max_acceleration[j] * period_s / magnitude);
  }
  if (!qd_prev.allFinite()) return JointVector::Zero();
  return (1.0 - std::clamp(reduction, 0.0, 1.0)) * qd_prev;
}

}  // namespace cellguard::control
