#pragma once

#include <array>
#include <cstdint>

#include <Eigen/Geometry>

#include "control/types.hpp"

// The main task's reference generator (paper Sec. IV-B4 and IV-C): tool poses joined by straight-line
// moves with synchronised, limited position and orientation profiles. A fixed pose, a linear path back and
// forth and a pick-and-place cycle are all waypoint lists. Value types of fixed size; sampling does not
// allocate.
namespace cellguard::control {

using Quaternion = Eigen::Quaterniond;

struct TaskPose {
  Vector3 position = Vector3::Zero();               // m, base frame
  Quaternion orientation = Quaternion::Identity();  // tool (TCP) frame in the base frame
};

struct TaskReference {
  TaskPose pose;
  Vector3 linear_velocity = Vector3::Zero();   // m/s
  Vector3 angular_velocity = Vector3::Zero();  // rad/s, base frame
};

// Speed and acceleration bounds of a move (each is > 0).
struct MotionLimits {
  double linear_speed = 0.25;   // m/s
  double linear_accel = 0.50;   // m/s^2
  double angular_speed = 0.50;  // rad/s
  double angular_accel = 1.00;  // rad/s^2
};

enum class TaskKind : std::uint8_t { kFixedPose, kLinearPath, kWaypoints };

inline constexpr int kMaxWaypoints = 32;

struct Waypoint {
  TaskPose pose;
  double dwell_s = 0.0;  // standing still at this waypoint before the next move
};

struct TaskSpec {
  TaskKind kind = TaskKind::kFixedPose;
  std::array<Waypoint, kMaxWaypoints> waypoints{};
  int count = 0;       // >= 1
  bool cyclic = true;  // after the last waypoint, move back to the first and start again
  MotionLimits limits;
};

// Orientation error as a rotation vector in the base frame: the rotation that takes `actual` to `desired`
// (log of desired * actual^-1), |e| in [0, pi]. Singularity-free, and the angular velocity that reduces it
// is a positive multiple of it.
Vector3 orientation_error(const Quaternion& desired, const Quaternion& actual) noexcept;

// One straight move from a pose to another, at rest at both ends, position and orientation synchronised
// (both finish together) and each within its speed and acceleration limits. Both follow one normalised
// profile: raised-cosine acceleration ramps (continuous acceleration), a cruise when the speed bound is
// reached, and the shortest duration that keeps all four bounds. The orientation turns about one fixed
// axis, the short way round; the velocities are the exact derivatives of the sampled pose.
class PoseMove {
 public:
  PoseMove() = default;
  PoseMove(const TaskPose& from, const TaskPose& to, const MotionLimits& limits) noexcept;

  double duration() const noexcept { return duration_; }
  // Clamped to [0, duration]: before the start the `from` pose, after the end the `to` pose, at rest.
  TaskReference sample(double t) const noexcept;

 private:
  TaskPose from_;
  TaskPose to_;                          // returned exactly at and after the end
  Vector3 direction_ = Vector3::Zero();  // unit, or zero for no translation
  double distance_ = 0.0;
  Vector3 axis_ = Vector3::UnitZ();  // rotation axis in the base frame
  double angle_ = 0.0;
  double duration_ = 0.0;
  double accel_time_ = 0.0;  // of the shared normalised profile
};

class TaskTrajectory {
 public:
  TaskTrajectory() = default;
  // Throws std::invalid_argument for count out of [1, kMaxWaypoints] (a fixed pose has exactly 1, a linear
  // path exactly 2), orientations not unit to 1e-6 (they are normalised), non-finite values, negative
  // dwells or limits that are not > 0.
  explicit TaskTrajectory(const TaskSpec& spec);

  const TaskSpec& spec() const noexcept { return spec_; }
  // Length of one pass (cyclic: back to the first waypoint included). 0 for a single pose.
  double cycle_duration() const noexcept { return cycle_duration_; }
  // The reference at the task's own time; cyclic tasks wrap, others stay at the last waypoint.
  TaskReference sample(double task_time_s) const noexcept;

 private:
  TaskSpec spec_;
  std::array<PoseMove, kMaxWaypoints> moves_{};  // move i leaves waypoint i (after its dwell)
  std::array<double, kMaxWaypoints> start_s_{};  // when waypoint i's dwell begins
  double cycle_duration_ = 0.0;
};

}  // namespace cellguard::control
