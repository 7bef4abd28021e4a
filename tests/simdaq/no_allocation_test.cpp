// read_scan must not allocate after start() (counted by tests/support/allocation_counter).

#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "drivers/simdaq/simulated_scan_source.hpp"
#include "tests/simdaq/simdaq_fixture.hpp"
#include "tests/support/allocation_counter.hpp"

namespace cellguard::simdaq {
namespace {

using CountAllocations = cellguard::testing::AllocationCounter;

TEST(SimdaqNoAllocation, CounterSeesAnAllocation) {
  // Proves the replacement is in effect, so the zero below means something.
  long seen = 0;
  {
    CountAllocations guard;
    auto v = std::make_unique<std::vector<int>>(100);
    (*v)[50] = 1;
    volatile int sink = (*v)[50];
    (void)sink;
    seen = guard.count();
  }
  EXPECT_GE(seen, 1);
}

TEST(SimdaqNoAllocation, ReadingScansDoesNotAllocate) {
  const control::CellModel& model = testing::configured_cell();
  simcell::Scenario scenario = simcell::load_scenario(simcell::testing::scenario_path("pick-and-place.yaml"));
  simcell::add_fixtures(scenario, model.obstacles);
  simcell::FaultSpec fault;
  fault.spot_id = 4;
  fault.window = {simcell::FaultKind::kNoiseBurst, 10.0, 20.0};
  scenario.faults.push_back(fault);
  SettableJointState joints;
  testing::RecordingClock clock;
  auto source = std::make_unique<SimulatedScanSource>(scenario, model.spots, model.robot, joints,
                                                      SimulatedDaqConfig{}, clock);
  ASSERT_EQ(source->start(), daq::DaqError::ok);
  std::vector<control::JointVector> poses;
  for (int i = 0; i < 4; ++i) {
    poses.push_back(testing::some_pose(0.5 * i));
  }
  daq::Scan scan;
  long valid = 0;
  long seen = 0;
  {
    CountAllocations guard;
    for (int n = 0; n < 20000; ++n) {  // 80 s: both workers walk in, reach and leave
      if (n % 1000 == 999) {
        joints.clear();  // placeholders too
      } else {
        joints.set(poses[static_cast<std::size_t>(n / 500) % poses.size()], control::JointVector::Zero());
      }
      if (source->read_scan(scan) == daq::DaqError::ok && scan.valid) {
        ++valid;
      }
      if (n % 5000 == 0) {
        clock.advance(50'000'000);  // late scans too
      }
    }
    seen = guard.count();
  }
  EXPECT_EQ(seen, 0);
  EXPECT_EQ(valid, 20000 - 20);
  EXPECT_GT(source->counters().late_scans, 0u);
}

}  // namespace
}  // namespace cellguard::simdaq
