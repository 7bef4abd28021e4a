#include "control/task_trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace cellguard::control {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

// Below this a distance (m) or an angle (rad) counts as no motion: its direction is undefined.
constexpr double kNegligibleMotion = 1e-12;

// The shared normalised profile s(t) in [0, 1]: accelerate for ta, cruise, decelerate for ta, total T.
// The acceleration phases follow a raised cosine, so the acceleration is continuous (zero at the start and
// end of each ramp) and the jerk is bounded. Peak rate 1/(T - ta), peak acceleration 2/(ta (T - ta)).
struct ProfilePoint {
  double s = 0.0;
  double rate = 0.0;  // ds/dt
};

ProfilePoint ramp_up(double t, double ta, double peak_rate) noexcept {
  const double phase = kTwoPi * t / ta;
  return {peak_rate * (t * t / (2.0 * ta) + ta / (kTwoPi * kTwoPi) * (std::cos(phase) - 1.0)),
          peak_rate * (t / ta - std::sin(phase) / kTwoPi)};
}

ProfilePoint profile(double t, double duration, double ta) noexcept {
  const double peak_rate = 1.0 / (duration - ta);
  if (t < ta) {
    return ramp_up(t, ta, peak_rate);
  }
  if (t <= duration - ta) {
    return {peak_rate * (t - 0.5 * ta), peak_rate};
  }
  // Deceleration mirrors the acceleration: s(T - u) = 1 - s_up(u).
  const ProfilePoint mirrored = ramp_up(duration - t, ta, peak_rate);
  return {1.0 - mirrored.s, mirrored.rate};
}

bool finite(const Vector3& v) noexcept { return v.allFinite(); }

[[noreturn]] void reject(int waypoint, const std::string& why) {
  throw std::invalid_argument(waypoint < 0 ? "task: " + why
                                           : "task: waypoint " + std::to_string(waypoint) + ": " + why);
}

void check_limit(double value, const char* name) {
  if (!std::isfinite(value) || value <= 0.0) {
    reject(-1, std::string("limits: ") + name + " must be finite and > 0 (is " + std::to_string(value) + ")");
  }
}

}  // namespace

Vector3 orientation_error(const Quaternion& desired, const Quaternion& actual) noexcept {
  Quaternion q = desired * actual.conjugate();
  const double norm = q.norm();
  if (!(norm > 0.0) || !std::isfinite(norm)) {
    return Vector3::Zero();
  }
  q.coeffs() /= norm;
  // q and -q are the same rotation; the one with w >= 0 gives the angle in [0, pi].
  if (q.w() < 0.0) {
    q.coeffs() = -q.coeffs();
  }
  const Vector3 v = q.vec();
  const double sin_half = v.norm();
  if (sin_half < 1e-9) {
    // angle/sin(angle/2) -> 2/w: first-order exact, no division by a vanishing norm.
    return (2.0 / q.w()) * v;
  }
  const double angle = 2.0 * std::atan2(sin_half, q.w());
  return (angle / sin_half) * v;
}

PoseMove::PoseMove(const TaskPose& from, const TaskPose& to, const MotionLimits& limits) noexcept
    : from_{from.position, from.orientation.normalized()}, to_{to.position, to.orientation.normalized()} {
  const Vector3 delta = to_.position - from_.position;
  distance_ = delta.norm();
  if (distance_ > kNegligibleMotion) {
    direction_ = delta / distance_;
  } else {
    distance_ = 0.0;
  }
  const Vector3 rotation = orientation_error(to_.orientation, from_.orientation);
  angle_ = rotation.norm();
  if (angle_ > kNegligibleMotion) {
    axis_ = rotation / angle_;
  } else {
    angle_ = 0.0;
  }
  if (distance_ == 0.0 && angle_ == 0.0) {
    return;  // duration 0: sample() gives `to` at rest
  }

  // One profile for both: with peak rate 1/u and ramp time ta (ta <= u, T = ta + u), each part's peak
  // speed is D/u and its peak acceleration 2 D/(ta u). The shortest T meeting all four bounds:
  const double min_cruise_end = std::max(distance_ / limits.linear_speed, angle_ / limits.angular_speed);
  const double min_ramp_product =
      2.0 * std::max(distance_ / limits.linear_accel, angle_ / limits.angular_accel);
  const double triangular = std::sqrt(min_ramp_product);
  if (triangular >= min_cruise_end) {
    accel_time_ = triangular;  // the speed bound is not reached: no cruise phase
    duration_ = 2.0 * triangular;
  } else {
    accel_time_ = min_ramp_product / min_cruise_end;
    duration_ = min_cruise_end + accel_time_;
  }
}

