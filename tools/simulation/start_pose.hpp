#pragma once

// Where a simulated run starts: the joint configuration that puts the TCP on the task's first pose, found
// by damped least-squares inverse kinematics from a seed configuration (set-up time, not real-time).
#include "control/safety_controller.hpp"

namespace cellguard::sim {

struct StartPoseResult {
  control::JointVector q = control::JointVector::Zero();
  double position_error_m = 0.0;
  double orientation_error_rad = 0.0;
  bool converged = false;
};

StartPoseResult solve_start_pose(const control::ControllerConfig& config, const control::JointVector& seed);

// The same for any TCP pose: from `seed`, in steps of at most 0.2 rad, so that a seed near the answer (the
// previous pose of a path) keeps the solution on its branch.
StartPoseResult solve_tcp_pose(const control::RobotModel& robot, const control::TaskPose& target,
                               const control::JointVector& seed);

// The seed used by default: elbow up, wrist bent away from the q5 = 0 singularity.
control::JointVector default_seed();

}  // namespace cellguard::sim
