#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

// Fixed-size numeric types shared by the control layer. Everything is SI: m, s, rad.
namespace cellguard::control {

inline constexpr int kNumJoints = 6;

using JointVector = Eigen::Matrix<double, kNumJoints, 1>;
using Jacobian = Eigen::Matrix<double, 6, kNumJoints>;  // rows: vx vy vz wx wy wz (base frame)
using Vector3 = Eigen::Vector3d;
using Matrix3 = Eigen::Matrix3d;
using Transform = Eigen::Isometry3d;

}  // namespace cellguard::control