TaskReference PoseMove::sample(double t) const noexcept {
  TaskReference ref;
  if (!(t < duration_)) {  // also catches NaN: rest at the end is the safe answer
    ref.pose = to_;
    return ref;
  }
  if (t <= 0.0) {
    ref.pose = from_;
    return ref;
  }
  const ProfilePoint p = profile(t, duration_, accel_time_);
  ref.pose.position = from_.position + (p.s * distance_) * direction_;
  ref.pose.orientation = Quaternion(Eigen::AngleAxisd(p.s * angle_, axis_)) * from_.orientation;
  ref.linear_velocity = (p.rate * distance_) * direction_;
  ref.angular_velocity = (p.rate * angle_) * axis_;
  return ref;
}

TaskTrajectory::TaskTrajectory(const TaskSpec& spec) : spec_(spec) {
  if (spec.count < 1 || spec.count > kMaxWaypoints) {
    reject(-1, "needs 1 to " + std::to_string(kMaxWaypoints) + " waypoints (has " +
                   std::to_string(spec.count) + ")");
  }
  switch (spec.kind) {
    case TaskKind::kFixedPose:
      if (spec.count != 1) {
        reject(-1, "a fixed pose has exactly 1 waypoint (has " + std::to_string(spec.count) + ")");
      }
      break;
    case TaskKind::kLinearPath:
      if (spec.count != 2) {
        reject(-1, "a linear path has exactly 2 end poses (has " + std::to_string(spec.count) + ")");
      }
      break;
    case TaskKind::kWaypoints:
      break;
    default:
      reject(-1, "unknown task kind");
  }
  check_limit(spec.limits.linear_speed, "linear_speed");
  check_limit(spec.limits.linear_accel, "linear_accel");
  check_limit(spec.limits.angular_speed, "angular_speed");
  check_limit(spec.limits.angular_accel, "angular_accel");
  for (int i = 0; i < spec.count; ++i) {
    Waypoint& w = spec_.waypoints[static_cast<std::size_t>(i)];
    if (!finite(w.pose.position)) {
      reject(i, "position is not finite");
    }
    if (!w.pose.orientation.coeffs().allFinite() || std::abs(w.pose.orientation.norm() - 1.0) > 1e-6) {
      reject(i, "orientation is not a unit quaternion");
    }
    if (!std::isfinite(w.dwell_s) || w.dwell_s < 0.0) {
      reject(i, "dwell must be finite and >= 0 (is " + std::to_string(w.dwell_s) + ")");
    }
    w.pose.orientation.normalize();
  }

  const int n = spec_.count;
  const int move_count = spec_.cyclic ? n : n - 1;
  double t = 0.0;
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    start_s_[k] = t;
    t += spec_.waypoints[k].dwell_s;
    if (i < move_count) {
      const auto next = static_cast<std::size_t>((i + 1) % n);
      moves_[k] = PoseMove(spec_.waypoints[k].pose, spec_.waypoints[next].pose, spec_.limits);
      t += moves_[k].duration();
    }
  }
  cycle_duration_ = n == 1 ? 0.0 : t;
}

TaskReference TaskTrajectory::sample(double task_time_s) const noexcept {
  TaskReference ref;
  const int n = spec_.count;
  if (n < 1) {
    return ref;  // default-constructed: nothing to follow
  }
  if (n == 1 || !(task_time_s > 0.0)) {  // also NaN: the first pose
    ref.pose = spec_.waypoints[0].pose;
    return ref;
  }
  double t = task_time_s;
  if (spec_.cyclic) {
    if (!(cycle_duration_ > 0.0)) {
      ref.pose = spec_.waypoints[0].pose;
      return ref;
    }
    t = std::fmod(t, cycle_duration_);
  } else if (t >= start_s_[static_cast<std::size_t>(n - 1)]) {
    ref.pose = spec_.waypoints[static_cast<std::size_t>(n - 1)].pose;
    return ref;
  }
  // The last waypoint whose dwell began at or before t.
  const auto first = start_s_.begin();
  const auto found = std::upper_bound(first + 1, first + n, t);
  const auto i = static_cast<std::size_t>(found - first - 1);
  const double local = t - start_s_[i] - spec_.waypoints[i].dwell_s;
  if (local < 0.0) {
    ref.pose = spec_.waypoints[i].pose;
    return ref;
  }
  return moves_[i].sample(local);
}

}  // namespace cellguard::control
