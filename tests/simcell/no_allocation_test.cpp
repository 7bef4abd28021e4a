// SimulatedCell::step must not allocate after construction (counted by tests/support/allocation_counter).

#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "drivers/simcell/scenario_yaml.hpp"
#include "drivers/simcell/simulated_cell.hpp"
#include "tests/simcell/cell_fixture.hpp"
#include "tests/support/allocation_counter.hpp"

namespace cellguard::simcell {
namespace {

using CountAllocations = cellguard::testing::AllocationCounter;

TEST(SimcellNoAllocation, CounterSeesAnAllocation) {
  // Proves the replacement is in effect, so the zero below means something.
  long seen = 0;
  {
    CountAllocations guard;
    std::vector<int> v(100);
    v[50] = 1;
    volatile int sink = v[50];
    (void)sink;
    seen = guard.count();
  }
  EXPECT_GE(seen, 1);
}

TEST(SimcellNoAllocation, SteppingTheCellDoesNotAllocate) {
  const control::CellModel& model = testing::cell_config().cell;
  Scenario scenario = load_scenario(testing::scenario_path("pick-and-place.yaml"));
  add_fixtures(scenario, model.obstacles);
  PersonSpec with_board = testing::standing_person("board", {0.0, 1.0});
  with_board.board = BoardSpec{};
  scenario.people.push_back(with_board);
  for (const FaultKind kind : {FaultKind::kOpenWire, FaultKind::kStuck, FaultKind::kNoiseBurst}) {
    FaultSpec fault;
    fault.spot_id = 3 + static_cast<int>(kind);
    fault.window.kind = kind;
    fault.window.start_s = 5.0;
    fault.window.end_s = 8.0;
    scenario.faults.push_back(fault);
  }
  SensorParams params;
  params.spike_probability = 0.01;
  auto cell = std::make_unique<SimulatedCell>(scenario, model.spots, model.robot, 7, params);
  std::vector<control::KinematicsData> poses(4);
  for (std::size_t i = 0; i < poses.size(); ++i) {
    control::JointVector q = control::JointVector::Zero();
    q[0] = 0.5 * static_cast<double>(i) - 0.7;
    q[1] = 0.2 * static_cast<double>(i);
    poses[i] = testing::kinematics_at(q);
  }
  double sink = 0.0;
  long seen = 0;
  {
    CountAllocations guard;
    for (int k = 0; k < 10000; ++k) {  // 40 s: both workers walk in, reach and leave
      const CellSample& s = cell->step(0.004 * k, poses[static_cast<std::size_t>(k / 500) % poses.size()]);
      sink += s.counts[0] + cell->true_min_separation();
    }
    seen = guard.count();
  }
  EXPECT_EQ(seen, 0);
  EXPECT_GT(sink, 0.0);
}

}  // namespace
}  // namespace cellguard::simcell
