#include "tools/simulation/start_pose.hpp"

#include <algorithm>

#include "control/damped_pseudoinverse.hpp"
#include "control/kinematics.hpp"

namespace cellguard::sim {

control::JointVector default_seed() {
  return (control::JointVector() << 0.0, 0.3, 0.3, 0.0, 1.0, 0.0).finished();
}

StartPoseResult solve_start_pose(const control::ControllerConfig& config, const control::JointVector& seed) {
  return solve_tcp_pose(config.cell.robot, config.task.sample(0.0).pose, seed);
}

StartPoseResult solve_tcp_pose(const control::RobotModel& robot, const control::TaskPose& target,
                               const control::JointVector& seed) {
  constexpr int kIterations = 300;
  constexpr double kMaxStep = 0.2;  // rad per iteration, keeps the iteration on one branch
  const auto& joints = robot.joints;
  control::KinematicsData data;
  control::DampedInverse inverse;
  StartPoseResult result;
  result.q = seed;
  for (int i = 0; i < kIterations; ++i) {
    control::update_kinematics(robot, result.q, control::JointVector::Zero(), data);
    const control::Transform& tcp = data.frame[control::kTcpFrame];
    control::TaskVector error;
    error.head<3>() = target.position - tcp.translation();
    error.tail<3>() = control::orientation_error(target.orientation, control::Quaternion(tcp.linear()));
    result.position_error_m = error.head<3>().norm();
    result.orientation_error_rad = error.tail<3>().norm();
    if (result.position_error_m < 1e-9 && result.orientation_error_rad < 1e-9) {
      result.converged = true;
      break;
    }
    const control::Jacobian jacobian = control::frame_jacobian(data, control::kTcpFrame);
    control::damped_pseudo_inverse(jacobian, 6, {0.01, 0.05}, inverse);
    control::JointVector step = inverse.inverse * error;
    const double largest = step.cwiseAbs().maxCoeff();
    if (largest > kMaxStep) step *= kMaxStep / largest;
    result.q += step;
    for (int j = 0; j < control::kNumJoints; ++j) {
      const auto& joint = joints[static_cast<std::size_t>(j)];
      result.q[j] = std::clamp(result.q[j], joint.lower, joint.upper);
    }
  }
  result.converged =
      result.converged || (result.position_error_m < 1e-6 && result.orientation_error_rad < 1e-6);
  return result;
}

}  // namespace cellguard::sim
