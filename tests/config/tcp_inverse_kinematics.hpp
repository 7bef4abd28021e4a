#pragma once

#include <Eigen/Cholesky>

#include "control/kinematics.hpp"
#include "control/task_trajectory.hpp"

// Numerical inverse kinematics of the TCP (damped least squares from a seed), for checking that task poses
// are reachable. Test code: it iterates and is not meant for a control cycle.
namespace cellguard::config::testing {

struct IkSolution {
  bool converged = false;
  control::JointVector q = control::JointVector::Zero();
};

inline IkSolution solve_tcp_ik(const control::RobotModel& model, const control::TaskPose& target,
                               control::JointVector q) {
  using Matrix6 = Eigen::Matrix<double, 6, 6>;
  control::KinematicsData data;
  for (int iteration = 0; iteration < 500; ++iteration) {
    control::update_kinematics(model, q, control::JointVector::Zero(), data);
    const control::Transform& tcp = data.frame[control::kTcpFrame];
    Eigen::Matrix<double, 6, 1> error;
    error.head<3>() = target.position - tcp.translation();
    error.tail<3>() = control::orientation_error(target.orientation, control::Quaternion(tcp.linear()));
    if (error.norm() < 1e-10) return {true, q};
    const control::Jacobian j = control::frame_jacobian(data, control::kTcpFrame);
    const Matrix6 damped = j * j.transpose() + 1e-6 * Matrix6::Identity();
    control::JointVector step = j.transpose() * damped.ldlt().solve(error);
    if (step.norm() > 0.2) step *= 0.2 / step.norm();  // stay on the branch of the seed
    q += step;
  }
  return {false, q};
}

}  // namespace cellguard::config::testing
