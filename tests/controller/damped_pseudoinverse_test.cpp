#include "control/damped_pseudoinverse.hpp"

#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <random>

#include "tests/controller/controller_fixture.hpp"

namespace cellguard::control {
namespace {

using testing::cell_config;
using testing::working_pose;

constexpr RowMask kAll{true, true, true, true, true, true};
constexpr RowMask kPosition{true, true, true, false, false, false};
constexpr RowMask kOrientation{false, false, false, true, true, true};

Jacobian tcp_jacobian(const JointVector& q) {
  KinematicsData data;
  update_kinematics(cell_config().cell.robot, q, JointVector::Zero(), data);
  return frame_jacobian(data, kTcpFrame);
}

DampedInverse inverse_of(const Jacobian& j, const RowMask& rows, const DampingParams& damping = {}) {
  DampedInverse out;
  damped_pseudo_inverse(select_rows(j, rows), count_rows(rows), damping, out);
  return out;
}

// The elbow fully stretched: the q3 where the smallest singular value of the full TCP Jacobian vanishes.
JointVector stretched_arm() {
  JointVector q = working_pose();
  double best = 1e9;
  double best_q3 = 0.0;
  for (double q3 = -3.5; q3 < 0.8; q3 += 1e-4) {
    q[2] = q3;
    const double s = Eigen::JacobiSVD<Jacobian>(tcp_jacobian(q)).singularValues()[5];
    if (s < best) {
      best = s;
      best_q3 = q3;
    }
  }
  q[2] = best_q3;
  return q;
}

TEST(DampedPseudoInverse, IsTheExactInverseAwayFromSingularities) {
  const Jacobian j = tcp_jacobian(working_pose());
  const DampedInverse inv = inverse_of(j, kAll);
  EXPECT_EQ(inv.lambda, 0.0);
  EXPECT_GT(inv.smallest_singular, 0.05);
  EXPECT_LT((j * inv.inverse - Jacobian::Identity()).norm(), 1e-10);
  EXPECT_LT(inv.projector.norm(), 1e-10);  // six rows of a six-joint arm: no null space
}

TEST(DampedPseudoInverse, SubsetRowsGiveAProjectorOntoTheirNullSpace) {
  const Jacobian j = tcp_jacobian(working_pose());
  for (const RowMask& rows : {kPosition, kOrientation, RowMask{true, false, true, false, false, true}}) {
    const DampedInverse inv = inverse_of(j, rows);
    const Jacobian selected = select_rows(j, rows);
    EXPECT_LT((selected * inv.projector).norm(), 1e-10);
    // Idempotent and symmetric: an orthogonal projector of rank 6 - rows.
    EXPECT_LT((inv.projector * inv.projector - inv.projector).norm(), 1e-10);
    EXPECT_LT((inv.projector - inv.projector.transpose()).norm(), 1e-12);
    EXPECT_NEAR(inv.projector.trace(), 6 - count_rows(rows), 1e-10);
    // The unused rows' columns of the inverse are zero, the used ones invert the task.
    for (int r = 0; r < 6; ++r) {
      if (!rows[r]) {
        EXPECT_EQ(inv.inverse.col(r).norm(), 0.0);
      }
    }
    const Jacobian task_identity = selected * inv.inverse;
    for (int r = 0; r < 6; ++r) {
      if (rows[r]) {
        EXPECT_NEAR(task_identity(r, r), 1.0, 1e-10);
      }
    }
  }
}

TEST(DampedPseudoInverse, NoRowsIsNoTask) {
  const DampedInverse inv = inverse_of(tcp_jacobian(working_pose()), RowMask{});
  EXPECT_EQ(inv.inverse, TaskInverse::Zero());
  EXPECT_EQ(inv.projector, JointMatrix::Identity());
}

// Largest gain of the damped inverse for lambda_max = threshold: s / lambda_max^2 <= 1 / threshold.
double gain_bound(const DampingParams& damping) { return 1.0 / damping.threshold; }

TEST(DampedPseudoInverse, WristSingularityGivesBoundedRates) {
  const DampingParams damping;
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  for (double q5 = -0.1; q5 <= 0.1; q5 += 0.005) {
    JointVector q = working_pose();
    q[4] = q5;
    const DampedInverse inv = inverse_of(tcp_jacobian(q), kAll, damping);
    for (int trial = 0; trial < 20; ++trial) {
      TaskVector e;
      for (int r = 0; r < 6; ++r) e[r] = n(rng);
      EXPECT_LE((inv.inverse * e).norm(), gain_bound(damping) * e.norm() * (1.0 + 1e-9)) << "q5 " << q5;
    }
  }
  JointVector q = working_pose();
  q[4] = 0.0;
  const DampedInverse at_singularity = inverse_of(tcp_jacobian(q), kAll, damping);
  EXPECT_LT(at_singularity.smallest_singular, 1e-9);
  EXPECT_NEAR(at_singularity.lambda, damping.lambda_max, 1e-6);
  EXPECT_TRUE(at_singularity.inverse.allFinite());
  // The position alone stays well conditioned at a wrist singularity.
  EXPECT_EQ(inverse_of(tcp_jacobian(q), kPosition, damping).lambda, 0.0);
}

TEST(DampedPseudoInverse, StretchedArmGivesBoundedRates) {
  const DampingParams damping;
  const JointVector q = stretched_arm();
  const Jacobian j = tcp_jacobian(q);
  const DampedInverse inv = inverse_of(j, kAll, damping);
  EXPECT_LT(inv.smallest_singular, 1e-3);
  EXPECT_GT(inv.lambda, 0.5 * damping.lambda_max);
  const Eigen::JacobiSVD<Jacobian> svd(j, Eigen::ComputeFullU | Eigen::ComputeFullV);
  // A task velocity along the lost direction: the exact inverse would ask for more than 1/s_min.
  const TaskVector lost = svd.matrixU().col(5);
  EXPECT_LE((inv.inverse * lost).norm(), gain_bound(damping) * 1.000001);
  for (const RowMask& rows : {kAll, kPosition}) {
    const DampedInverse sub = inverse_of(j, rows, damping);
    for (int r = 0; r < 6; ++r) {
      TaskVector e = TaskVector::Zero();
      e[r] = 1.0;
      EXPECT_LE((sub.inverse * e).norm(), gain_bound(damping) * 1.000001);
    }
  }
}

TEST(DampedPseudoInverse, DampingGrowsContinuouslyBelowTheThreshold) {
  const DampingParams damping{0.05, 0.05};
  // Diagonal Jacobian with a chosen smallest singular value.
  double previous_lambda = 0.0;
  for (int step = 60; step >= 0; --step) {
    const double s = 0.001 * step;
    Jacobian j = Jacobian::Identity();
    j(5, 5) = s;
    const DampedInverse inv = inverse_of(j, kAll, damping);
    EXPECT_GE(inv.lambda, previous_lambda - 1e-15);
    EXPECT_LE(inv.lambda - previous_lambda, 0.02);
    if (s >= damping.threshold) {
      EXPECT_EQ(inv.lambda, 0.0);
    }
    previous_lambda = inv.lambda;
  }
  EXPECT_NEAR(previous_lambda, damping.lambda_max, 1e-6);
}

}  // namespace
}  // namespace cellguard::control
