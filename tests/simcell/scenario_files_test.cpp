// The shipped scenarios load, and their people come close enough to the robot (at its home pose) for every
// danger level to be visited, while starting and ending outside the cell.

#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include "drivers/simcell/scenario_yaml.hpp"
#include "drivers/simcell/simulated_cell.hpp"
#include "tests/simcell/cell_fixture.hpp"

namespace cellguard::simcell {
namespace {

using testing::cell_config;
using testing::kinematics_at;
using testing::scenario_path;

struct Closest {
  std::vector<double> per_person;
  double at_start = 0.0;
  double at_end = 0.0;
  int steps_seeing_people = 0;
};

Closest walk_through(const std::string& file) {
  Scenario scenario = load_scenario(scenario_path(file));
  add_fixtures(scenario, cell_config().cell.obstacles);
  const control::CellModel& model = cell_config().cell;
  auto cell = std::make_unique<SimulatedCell>(scenario, model.spots, model.robot, 1);
  const control::KinematicsData home = kinematics_at(control::JointVector::Zero());
  Closest closest;
  closest.per_person.assign(scenario.people.size(), kNoHit);
  for (double t = 0.0; t <= scenario.duration_s; t += 0.02) {
    const CellSample& sample = cell->step(t, home);
    for (std::size_t p = 0; p < scenario.people.size(); ++p) {
      closest.per_person[p] = std::min(closest.per_person[p], cell->person_separation(p));
    }
    if (t == 0.0) {
      closest.at_start = cell->true_min_separation();
    }
    closest.at_end = cell->true_min_separation();
    closest.steps_seeing_people +=
        std::any_of(sample.hit.begin(), sample.hit.begin() + sample.count,
                    [](HitKind k) { return k == HitKind::kPerson || k == HitKind::kBoard; });
  }
  return closest;
}

class ScenarioFile : public ::testing::TestWithParam<const char*> {};

TEST_P(ScenarioFile, PeopleComeWithinDangerRangeAndLeave) {
  const Closest c = walk_through(GetParam());
  ASSERT_FALSE(c.per_person.empty());
  for (std::size_t p = 0; p < c.per_person.size(); ++p) {
    EXPECT_GE(c.per_person[p], 0.15) << "person " << p;  // close, but no contact
    EXPECT_LE(c.per_person[p], 0.60) << "person " << p;
  }
  EXPECT_GT(c.at_start, 1.0);
  EXPECT_GT(c.at_end, 1.0);
  EXPECT_GT(c.steps_seeing_people, 100);  // the spots do see them
}

INSTANTIATE_TEST_SUITE_P(Shipped, ScenarioFile,
                         ::testing::Values("fixed-pose.yaml", "linear-path.yaml", "pick-and-place.yaml"));

TEST(ScenarioFiles, PickAndPlaceHasTwoWorkersFromDifferentSides) {
  const Scenario s = load_scenario(scenario_path("pick-and-place.yaml"));
  ASSERT_EQ(s.people.size(), 2u);
  EXPECT_FALSE(s.people[0].reaches.empty());
  EXPECT_FALSE(s.people[1].reaches.empty());
  // Where each one stands while reaching: on opposite sides of the robot's x axis.
  const WaypointPath first(s.people[0].path);
  const WaypointPath second(s.people[1].path);
  const double y_first = first.position(s.people[0].reaches[0].start_s).y();
  const double y_second = second.position(s.people[1].reaches[0].start_s).y();
  EXPECT_LT(y_first * y_second, 0.0);
  // The screw box and the support are known obstacles of the cell (config/cellguard.yaml), not extras.
  EXPECT_TRUE(s.objects.empty());
}

TEST(ScenarioFiles, BoardsInTheFirstTwoExperiments) {
  for (const char* file : {"fixed-pose.yaml", "linear-path.yaml"}) {
    const Scenario s = load_scenario(scenario_path(file));
    ASSERT_EQ(s.people.size(), 1u) << file;
    EXPECT_TRUE(s.people[0].board.has_value()) << file;
  }
}

}  // namespace
}  // namespace cellguard::simcell
