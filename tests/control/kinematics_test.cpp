#include "control/kinematics.hpp"

#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "test_model.hpp"

namespace cellguard::control {
namespace {

using testing::irb140;
constexpr double kDeg = std::numbers::pi / 180.0;

JointVector random_q(std::mt19937_64& rng, const RobotModel& model) {
  JointVector q;
  for (int j = 0; j < kNumJoints; ++j) {
    std::uniform_real_distribution<double> d(model.joints[j].lower, model.joints[j].upper);
    q[j] = d(rng);
  }
  return q;
}

JointVector random_qd(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> d(-2.0, 2.0);
  JointVector qd;
  for (int j = 0; j < kNumJoints; ++j) qd[j] = d(rng);
  return qd;
}

TEST(Kinematics, ZeroPoseMatchesTheJointTable) {
  KinematicsData data;
  update_kinematics(irb140(), JointVector::Zero(), JointVector::Zero(), data);
  EXPECT_TRUE(data.frame[1].translation().isApprox(Vector3(0, 0, 0.104), 1e-12));
  EXPECT_TRUE(data.frame[2].translation().isApprox(Vector3(0.070, 0, 0.352), 1e-12));
  EXPECT_TRUE(data.frame[3].translation().isApprox(Vector3(0.070, 0, 0.712), 1e-12));
  EXPECT_TRUE(data.frame[5].translation().isApprox(Vector3(0.450, 0, 0.712), 1e-12));  // wrist centre
  EXPECT_TRUE(data.frame[6].translation().isApprox(Vector3(0.515, 0, 0.712), 1e-12));  // flange
  // tool0 is the flange rotated +90 deg about y: its z axis points along the flange's x (forward).
  EXPECT_TRUE(data.frame[kToolFrame].linear().col(2).isApprox(Vector3::UnitX(), 1e-12));
  EXPECT_TRUE(data.frame[kTcpFrame].translation().isApprox(Vector3(0.615, 0, 0.712), 1e-12));
}

TEST(Kinematics, ReachCheckAndSignConventions) {
  KinematicsData data;
  JointVector q = JointVector::Zero();
  q[1] = 90 * kDeg;
  q[2] = -90 * kDeg;
  update_kinematics(irb140(), q, JointVector::Zero(), data);
  EXPECT_TRUE(data.frame[5].translation().isApprox(Vector3(0.810, 0, 0.352), 1e-12));

  // +q2 tilts the upper arm forward, +q3 lowers the forearm.
  q.setZero();
  q[1] = 0.3;
  update_kinematics(irb140(), q, JointVector::Zero(), data);
  EXPECT_GT(data.frame[3].translation().x(), 0.070 + 0.1);
  q.setZero();
  q[2] = 0.3;
  update_kinematics(irb140(), q, JointVector::Zero(), data);
  EXPECT_LT(data.frame[5].translation().z(), 0.712 - 0.1);
}

TEST(Kinematics, JacobiansMatchFiniteDifferencesOfTheFrames) {
  std::mt19937_64 rng(7);
  const RobotModel& model = irb140();
  KinematicsData data;
  KinematicsData moved;
  constexpr double h = 1e-6;
  for (int trial = 0; trial < 50; ++trial) {
    const JointVector q = random_q(rng, model);
    update_kinematics(model, q, JointVector::Zero(), data);
    for (int f = 0; f < kNumFrames; ++f) {
      // A point attached to the frame, away from its origin, exercises the lever arm.
      const Vector3 local(0.05, -0.03, 0.02);
      const Vector3 point = data.frame[f] * local;
      const Jacobian jacobian = point_jacobian(data, f, point);
      for (int j = 0; j < kNumJoints; ++j) {
        JointVector qp = q;
        JointVector qm = q;
        qp[j] += h;
        qm[j] -= h;
        update_kinematics(model, qp, JointVector::Zero(), moved);
        const Vector3 pp = moved.frame[f] * local;
        const Matrix3 rp = moved.frame[f].linear();
        update_kinematics(model, qm, JointVector::Zero(), moved);
        const Vector3 pm = moved.frame[f] * local;
        const Matrix3 rm = moved.frame[f].linear();
        const Vector3 linear = (pp - pm) / (2 * h);
        // omega^ = dR/dq R^T
        const Matrix3 skew = (rp - rm) / (2 * h) * data.frame[f].linear().transpose();
        const Vector3 angular(skew(2, 1), skew(0, 2), skew(1, 0));
        EXPECT_LT((jacobian.block<3, 1>(0, j) - linear).norm(), 1e-8) << "frame " << f << " joint " << j;
        EXPECT_LT((jacobian.block<3, 1>(3, j) - angular).norm(), 1e-8) << "frame " << f << " joint " << j;
      }
    }
  }
}

TEST(Kinematics, FrameVelocitiesEqualJacobianTimesJointSpeeds) {
  std::mt19937_64 rng(11);
  const RobotModel& model = irb140();
  KinematicsData data;
  for (int trial = 0; trial < 100; ++trial) {
    const JointVector q = random_q(rng, model);
    const JointVector qd = random_qd(rng);
    update_kinematics(model, q, qd, data);
    for (int f = 0; f < kNumFrames; ++f) {
      const Eigen::Matrix<double, 6, 1> twist = frame_jacobian(data, f) * qd;
      EXPECT_LT((twist.head<3>() - data.linear_velocity[f]).norm(), 1e-12);
      EXPECT_LT((twist.tail<3>() - data.angular_velocity[f]).norm(), 1e-12);
    }
    const Vector3 point = data.frame[4] * Vector3(-0.1, 0.05, 0.0);
    EXPECT_LT((point_jacobian(data, 4, point).topRows<3>() * qd - point_velocity(data, 4, point)).norm(),
              1e-12);
  }
}

TEST(Kinematics, BaseFrameDoesNotMoveAndLimitsAreLoaded) {
  const RobotModel& model = irb140();
  EXPECT_NEAR(model.joints[0].max_velocity, 200 * kDeg, 1e-12);
  EXPECT_NEAR(model.joints[2].lower, -230 * kDeg, 1e-12);
  EXPECT_NEAR(model.joints[5].max_velocity, 450 * kDeg, 1e-12);
  KinematicsData data;
  std::mt19937_64 rng(3);
  update_kinematics(model, random_q(rng, model), random_qd(rng), data);
  EXPECT_TRUE(frame_jacobian(data, kBaseFrame).isZero());
  EXPECT_TRUE(data.linear_velocity[kBaseFrame].isZero());
  // Joint 1 moves link 1, but its origin lies on the axis: no linear velocity there.
  EXPECT_LT(data.linear_velocity[1].norm(), 1e-15);
}

}  // namespace
}  // namespace cellguard::control
