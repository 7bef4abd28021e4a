#pragma once

#include <array>

#include "control/robot_model.hpp"
#include "control/types.hpp"

// Forward kinematics, frame velocities and geometric Jacobians. The caller owns a KinematicsData (the work
// buffer of the model/data split); update_kinematics fills it without allocating.
namespace cellguard::control {

struct KinematicsData {
  JointVector q = JointVector::Zero();
  JointVector qd = JointVector::Zero();
  std::array<Transform, kNumFrames> frame{};           // base -> frame
  std::array<Vector3, kNumFrames> linear_velocity{};   // of each frame's origin, base frame
  std::array<Vector3, kNumFrames> angular_velocity{};  // of each frame, base frame
  std::array<Vector3, kNumJoints> joint_axis{};        // joint axes in the base frame
  std::array<Vector3, kNumJoints> joint_origin{};      // a point on each joint axis (its frame origin)
};

void update_kinematics(const RobotModel& model, const JointVector& q, const JointVector& qd,
                       KinematicsData& data);

// Geometric Jacobian (rows vx vy vz wx wy wz, base frame) of a point rigidly attached to `frame`, given in
// base coordinates. Columns of joints that do not move the frame are zero.
Jacobian point_jacobian(const KinematicsData& data, int frame, const Vector3& point);

// Jacobian of a frame's origin.
inline Jacobian frame_jacobian(const KinematicsData& data, int frame) {
  return point_jacobian(data, frame, data.frame[frame].translation());
}

// Linear velocity of a point rigidly attached to `frame` (base coordinates).
Vector3 point_velocity(const KinematicsData& data, int frame, const Vector3& point);

}  // namespace cellguard::control
