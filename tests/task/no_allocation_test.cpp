// Sampling the task reference runs every control cycle: it must not touch the heap.
#include <gtest/gtest.h>

#include <vector>

#include "control/task_trajectory.hpp"
#include "tests/support/allocation_counter.hpp"

namespace cellguard::control {
namespace {

using cellguard::testing::AllocationCounter;

TEST(TaskNoAllocation, CounterSeesAllocations) {
  const AllocationCounter counter;
  std::vector<int>* volatile p = new std::vector<int>(10);
  delete p;
  EXPECT_GE(counter.count(), 1);
}

TEST(TaskNoAllocation, SamplingAndOrientationError) {
  TaskSpec spec;
  spec.kind = TaskKind::kWaypoints;
  spec.count = 4;
  spec.waypoints[0] = {{Vector3(0.5, -0.4, 0.4), Quaternion(0.0, 1.0, 0.0, 0.0)}, 0.5};
  spec.waypoints[1] = {{Vector3(0.5, -0.4, 0.3), Quaternion(0.0, 1.0, 0.0, 0.0)}, 0.2};
  spec.waypoints[2] = {{Vector3(0.5, 0.4, 0.45), Quaternion(0.0, 0.0, 1.0, 0.0)}, 0.5};
  spec.waypoints[3] = {{Vector3(0.5, 0.4, 0.35), Quaternion(0.0, 0.0, 1.0, 0.0)}, 0.2};
  const TaskTrajectory trajectory(spec);
  const PoseMove move(spec.waypoints[0].pose, spec.waypoints[2].pose, spec.limits);

  const AllocationCounter counter;
  double sink = 0.0;
  for (int k = 0; k < 20000; ++k) {
    const double t = k * 0.004;
    const TaskReference ref = trajectory.sample(t);
    const TaskReference step = move.sample(t);
    sink += ref.pose.position.x() + step.linear_velocity.y() +
            orientation_error(ref.pose.orientation, step.pose.orientation).norm();
  }
  EXPECT_EQ(counter.count(), 0);
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
}  // namespace cellguard::control
