// The per-cycle math (kinematics, wire model, detection with the danger field at every spot) must not touch
// the heap (counted by tests/support/allocation_counter).
#include <gtest/gtest.h>

#include "control/detection.hpp"
#include "control/kinematics.hpp"
#include "daemon/config/cell_config.hpp"
#include "tests/support/allocation_counter.hpp"

namespace cellguard::control {
namespace {

using cellguard::testing::AllocationCounter;

TEST(NoAllocation, CounterSeesAllocations) {
  const AllocationCounter counter;
  // volatile: the compiler may not elide an allocation whose pointer escapes.
  std::vector<int>* volatile p = new std::vector<int>(100);
  delete p;
  EXPECT_GE(counter.count(), 2);
}

void expect_no_allocation_in_cycles(const CellModel& cell) {
  KinematicsData data;
  WireSegments segments;
  DetectionResult result;
  std::vector<SpotDistance> readings(cell.spots.spots.size());
  JointVector q;
  JointVector qd;
  // Warm-up outside the counted region (function-local statics such as the quadrature rule).
  update_kinematics(cell.robot, JointVector::Zero(), JointVector::Zero(), data);
  update_wire_segments(cell.wire, data, segments);
  evaluate_detections(cell, data, segments, readings, result);

  const AllocationCounter counter;
  double sink = 0.0;
  for (int cycle = 0; cycle < 2000; ++cycle) {
    const double t = cycle * 0.004;
    q << std::sin(t), 0.3 + 0.2 * std::sin(2 * t), -0.3 * std::cos(t), 0.5 * std::sin(3 * t), 0.6, t;
    qd << std::cos(t), 0.4 * std::cos(2 * t), 0.3 * std::sin(t), 1.5 * std::cos(3 * t), 0.0, 1.0;
    update_kinematics(cell.robot, q, qd, data);
    update_wire_segments(cell.wire, data, segments);
    for (std::size_t i = 0; i < readings.size(); ++i) {
      const int kind = static_cast<int>((cycle + i) % 5);
      readings[i] = kind == 0   ? SpotDistance{ReadingKind::kNothingInRange, 0.0}
                    : kind == 1 ? SpotDistance{ReadingKind::kMinimumRange, 0.0}
                    : kind == 2 ? SpotDistance{ReadingKind::kFault, 0.0}
                                : SpotDistance{ReadingKind::kValid, 0.2 + 0.001 * (cycle % 500)};
    }
    evaluate_detections(cell, data, segments, readings, result);
    for (int f = 0; f < kNumFrames; ++f) sink += frame_jacobian(data, f)(0, 0);
    sink += result.cdf_n;
  }
  EXPECT_EQ(counter.count(), 0);
  EXPECT_TRUE(std::isfinite(sink));
}

TEST(NoAllocation, KinematicsWireModelAndDetectionCycle) {
  const config::CellConfig config =
      config::load_cell_config(std::string(CELLGUARD_SOURCE_DIR) + "/config/cellguard.yaml");
  expect_no_allocation_in_cycles(config.cell);
}

// A 64-spot table: the same per-cycle code over twice the spots one board can read differentially.
TEST(NoAllocation, KinematicsWireModelAndDetectionCycleWith64Spots) {
  config::CellConfig config =
      config::load_cell_config(std::string(CELLGUARD_SOURCE_DIR) + "/config/cellguard.yaml");
  config.cell.spots = config::read_spot_table(
      std::string(CELLGUARD_SOURCE_DIR) + "/config/spots/irb140-64-plan.yaml", config.cell.robot);
  ASSERT_EQ(config.cell.spots.spots.size(), 64u);
  expect_no_allocation_in_cycles(config.cell);
}

}  // namespace
}  // namespace cellguard::control
