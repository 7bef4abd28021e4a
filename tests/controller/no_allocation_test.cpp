// step() must not touch the heap in any phase or override (counted by tests/support/allocation_counter), and
// the fixed-size SVD of the damped pseudo-inverse must not allocate (Eigen's EIGEN_RUNTIME_NO_MALLOC check,
// active in this binary, which compiles the controller's Eigen code with it).
// EIGEN_RUNTIME_NO_MALLOC is defined for the whole target (tests/controller/CMakeLists.txt).
#include <gtest/gtest.h>

#include <Eigen/SVD>

#include "control/damped_pseudoinverse.hpp"
#include "control/prioritized_clik.hpp"
#include "tests/controller/controller_fixture.hpp"
#include "tests/support/allocation_counter.hpp"

namespace cellguard::control {
namespace {

using cellguard::testing::AllocationCounter;
using testing::Loop;

TEST(ControllerNoAllocation, CounterSeesAllocations) {
  const AllocationCounter counter;
  std::vector<int>* volatile p = new std::vector<int>(100);
  delete p;
  EXPECT_GE(counter.count(), 2);
}

// The check is live in this binary: a dynamic-size matrix trips it.
TEST(ControllerNoAllocationDeathTest, EigenCheckIsActive) {
  EXPECT_DEATH(
      {
        Eigen::internal::set_is_malloc_allowed(false);
        Eigen::MatrixXd m(8, 8);
        m.setZero();
      },
      "");
}

TEST(ControllerNoAllocation, FixedSizeSvdAndPseudoInverse) {
  KinematicsData data;
  update_kinematics(testing::cell_config().cell.robot, testing::working_pose(), JointVector::Zero(), data);
  const Jacobian j = frame_jacobian(data, kTcpFrame);
  PrioritizedClik clik;
  ClikInput input;
  input.jacobian = j;
  input.error.setConstant(0.01);
  input.evasion.setConstant(0.1);
  ClikOutput out;
  const AllocationCounter counter;
  Eigen::internal::set_is_malloc_allowed(false);
  const Eigen::JacobiSVD<Jacobian> svd(j, Eigen::ComputeFullU | Eigen::ComputeFullV);
  DampedInverse inverse;
  damped_pseudo_inverse(j, 6, DampingParams{}, inverse);
  for (double f : {1.0, 0.5, 0.0}) {
    input.f = f;
    input.m = f;
    clik.compute(ClikParams{}, input, out);
  }
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_EQ(counter.count(), 0);
  EXPECT_GT(svd.singularValues()[0], 0.0);
  EXPECT_TRUE(out.qd.allFinite());
}

TEST(ControllerNoAllocation, StepInEveryPhaseAndOverride) {
  ControllerParams params = testing::test_params();
  params.stop_clear_s = 0.05;
  params.presence.enabled = true;  // engages whenever a person is counted, and scales the rate
  const TaskPose a = testing::tcp_pose_at(testing::working_pose());
  TaskPose b = a;
  b.position += Vector3(0.1, 0.1, -0.05);
  Loop loop(testing::make_config(testing::linear_task(a, b), params), testing::working_pose());
  loop.step();  // first cycle (reset) outside the counted region

  const AllocationCounter counter;
  int levels = 0;
  int phases = 0;
  int presence_limited = 0;
  for (int k = 0; k < 3000; ++k) {
    CycleInput in = loop.input();
    const int n = in.spot_count;
    for (int i = 0; i < n; ++i) {
      if ((k / 200) % 3 == 1) testing::see(in, i, 0.25 + 0.02 * ((i + k) % 30));
      if ((k / 200) % 3 == 2 && i % 4 == 0) testing::see(in, i, 0.5);
    }
    if (k % 700 == 650) in.spots[k % n].kind = ReadingKind::kFault;
    if (k % 900 == 800) in.spots[3].kind = ReadingKind::kMinimumRange;
    if (k % 1100 == 1000) in.sensor_age_s = 1.0;
    if (k % 1300 == 1200) in.robot_state_age_s = 1.0;
    if (k == 2500) in.q[0] = std::numeric_limits<double>::quiet_NaN();
    const CycleOutput& out = loop.step(in);
    if (out.limit_reasons & kLimitPresence) ++presence_limited;
    levels |= 1 << static_cast<int>(out.level);
    phases |= 1 << static_cast<int>(out.phase);
  }
  EXPECT_EQ(counter.count(), 0);
  EXPECT_GT(presence_limited, 0);          // the presence limit's path ran inside the counted region
  EXPECT_EQ(levels, 0b11111);              // low, medium, high, stop and the start-up wait
  EXPECT_EQ(phases & 0b111110, 0b111110);  // running, suspended, recovering, stopped, waiting
}

}  // namespace
}  // namespace cellguard::control
