#include "drivers/simcell/simulated_cell.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <numbers>

#include "drivers/simcell/scenario_yaml.hpp"
#include "drivers/simcell/sharp_curve.hpp"
#include "tests/simcell/cell_fixture.hpp"

namespace cellguard::simcell {
namespace {

using testing::cell_config;
using testing::kinematics_at;
using testing::standing_person;

// A one-capsule robot: a post from the floor to 1.5 m, radius 0.1, with one spot on its surface at 1.1 m
// (chest height of the default person) looking along +x.
struct PostCell {
  control::RobotModel robot;
  control::SpotTable spots;
  control::KinematicsData kinematics;

  PostCell() {
    robot.capsules.push_back({control::kBaseFrame, Vector3(0, 0, 0), Vector3(0, 0, 1.5), 0.1});
    control::Spot spot;
    spot.id = 1;
    spot.frame = control::kBaseFrame;
    spot.frame_to_spot.translation() = Vector3(0.1, 0, 1.1);
    spot.frame_to_spot.linear() =
        Eigen::AngleAxisd(std::numbers::pi / 2, Vector3::UnitY()).toRotationMatrix();
    spots.spots.push_back(spot);
    for (auto& frame : kinematics.frame) {
      frame = Transform::Identity();
    }
  }
};

TEST(SimulatedCell, SpotSeesAPersonAtTheAnalyticDistance) {
  PostCell post;
  Scenario scenario;
  scenario.people.push_back(standing_person("p", {1.0, 0.0}));
  SimulatedCell cell(scenario, post.spots, post.robot, 1);
  const CellSample& sample = cell.step(0.0, post.kinematics);
  ASSERT_EQ(sample.count, 1u);
  // At 1.1 m the ray meets the centre torso capsule (axis at x = 1, radius 0.14) at x = 0.86.
  ASSERT_GT(1.1, PersonDimensions{}.hip_height_m());
  ASSERT_LT(1.1, PersonDimensions{}.shoulder_height_m() - 0.14);
  EXPECT_NEAR(sample.true_distance_m[0], 1.0 - 0.14 - 0.1, 1e-12);
  EXPECT_EQ(sample.hit[0], HitKind::kPerson);
}

TEST(SimulatedCell, SpotDoesNotSeeTheCapsuleItSitsOn) {
  PostCell post;
  SimulatedCell cell(Scenario{}, post.spots, post.robot, 1);
  EXPECT_EQ(cell.host_capsules(0), 1u);
  const CellSample& sample = cell.step(0.0, post.kinematics);
  EXPECT_EQ(sample.true_distance_m[0], kNoHit);
  EXPECT_EQ(sample.hit[0], HitKind::kNone);
  // A spot 1 cm off its post still belongs to it: even looking back at the post it does not see it,
  // while without the exclusion the ray would hit the post after 1 cm.
  const Ray back{Vector3(0.11, 0, 1.1), -Vector3::UnitX()};
  EXPECT_NEAR(cell.cast(back).distance_m, 0.01, 1e-12);
  EXPECT_EQ(cell.cast(back, cell.host_capsules(0)).distance_m, kNoHit);
}

TEST(SimulatedCell, BeyondTheSensorRangeIsNoReturn) {
  PostCell post;
  Scenario scenario;
  scenario.people.push_back(standing_person("p", {kSharpMaxRange + 0.5, 0.0}));
  SimulatedCell cell(scenario, post.spots, post.robot, 1);
  EXPECT_EQ(cell.step(0.0, post.kinematics).true_distance_m[0], kNoHit);
  EXPECT_LT(cell.cast({Vector3(0.1, 0, 1.1), Vector3::UnitX()}, 1u).distance_m, kNoHit);  // the ray does hit
}

TEST(SimulatedCell, BoardsAndObjectsAreHit) {
  PostCell post;
  Scenario scenario;
  PersonSpec person = standing_person("p", {1.2, 0.0});  // facing the post
  person.board = BoardSpec{};                            // 0.40 m in front, 0.01 thick, 0.70-1.50 m high
  scenario.people.push_back(person);
  SimulatedCell cell(scenario, post.spots, post.robot, 1);
  const CellSample& sample = cell.step(0.0, post.kinematics);
  EXPECT_EQ(sample.hit[0], HitKind::kBoard);
  EXPECT_NEAR(sample.true_distance_m[0], 1.2 - 0.40 - 0.005 - 0.1, 1e-12);

  Scenario with_box;
  BoxShape box;
  box.pose.translation() = Vector3(0.6, 0, 1.1);
  box.half_extents = Vector3(0.05, 0.2, 0.2);
  with_box.objects.push_back({"box", hull_from_box(box)});
  SimulatedCell boxed(with_box, post.spots, post.robot, 1);
  const CellSample& s2 = boxed.step(0.0, post.kinematics);
  EXPECT_EQ(s2.hit[0], HitKind::kObject);
  EXPECT_NEAR(s2.true_distance_m[0], 0.45, 1e-12);
}

TEST(SimulatedCell, TheClosestApproachNamesThePersonThePartAndTheRobotFrame) {
  PostCell post;
  // A second capsule on frame 3 (its transform is the identity here), beside the post at y = 0.6.
  post.robot.capsules.push_back({3, Vector3(0, 0.6, 0.9), Vector3(0, 0.6, 1.1), 0.05});
  Scenario scenario;
  scenario.people.push_back(standing_person("far", {2.0, 0.0}));
  PersonSpec reacher = standing_person("reacher", {0.8, 0.6});  // faces the post; the hand within reach
  reacher.reaches.push_back(ReachSpec{simcell::Arm::kRight, 0.0, 10.0, 0.0, Vector3(0.15, 0.6, 1.0)});
  scenario.people.push_back(reacher);
  SimulatedCell cell(scenario, post.spots, post.robot, 1);
  cell.step(1.0, post.kinematics);
  const ClosestApproach closest = cell.closest_approach();
  EXPECT_EQ(closest.person, 1u);
  EXPECT_EQ(closest.part, static_cast<std::size_t>(simcell::PersonCapsule::kArmRight));
  EXPECT_EQ(closest.robot_capsule, 1u);
  EXPECT_EQ(closest.robot_frame, 3);
  EXPECT_EQ(closest.distance_m, cell.true_min_separation());
  EXPECT_NEAR(closest.distance_m, 0.15 - 0.05 - 0.05, 1e-9);  // the hand, not the torso 0.61 m away

  SimulatedCell empty(Scenario{}, post.spots, post.robot, 1);
  empty.step(0.0, post.kinematics);
  EXPECT_EQ(empty.closest_approach().distance_m, kNoHit);
}

TEST(SimulatedCell, MinSeparationMatchesTheAnalyticCase) {
  PostCell post;
  Scenario scenario;
  scenario.people.push_back(standing_person("p", {1.0, 0.0}));
  SimulatedCell cell(scenario, post.spots, post.robot, 1);
  cell.step(0.0, post.kinematics);
  // Nearest: the centre torso capsule (axis at x = 1, radius 0.14) against the post (radius 0.1), level;
  // the side torso capsules, legs, arms and head are all farther.
  EXPECT_NEAR(cell.true_min_separation(), 1.0 - 0.14 - 0.1, 1e-12);

  // A board held towards the post (0.70-1.50 m high, level with the post): its near face at 1.2 - 0.405.
  Scenario boarded;
  PersonSpec person = standing_person("p", {1.2, 0.0});
  person.board = BoardSpec{};
  boarded.people.push_back(person);
  SimulatedCell with_board(boarded, post.spots, post.robot, 1);
  with_board.step(0.0, post.kinematics);
  EXPECT_NEAR(with_board.true_min_separation(), 1.2 - 0.405 - 0.1, 1e-9);
  EXPECT_NEAR(with_board.person_separation(0), with_board.true_min_separation(), 0.0);

  SimulatedCell empty(Scenario{}, post.spots, post.robot, 1);
  empty.step(0.0, post.kinematics);
  EXPECT_EQ(empty.true_min_separation(), kNoHit);
}

TEST(SimulatedCell, MinSeparationFollowsTheRobot) {
  const control::CellModel& model = cell_config().cell;
  Scenario scenario;
  scenario.people.push_back(standing_person("p", {0.0, 1.0}));
  SimulatedCell cell(scenario, model.spots, model.robot, 1);
  cell.step(0.0, kinematics_at(control::JointVector::Zero()));
  const double at_home = cell.true_min_separation();
  control::JointVector towards = control::JointVector::Zero();
  towards[0] = std::numbers::pi / 2;  // arm turned to point at the person
  cell.step(0.004, kinematics_at(towards));
  EXPECT_LT(cell.true_min_separation(), at_home - 0.2);
}

TEST(SimulatedCell, SameSeedSameCountsOtherSeedOtherCounts) {
  const control::CellModel& model = cell_config().cell;
  const Scenario scenario = load_scenario(testing::scenario_path("fixed-pose.yaml"));
  const auto run = [&](std::uint64_t seed) {
    auto cell = std::make_unique<SimulatedCell>(scenario, model.spots, model.robot, seed);
    const control::KinematicsData kin = kinematics_at(control::JointVector::Zero());
    std::vector<std::uint16_t> all;
    for (int k = 0; k < 3000; ++k) {
      const CellSample& s = cell->step(k * 0.004, kin);
      all.insert(all.end(), s.counts.begin(), s.counts.begin() + static_cast<long>(s.count));
    }
    return all;
  };
  const auto a = run(42);
  EXPECT_EQ(a, run(42));
  EXPECT_NE(a, run(43));
}

TEST(SimulatedCell, AFaultLeavesTheOtherSpotsUntouched) {
  const control::CellModel& model = cell_config().cell;
  Scenario healthy = load_scenario(testing::scenario_path("fixed-pose.yaml"));
  Scenario faulty = healthy;
  FaultSpec fault;
  fault.spot_id = 7;
  fault.window.kind = FaultKind::kNoiseBurst;
  fault.window.start_s = 1.0;
  fault.window.end_s = 2.0;
  faulty.faults.push_back(fault);
  auto a = std::make_unique<SimulatedCell>(healthy, model.spots, model.robot, 5);
  auto b = std::make_unique<SimulatedCell>(faulty, model.spots, model.robot, 5);
  const control::KinematicsData kin = kinematics_at(control::JointVector::Zero());
  std::size_t spot7 = 0;
  while (model.spots.spots[spot7].id != 7) {
    ++spot7;
  }
  int differing = 0;
  for (int k = 0; k < 1000; ++k) {
    const CellSample& sa = a->step(k * 0.004, kin);
    const CellSample& sb = b->step(k * 0.004, kin);
    for (std::size_t i = 0; i < sa.count; ++i) {
      if (i != spot7) {
        ASSERT_EQ(sa.counts[i], sb.counts[i]) << "spot index " << i << " sample " << k;
      }
    }
    differing += sa.counts[spot7] != sb.counts[spot7];
  }
  EXPECT_GT(differing, 100);
}

TEST(SimulatedCell, RefusesFaultsOnUnknownSpots) {
  const control::CellModel& model = cell_config().cell;
  Scenario scenario;
  FaultSpec fault;
  fault.spot_id = 99;
  fault.window.end_s = 1.0;
  fault.where = "x.yaml:12";
  scenario.faults.push_back(fault);
  try {
    SimulatedCell cell(scenario, model.spots, model.robot, 1);
    FAIL() << "accepted spot 99";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "x.yaml:12: spot: 99 is not in the spot table");
  }
}

TEST(SimulatedCell, SeparationsIncludeTheTool) {
  // At home the tool points forward from the flange (x 0.515 m, z 0.712 m) to the TCP 0.10 m ahead. A hand
  // reaching to 0.105 m ahead of the TCP meets the tool's tip (x 0.615 + 0.02) about 0.08 m before the
  // flange's own capsule (x 0.515 + 0.04).
  control::RobotModel robot = cell_config().cell.robot;
  const control::KinematicsData home = kinematics_at(control::JointVector::Zero());
  const Vector3 tcp = home.frame[control::kTcpFrame].translation();
  Scenario scenario;
  PersonSpec reacher = standing_person("reacher", {1.2, 0.0});
  reacher.reaches.push_back(ReachSpec{simcell::Arm::kRight, 0.0, 10.0, 0.0, tcp + Vector3(0.105, 0, 0)});
  scenario.people.push_back(reacher);
  SimulatedCell with_tool(scenario, cell_config().cell.spots, robot, 1);
  with_tool.step(1.0, home);
  EXPECT_EQ(with_tool.closest_approach().robot_frame, control::kToolFrame);

  ASSERT_EQ(robot.capsules.back().frame, control::kToolFrame);
  robot.capsules.pop_back();
  SimulatedCell without_tool(scenario, cell_config().cell.spots, robot, 1);
  without_tool.step(1.0, home);
  EXPECT_NE(without_tool.closest_approach().robot_frame, control::kToolFrame);
  EXPECT_NEAR(without_tool.true_min_separation() - with_tool.true_min_separation(),
              (0.615 + 0.02) - (0.515 + 0.04), 0.01);
}

TEST(SimulatedCell, ConfiguredSpotsSitOnTheirLinks) {
  // Every spot of the example table lies on (or just off) a capsule of its own link, and with nothing
  // around the robot at home no spot reads its own link.
  const control::CellModel& model = cell_config().cell;
  SimulatedCell cell(Scenario{}, model.spots, model.robot, 1);
  const CellSample& sample = cell.step(0.0, kinematics_at(control::JointVector::Zero()));
  ASSERT_EQ(sample.count, 22u);
  for (std::size_t i = 0; i < sample.count; ++i) {
    EXPECT_NE(cell.host_capsules(i), 0u) << "spot " << model.spots.spots[i].id;
    EXPECT_TRUE(sample.hit[i] == HitKind::kNone || sample.true_distance_m[i] > 0.01)
        << "spot " << model.spots.spots[i].id;
  }
}

TEST(SimulatedCell, CountsComeFromTheSensorModel) {
  // A person at a known distance: with noise and spikes off, the spot's code is the quantised curve.
  PostCell post;
  Scenario scenario;
  scenario.people.push_back(standing_person("p", {1.0, 0.0}));
  SensorParams params;
  params.noise_v = 0.0;
  params.daq_noise_v = 0.0;
  params.spike_probability = 0.0;
  SimulatedCell cell(scenario, post.spots, post.robot, 1, params);
  const CellSample& sample = cell.step(0.0, post.kinematics);
  EXPECT_EQ(sample.counts[0], volts_to_counts(sharp_volts(sample.true_distance_m[0]), params.daq));
}

}  // namespace
}  // namespace cellguard::simcell
