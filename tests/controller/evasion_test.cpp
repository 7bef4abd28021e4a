#include "control/evasion.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/controller/controller_fixture.hpp"

namespace cellguard::control {
namespace {

using testing::cell_config;
using testing::working_pose;

TEST(Admittance, ExactDiscretisationMatchesTheAnalyticStepResponse) {
  JointVector mass;
  JointVector damping;
  JointVector sigma;
  mass << 2.0, 0.5, 0.05, 1.0, 0.2, 3.0;
  damping << 20.0, 1.0, 1.0, 2.0, 2.0, 0.5;
  sigma << 10.0, -3.0, 0.5, 7.0, -1.0, 2.0;
  const double period = 0.004;
  JointVector qd0 = JointVector::Zero();
  for (int k = 1; k <= 500; ++k) {
    qd0 = admittance_step(qd0, sigma, mass, damping, period);
    for (int j = 0; j < kNumJoints; ++j) {
      const double analytic = sigma[j] / damping[j] * (1.0 - std::exp(-damping[j] / mass[j] * k * period));
      EXPECT_NEAR(qd0[j], analytic, 1e-12 * std::abs(sigma[j] / damping[j]))
          << "joint " << j << " step " << k;
    }
  }
}

TEST(Admittance, DecaysFreelyWithTheFilterTimeConstant) {
  const JointVector mass = JointVector::Constant(0.5);
  const JointVector damping = JointVector::Constant(5.0);
  JointVector qd0 = JointVector::Constant(1.0);
  const double period = 0.004;
  for (int k = 0; k < 25; ++k) qd0 = admittance_step(qd0, JointVector::Zero(), mass, damping, period);
  EXPECT_NEAR(qd0[0], std::exp(-5.0 / 0.5 * 25 * period), 1e-14);
}

TEST(Admittance, ZeroMassIsAPureDamperAndZeroDampingGivesNoRate) {
  JointVector mass = JointVector::Zero();
  JointVector damping = JointVector::Constant(4.0);
  damping[5] = 0.0;
  const JointVector sigma = JointVector::Constant(2.0);
  const JointVector qd0 = admittance_step(JointVector::Constant(9.0), sigma, mass, damping, 0.004);
  for (int j = 0; j < 5; ++j) EXPECT_DOUBLE_EQ(qd0[j], 0.5);
  EXPECT_EQ(qd0[5], 0.0);
}

TEST(VirtualTorques, AreTheJacobianTransposeAtBothSegmentEndpoints) {
  const CellModel& cell = cell_config().cell;
  KinematicsData data;
  WireSegments segments;
  JointVector qd;
  qd << 0.1, -0.2, 0.3, 0.0, 0.5, 0.0;
  update_kinematics(cell.robot, working_pose(), qd, data);
  update_wire_segments(cell.wire, data, segments);

  std::array<Vector3, kNumFrames> links{};
  for (Vector3& v : links) v.setZero();
  links[2] = Vector3(1.0, -2.0, 0.5);
  links[4] = Vector3(-3.0, 0.5, 2.0);
  JointVector expected = JointVector::Zero();
  int found = 0;
  for (int s = 0; s < segments.count; ++s) {
    const int frame = cell.wire.segments[s].from;
    if (frame != 2 && frame != 4) continue;
    ++found;
    for (const Vector3& p : {segments.segment[s].p0, segments.segment[s].p1}) {
      expected += point_jacobian(data, frame, p).topRows<3>().transpose() * links[frame];
    }
  }
  ASSERT_EQ(found, 2);
  const JointVector sigma = virtual_torques(data, cell.wire, segments, links);
  EXPECT_LT((sigma - expected).norm(), 1e-12);
  // Link 2 and link 4 are moved by joints 1-2 and 1-4 only.
  EXPECT_EQ(sigma[4], 0.0);
  EXPECT_EQ(sigma[5], 0.0);
}

TEST(VirtualTorques, MoveTheLinkEndpointsAlongTheVirtualForce) {
  const CellModel& cell = cell_config().cell;
  KinematicsData data;
  WireSegments segments;
  update_kinematics(cell.robot, working_pose(), JointVector::Zero(), data);
  update_wire_segments(cell.wire, data, segments);
  std::array<Vector3, kNumFrames> links{};
  for (Vector3& v : links) v.setZero();
  links[3] = Vector3(0.0, 4.0, 1.0);
  const JointVector sigma = virtual_torques(data, cell.wire, segments, links);
  ASSERT_GT(sigma.norm(), 0.1);

  // A small joint step along sigma does positive virtual work: F . (dp0 + dp1) > 0.
  KinematicsData moved;
  WireSegments moved_segments;
  update_kinematics(cell.robot, working_pose() + 1e-4 * sigma, JointVector::Zero(), moved);
  update_wire_segments(cell.wire, moved, moved_segments);
  double work = 0.0;
  for (int s = 0; s < segments.count; ++s) {
    if (cell.wire.segments[s].from != 3) continue;
    work += links[3].dot(moved_segments.segment[s].p0 - segments.segment[s].p0);
    work += links[3].dot(moved_segments.segment[s].p1 - segments.segment[s].p1);
  }
  EXPECT_NEAR(work, 1e-4 * sigma.squaredNorm(), 1e-4 * sigma.squaredNorm() * 1e-3);
}

TEST(VirtualTorques, ALinkWithoutASegmentUsesItsFrameOriginAndTheNextOne) {
  const CellModel& cell = cell_config().cell;
  for (const WireSegment& s : cell.wire.segments) ASSERT_NE(s.from, 5) << "link_5 is expected to be skipped";
  KinematicsData data;
  WireSegments segments;
  update_kinematics(cell.robot, working_pose(), JointVector::Zero(), data);
  update_wire_segments(cell.wire, data, segments);
  std::array<Vector3, kNumFrames> links{};
  for (Vector3& v : links) v.setZero();
  links[5] = Vector3(0.3, 0.2, -1.0);
  const JointVector expected =
      point_jacobian(data, 5, data.frame[5].translation()).topRows<3>().transpose() * links[5] +
      point_jacobian(data, 5, data.frame[6].translation()).topRows<3>().transpose() * links[5];
  EXPECT_LT((virtual_torques(data, cell.wire, segments, links) - expected).norm(), 1e-12);
}

TEST(VirtualTorques, NoDetectionNoTorque) {
  const CellModel& cell = cell_config().cell;
  KinematicsData data;
  WireSegments segments;
  update_kinematics(cell.robot, working_pose(), JointVector::Zero(), data);
  update_wire_segments(cell.wire, data, segments);
  std::array<Vector3, kNumFrames> links{};
  for (Vector3& v : links) v.setZero();
  EXPECT_EQ(virtual_torques(data, cell.wire, segments, links), JointVector::Zero());
}

}  // namespace
}  // namespace cellguard::control
