// The simulator's truth (docs/simcell.md, "Truth"): what each beam hits first, the separation of each body
// region and the approach speed, each checked against a computation of its own: rays cast here against
// the capsules the cell exposes, distances by nested ternary search instead of the closest-point formula,
// and the approach speed against a finite difference of the separation.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <set>
#include <vector>

#include "drivers/simcell/distance.hpp"
#include "drivers/simcell/ray_cast.hpp"
#include "drivers/simcell/sharp_curve.hpp"
#include "drivers/simcell/simulated_cell.hpp"
#include "tests/simcell/cell_fixture.hpp"

namespace cellguard::simcell {
namespace {

using cyclelog::BodyPart;
using cyclelog::TruthHit;
using testing::cell_config;
using testing::standing_person;

// A post from the floor to 2 m (radius 0.1) with spots on its surface at the given heights, each looking
// along +x.
struct PostCell {
  control::RobotModel robot;
  control::SpotTable spots;
  control::KinematicsData kinematics;

  explicit PostCell(const std::vector<double>& heights) {
    robot.capsules.push_back({control::kBaseFrame, Vector3(0, 0, 0), Vector3(0, 0, 2.0), 0.1});
    for (std::size_t i = 0; i < heights.size(); ++i) {
      control::Spot spot;
      spot.id = static_cast<int>(i) + 1;
      spot.frame = control::kBaseFrame;
      spot.frame_to_spot.translation() = Vector3(0.1, 0, heights[i]);
      spot.frame_to_spot.linear() =
          Eigen::AngleAxisd(std::numbers::pi / 2, Vector3::UnitY()).toRotationMatrix();
      spot.channel = static_cast<int>(i);
      spots.spots.push_back(spot);
    }
    for (auto& frame : kinematics.frame) frame = Transform::Identity();
  }
  Ray beam(std::size_t spot) const {
    return {spots.spots[spot].frame_to_spot.translation(), Vector3::UnitX()};
  }
};

// The region of each PersonCapsule, written out here rather than taken from the simulator.
TruthHit expected_truth_of_capsule(std::size_t capsule) {
  constexpr std::array<TruthHit, kPersonCapsules> kByCapsule{
      TruthHit::kPersonHead, TruthHit::kPersonTorso, TruthHit::kPersonTorso, TruthHit::kPersonTorso,
      TruthHit::kPersonLeg,  TruthHit::kPersonLeg,   TruthHit::kPersonArm,   TruthHit::kPersonArm};
  return kByCapsule[capsule];
}
constexpr std::array<BodyPart, kPersonCapsules> kRegionOfCapsule{
    BodyPart::kHead, BodyPart::kTorso, BodyPart::kTorso, BodyPart::kTorso,
    BodyPart::kLeg,  BodyPart::kLeg,   BodyPart::kArm,   BodyPart::kArm};

// The capsule of person 0 that a ray meets first (kPersonCapsules: none), cast here capsule by capsule.
std::size_t first_capsule_on(const SimulatedCell& cell, const Ray& ray) {
  std::size_t first = kPersonCapsules;
  double nearest = kNoHit;
  const PersonCapsules& capsules = cell.person_capsules(0);
  for (std::size_t c = 0; c < kPersonCapsules; ++c) {
    const double t = ray_capsule(ray, capsules[c]);
    if (t < nearest) {
      nearest = t;
      first = c;
    }
  }
  return first;
}

TEST(SimulatedCellTruth, APersonInABeamIsTheRegionOfTheCapsuleTheRayMeets) {
  // Shin, belly, chest, shoulder height, face; the last one meets the reaching right hand.
  const std::vector<double> heights{0.30, 0.95, 1.10, 1.35, 1.65, 1.25};
  PostCell post(heights);
  // The legs stand apart, 0.095 m either side of the body's axis: the shin beam is off the axis, on the post.
  post.spots.spots[0].frame_to_spot.translation() = Vector3(0.08, 0.06, 0.30);
  post.spots.spots[5].frame_to_spot.translation() = Vector3(0.1, -0.02, 1.25);
  Scenario scenario;
  PersonSpec person = standing_person("p", {1.0, 0.0});  // faces the post
  person.reaches.push_back(ReachSpec{Arm::kRight, 0.0, 10.0, 0.0, Vector3(0.45, -0.02, 1.25)});
  scenario.people.push_back(person);
  SimulatedCell cell(scenario, post.spots, post.robot, 1);
  const CellSample& sample = cell.step(1.0, post.kinematics);
  std::set<TruthHit> seen;
  for (std::size_t i = 0; i < heights.size(); ++i) {
    const std::size_t capsule = first_capsule_on(cell, post.beam(i));
    ASSERT_LT(capsule, kPersonCapsules) << "spot " << i << " misses the person";
    ASSERT_LT(sample.true_distance_m[i], kNoHit);
    EXPECT_EQ(sample.truth[i], expected_truth_of_capsule(capsule)) << "spot " << i << ", capsule " << capsule;
    seen.insert(sample.truth[i]);
  }
  // Every region is met by some beam, so a wrong region for any of them fails above.
  EXPECT_EQ(seen, (std::set<TruthHit>{TruthHit::kPersonHead, TruthHit::kPersonTorso, TruthHit::kPersonArm,
                                      TruthHit::kPersonLeg}));
  // The ray cast names the part too.
  const RayHit hit = cell.cast(post.beam(4), cell.host_capsules(4), kSharpMaxRange);
  EXPECT_EQ(hit.kind, HitKind::kPerson);
  EXPECT_EQ(hit.part, static_cast<std::size_t>(PersonCapsule::kHead));
}

TEST(SimulatedCellTruth, ABoardIsArmATableIsCellTheRobotIsRobotNothingIsNone) {
  PostCell post({1.1});
  Scenario boarded;
  PersonSpec person = standing_person("p", {1.2, 0.0});
  person.board = BoardSpec{};
  boarded.people.push_back(person);
  SimulatedCell with_board(boarded, post.spots, post.robot, 1);
  EXPECT_EQ(with_board.step(0.0, post.kinematics).truth[0], TruthHit::kPersonArm);
  EXPECT_EQ(with_board.cast(post.beam(0), 1u).part, kPersonCapsules);

  // A table (a fixture, as add_fixtures makes them) in front of a person: the table comes first.
  Scenario table;
  table.people.push_back(standing_person("p", {1.2, 0.0}));
  BoxShape top;
  top.pose.translation() = Vector3(0.6, 0, 1.0);
  top.half_extents = Vector3(0.3, 0.4, 0.15);
  table.objects.push_back({"table", hull_from_box(top)});
  SimulatedCell with_table(table, post.spots, post.robot, 1);
  EXPECT_EQ(with_table.step(0.0, post.kinematics).truth[0], TruthHit::kCell);

  // Another robot capsule across the beam.
  PostCell two({1.1});
  two.robot.capsules.push_back({3, Vector3(0.5, -0.3, 1.1), Vector3(0.5, 0.3, 1.1), 0.05});
  SimulatedCell robot(Scenario{}, two.spots, two.robot, 1);
  EXPECT_EQ(robot.step(0.0, two.kinematics).truth[0], TruthHit::kRobot);

  // A person beyond the sensor's range: none, and so is an empty cell.
  Scenario far;
  far.people.push_back(standing_person("p", {kSharpMaxRange + 0.5, 0.0}));
  SimulatedCell beyond(far, post.spots, post.robot, 1);
  EXPECT_EQ(beyond.step(0.0, post.kinematics).truth[0], TruthHit::kNone);
  SimulatedCell empty(Scenario{}, post.spots, post.robot, 1);
  const CellSample& nothing = empty.step(0.0, post.kinematics);
  EXPECT_EQ(nothing.truth[0], TruthHit::kNone);
  for (const double sep : nothing.separation_by_region) EXPECT_EQ(sep, kNoHit);
  EXPECT_TRUE(std::isnan(nothing.approach_speed_mps));
}

// Minimises a function that is convex on [0, 1] by ternary search.
template <class F>
double convex_minimum(const F& f) {
  double lo = 0.0;
  double hi = 1.0;
  for (int i = 0; i < 200; ++i) {
    const double a = lo + (hi - lo) / 3.0;
    const double b = hi - (hi - lo) / 3.0;
    if (f(a) <= f(b)) {
      hi = b;
    } else {
      lo = a;
    }
  }
  return f(0.5 * (lo + hi));
}

Vector3 along(const CapsuleShape& c, double s) { return c.a + s * (c.b - c.a); }

// Surface distance of two capsules: the distance between points of the two axes is jointly convex in the
// two parameters, so its partial minimum over one is convex in the other.
double capsules_apart(const CapsuleShape& p, const CapsuleShape& q) {
  const double axes = convex_minimum(
      [&](double s) { return convex_minimum([&](double t) { return (along(p, s) - along(q, t)).norm(); }); });
  return std::max(0.0, axes - p.radius - q.radius);
}

double capsule_board_apart(const CapsuleShape& c, const BoxShape& box) {
  const double axis = convex_minimum([&](double s) {
    const Vector3 local = box.pose.inverse() * along(c, s);
    Vector3 outside;
    for (int k = 0; k < 3; ++k) outside[k] = std::max(0.0, std::abs(local[k]) - box.half_extents[k]);
    return outside.norm();
  });
  return std::max(0.0, axis - c.radius);
}

control::KinematicsData moving(const control::JointVector& q, const control::JointVector& qd) {
  control::KinematicsData data;
  control::update_kinematics(cell_config().cell.robot, q, qd, data);
  return data;
}

// Each region's separation computed here; `board_decides` is set when a board is nearer than every arm.
std::array<double, cyclelog::kBodyParts> expected_regions(const SimulatedCell& cell, bool& board_decides) {
  std::array<double, cyclelog::kBodyParts> expected;
  expected.fill(std::numeric_limits<double>::infinity());
  double board = std::numeric_limits<double>::infinity();
  for (std::size_t p = 0; p < cell.person_count(); ++p) {
    for (const CapsuleShape& link : cell.robot_capsules()) {
      for (std::size_t c = 0; c < kPersonCapsules; ++c) {
        double& region = expected[static_cast<std::size_t>(kRegionOfCapsule[c])];
        region = std::min(region, capsules_apart(cell.person_capsules(p)[c], link));
      }
      if (cell.board(p).half_extents.norm() > 0.0)
        board = std::min(board, capsule_board_apart(link, cell.board(p)));
    }
  }
  double& arm = expected[static_cast<std::size_t>(BodyPart::kArm)];
  board_decides = board < arm;
  arm = std::min(arm, board);
  return expected;
}

TEST(SimulatedCellTruth, RegionSeparationsAreTheCapsuleDistancesOfEachRegion) {
  const control::CellModel& model = cell_config().cell;
  PersonSpec reacher = standing_person("reacher", {0.75, 0.45});
  reacher.reaches.push_back(ReachSpec{Arm::kRight, 0.0, 10.0, 0.0, Vector3(0.45, 0.2, 0.75)});
  PersonSpec boarded = standing_person("boarded", {0.2, -0.9});
  boarded.board = BoardSpec{};
  PersonSpec beside = standing_person("beside", {0.1, 0.7}, Facing::kPath);  // side on: one leg nearer
  control::JointVector q;
  q << 0.2, 0.5, -0.3, 0.4, 0.6, -0.2;

  // Each person alone, then all three: the region of every capsule and of the board is checked where it
  // decides a figure.
  bool board_decided = false;
  for (const std::vector<PersonSpec>& people :
       {std::vector<PersonSpec>{reacher}, std::vector<PersonSpec>{boarded}, std::vector<PersonSpec>{beside},
        std::vector<PersonSpec>{reacher, boarded, beside}}) {
    Scenario scenario;
    scenario.people = people;
    SimulatedCell cell(scenario, model.spots, model.robot, 1);
    const CellSample& sample = cell.step(1.0, moving(q, control::JointVector::Zero()));
    bool board_decides = false;
    const std::array<double, cyclelog::kBodyParts> expected = expected_regions(cell, board_decides);
    if (people.size() == 1 && people[0].board) board_decided = board_decides;
    for (std::size_t r = 0; r < cyclelog::kBodyParts; ++r) {
      EXPECT_NEAR(sample.separation_by_region[r], expected[r], 1e-9)
          << people.size() << " people, region " << r;
      EXPECT_LT(expected[r], 1.5) << "region " << r << ": every region near enough to matter";
    }
    EXPECT_EQ(*std::min_element(sample.separation_by_region.begin(), sample.separation_by_region.end()),
              cell.true_min_separation());
    // The regions differ, so a region given another's figure fails.
    EXPECT_GT(std::set<double>(expected.begin(), expected.end()).size(), 3u);
  }
  EXPECT_TRUE(board_decided) << "the board is nearer than the boarded person's arms";
}

// The approach speed: positive while the robot turns towards a person, negative while it turns away,
// and equal to minus the rate of the true separation (the person stands still).
TEST(SimulatedCellTruth, ApproachSpeedIsMinusTheRateOfTheSeparation) {
  const control::CellModel& model = cell_config().cell;
  Scenario scenario;
  scenario.people.push_back(standing_person("p", {0.35, 0.75}));
  SimulatedCell cell(scenario, model.spots, model.robot, 1);
  control::JointVector q;
  q << 0.0, 0.3, 0.1, 0.0, 0.5, 0.0;
  control::JointVector qd;
  qd << 0.6, -0.2, 0.3, 0.0, 0.4, 0.0;  // joint 1 positive: turning towards +y, where the person stands

  constexpr double kDt = 1e-5;
  const auto separation_at = [&](double dt) {
    cell.step(0.0, moving(q + dt * qd, qd));
    return cell.true_min_separation();
  };
  const double rate = (separation_at(kDt) - separation_at(-kDt)) / (2.0 * kDt);
  const double towards = cell.step(0.0, moving(q, qd)).approach_speed_mps;
  EXPECT_GT(towards, 0.05);
  EXPECT_NEAR(towards, -rate, 1e-4 + 1e-3 * std::abs(rate));

  const double away = cell.step(0.0, moving(q, -qd)).approach_speed_mps;
  EXPECT_LT(away, -0.05);
  EXPECT_NEAR(away, -towards, 1e-12);

  // Standing still: nothing approaches.
  EXPECT_EQ(cell.step(0.0, moving(q, control::JointVector::Zero())).approach_speed_mps, 0.0);
}

TEST(Distance, ClosestPointsLieOnTheSurfacesAndGiveTheDistance) {
  const CapsuleShape a{{0, 0, 0}, {0, 0, 1}, 0.1};
  const CapsuleShape b{{1, -1, 0.5}, {1, 1, 0.5}, 0.2};
  const ClosestPoints points = capsule_capsule_closest(a, b);
  EXPECT_EQ(points.distance, capsule_capsule_distance(a, b));
  EXPECT_NEAR(points.distance, 0.7, 1e-12);
  EXPECT_NEAR((points.on_first - Vector3(0.1, 0, 0.5)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((points.on_second - Vector3(0.8, 0, 0.5)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((points.direction - Vector3::UnitX()).norm(), 0.0, 1e-12);
  const ClosestPoints segments = segment_segment_closest(a.a, a.b, b.a, b.b);
  EXPECT_EQ(segments.distance, segment_segment_distance(a.a, a.b, b.a, b.b));

  BoxShape box;
  box.pose.translation() = Vector3(1, 0, 0.5);
  box.half_extents = Vector3(0.05, 0.3, 0.3);
  const ClosestPoints to_box = capsule_box_closest(a, box);
  EXPECT_EQ(to_box.distance, capsule_box_distance(a, box));
  EXPECT_NEAR(to_box.distance, 0.85, 1e-9);
  EXPECT_NEAR(to_box.on_first.x(), 0.1, 1e-9);
  EXPECT_NEAR(to_box.on_second.x(), 0.95, 1e-12);
  EXPECT_NEAR(to_box.direction.x(), 1.0, 1e-9);

  // Crossing axes: no direction.
  const ClosestPoints crossing = segment_segment_closest({-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0});
  EXPECT_EQ(crossing.distance, 0.0);
  EXPECT_EQ(crossing.direction, Vector3::Zero());
}

}  // namespace
}  // namespace cellguard::simcell
