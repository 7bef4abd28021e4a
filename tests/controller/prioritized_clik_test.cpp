#include "control/prioritized_clik.hpp"

#include <gtest/gtest.h>

#include <random>

#include "tests/controller/controller_fixture.hpp"

namespace cellguard::control {
namespace {

using testing::cell_config;
using testing::working_pose;

Jacobian tcp_jacobian(const JointVector& q) {
  KinematicsData data;
  update_kinematics(cell_config().cell.robot, q, JointVector::Zero(), data);
  return frame_jacobian(data, kTcpFrame);
}

struct Case {
  ClikInput input;
  ClikParams params;
};

Case random_case(std::mt19937& rng, double m, double f) {
  std::normal_distribution<double> n(0.0, 1.0);
  Case c;
  c.input.jacobian = tcp_jacobian(working_pose());
  for (int r = 0; r < 6; ++r) {
    c.input.error[r] = 0.002 * n(rng);  // small errors: the correction bounds are not reached
    c.input.velocity[r] = 0.1 * n(rng);
  }
  for (int j = 0; j < kNumJoints; ++j) c.input.evasion[j] = 0.5 * n(rng);
  c.input.m = m;
  c.input.f = f;
  return c;
}

TEST(PrioritizedClik, LowDangerTracksBothTasksAndHasNoRoomForEvasion) {
  std::mt19937 rng(1);
  for (int trial = 0; trial < 20; ++trial) {
    Case c = random_case(rng, 1.0, 1.0);
    PrioritizedClik clik;
    ClikOutput out;
    clik.compute(c.params, c.input, out);
    const TaskVector achieved = c.input.jacobian * out.qd;
    TaskVector expected = c.input.velocity;
    expected.head<3>() += c.params.k_high * c.input.error.head<3>();
    expected.tail<3>() += c.params.k_low * c.input.error.tail<3>();
    EXPECT_LT((achieved - expected).norm(), 1e-9 * (1.0 + expected.norm()));
    // The evasion does not enter: the same result without it.
    Case without = c;
    without.input.evasion.setZero();
    ClikOutput out_without;
    clik.compute(without.params, without.input, out_without);
    EXPECT_LT((out.qd - out_without.qd).norm(), 1e-9);
  }
}

TEST(PrioritizedClik, ThePaperFormKeepsTheHighTaskAndReducesTheLowError) {
  std::mt19937 rng(6);
  for (int trial = 0; trial < 20; ++trial) {
    Case c = random_case(rng, 1.0, 1.0);
    c.params.low_form = LowPriorityForm::kPaper;
    c.input.velocity.setZero();
    c.input.evasion.setZero();
    PrioritizedClik clik;
    ClikOutput out;
    clik.compute(c.params, c.input, out);
    const TaskVector achieved = c.input.jacobian * out.qd;
    EXPECT_LT((achieved.head<3>() - c.params.k_high * c.input.error.head<3>()).norm(), 1e-9);
    // With the position error removed, the orientation error decreases (J_L N_H J_L^+ is positive definite).
    c.input.error.head<3>().setZero();
    clik.compute(c.params, c.input, out);
    const Vector3 angular = (c.input.jacobian * out.qd).tail<3>();
    EXPECT_GT(angular.dot(c.input.error.tail<3>()), 0.0);
  }
}

TEST(PrioritizedClik, MediumDangerKeepsTheHighPriorityTaskWhileEvading) {
  std::mt19937 rng(2);
  for (int trial = 0; trial < 20; ++trial) {
    Case c = random_case(rng, 1.0, 0.0);
    PrioritizedClik clik;
    ClikOutput out;
    clik.compute(c.params, c.input, out);
    const TaskVector achieved = c.input.jacobian * out.qd;
    const Vector3 expected = c.input.velocity.head<3>() + c.params.k_high * c.input.error.head<3>();
    EXPECT_LT((achieved.head<3>() - expected).norm(), 1e-9);
    // The evasion moves the robot in the position task's null space.
    EXPECT_GT((clik.high().projector * c.input.evasion).norm(), 1e-3);
    EXPECT_LT((out.qd - out.qd_task - clik.high().projector * c.input.evasion).norm(), 1e-12);
  }
}

TEST(PrioritizedClik, HighDangerIsTheSoleEvasion) {
  std::mt19937 rng(3);
  const Case c = random_case(rng, 0.0, 0.0);
  PrioritizedClik clik;
  ClikOutput out;
  clik.compute(c.params, c.input, out);
  EXPECT_LT((out.qd - c.input.evasion).norm(), 1e-15);
}

TEST(PrioritizedClik, IntermediateFactorsBlendContinuously) {
  std::mt19937 rng(4);
  const Case base = random_case(rng, 1.0, 1.0);
  PrioritizedClik clik;
  ClikOutput previous;
  Case c = base;
  clik.compute(c.params, c.input, previous);
  for (double s = 0.99; s >= 0.0; s -= 0.01) {
    c.input.f = s;
    c.input.m = std::min(1.0, 2.0 * s);
    ClikOutput out;
    clik.compute(c.params, c.input, out);
    EXPECT_LT((out.qd - previous.qd).norm(), 0.2) << s;
    previous = out;
  }
}

TEST(PrioritizedClik, AnyRowSubsetFormsATask) {
  std::mt19937 rng(5);
  Case c = random_case(rng, 1.0, 0.0);
  c.params.high_rows = {true, false, true, false, false, true};  // x, z, yaw
  c.params.low_rows = {false, true, false, false, true, false};
  PrioritizedClik clik;
  ClikOutput out;
  clik.compute(c.params, c.input, out);
  const TaskVector achieved = c.input.jacobian * out.qd;
  for (int r : {0, 2, 5}) {
    EXPECT_NEAR(achieved[r], c.input.velocity[r] + c.params.k_high * c.input.error[r], 1e-9) << "row " << r;
  }
}

TEST(PrioritizedClik, LargeErrorsAreCorrectedAtBoundedRates) {
  Case c;
  c.input.jacobian = tcp_jacobian(working_pose());
  c.input.error << 0.0, 0.0, 0.0, 0.0, 1.2, 0.0;  // the orientation after a long release
  c.params.max_angular_correction = 0.5;
  PrioritizedClik clik;
  ClikOutput out;
  clik.compute(c.params, c.input, out);
  const TaskVector achieved = c.input.jacobian * out.qd;
  EXPECT_NEAR(achieved.tail<3>().norm(), 0.5, 1e-9);  // not k_low * 1.2 = 12 rad/s
  EXPECT_LT(achieved.head<3>().norm(), 1e-9);
  const TaskVector bounded = bounded_correction(TaskVector::Constant(1.0),
                                                RowMask{true, true, true, true, true, true}, 10.0, 0.25, 0.5);
  EXPECT_NEAR(bounded.head<3>().norm(), 0.25, 1e-12);
  EXPECT_NEAR(bounded.tail<3>().norm(), 0.5, 1e-12);
}

}  // namespace
}  // namespace cellguard::control
