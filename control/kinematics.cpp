#include "control/kinematics.hpp"

namespace cellguard::control {

void update_kinematics(const RobotModel& model, const JointVector& q, const JointVector& qd,
                       KinematicsData& data) {
  data.q = q;
  data.qd = qd;
  data.frame[kBaseFrame] = Transform::Identity();
  data.linear_velocity[kBaseFrame].setZero();
  data.angular_velocity[kBaseFrame].setZero();
  for (int j = 0; j < kNumJoints; ++j) {
    const JointModel& joint = model.joints[j];
    const Transform& parent = data.frame[j];
    const Transform joint_frame = parent * joint.origin;
    const Vector3 axis = joint_frame.linear() * joint.axis;
    Transform child = joint_frame;
    child.linear() = joint_frame.linear() * Eigen::AngleAxisd(q[j], joint.axis).toRotationMatrix();
    data.frame[j + 1] = child;
    data.joint_axis[j] = axis;
    data.joint_origin[j] = child.translation();
    // The joint's origin moves with the parent link; the joint adds its rate about its own axis.
    const Vector3& omega_parent = data.angular_velocity[j];
    data.linear_velocity[j + 1] =
        data.linear_velocity[j] + omega_parent.cross(child.translation() - parent.translation());
    data.angular_velocity[j + 1] = omega_parent + axis * qd[j];
  }
  const Transform& flange = data.frame[kNumJoints];
  data.frame[kToolFrame] = flange * model.flange_to_tool;
  data.frame[kTcpFrame] = data.frame[kToolFrame] * model.tool_to_tcp;
  for (int f : {kToolFrame, kTcpFrame}) {
    data.angular_velocity[f] = data.angular_velocity[kNumJoints];
    data.linear_velocity[f] = point_velocity(data, kNumJoints, data.frame[f].translation());
  }
}

Jacobian point_jacobian(const KinematicsData& data, int frame, const Vector3& point) {
  Jacobian jacobian = Jacobian::Zero();
  const int moving = RobotModel::joints_moving(frame);
  for (int j = 0; j < moving; ++j) {
    const Vector3& z = data.joint_axis[j];
    jacobian.block<3, 1>(0, j) = z.cross(point - data.joint_origin[j]);
    jacobian.block<3, 1>(3, j) = z;
  }
  return jacobian;
}

Vector3 point_velocity(const KinematicsData& data, int frame, const Vector3& point) {
  const int link = frame <= kNumJoints ? frame : kNumJoints;
  return data.linear_velocity[link] +
         data.angular_velocity[link].cross(point - data.frame[link].translation());
}

}  // namespace cellguard::control
